#include "host/synth/contact_sheet.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <filesystem>

#include "engine/util/error.h"
#include "host/io/frame_files.h"
#include "host/planes/plane_set.h"
#include "host/util/atomic_file.h"

namespace uniplane::host::synth {

namespace fs = std::filesystem;

namespace {

cv::Mat read(const fs::path& path, int flags) {
  cv::Mat m = cv::imread(path.string(), flags);
  if (m.empty()) throw Error(path.string() + ": missing or unreadable image (contact sheet)");
  return m;
}

void label(cv::Mat& tile, const std::string& text) {
  cv::putText(tile, text, {6, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(tile, text, {6, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

cv::Mat depth_tile(const cv::Mat& depth16, double max_mm) {
  cv::Mat scaled;
  depth16.convertTo(scaled, CV_8U, 255.0 / std::max(max_mm, 1.0));
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(0, 0, 0), depth16 == 0);
  return colour;
}

cv::Mat id_tile(const cv::Mat& ids16) {
  cv::Mat colour(ids16.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  for (int y = 0; y < ids16.rows; ++y)
    for (int x = 0; x < ids16.cols; ++x) {
      const int v = ids16.at<uint16_t>(y, x);
      if (v == 0) continue;
      const auto c = instance_color(v - 1);
      colour.at<cv::Vec3b>(y, x) = cv::Vec3b(c[2], c[1], c[0]);
    }
  return colour;
}

}  // namespace

cv::Mat make_contact_sheet(const std::string& scene_dir, int columns, int tile_width) {
  const fs::path d(scene_dir);
  const auto poses = list_numbered_files(d / "pose", "", ".txt");
  if (poses.empty()) throw Error(scene_dir + ": no pose/<i>.txt frames for a contact sheet");
  std::vector<long> numbers;
  for (const auto& [n, _] : poses) numbers.push_back(n);
  columns = std::max(1, std::min<int>(columns, int(numbers.size())));
  std::vector<long> picked;
  for (int c = 0; c < columns; ++c)
    picked.push_back(numbers[columns == 1 ? 0 : size_t(c) * (numbers.size() - 1) / size_t(columns - 1)]);

  std::vector<cv::Mat> depths;
  double max_mm = 0;
  for (long n : picked) {
    depths.push_back(read(d / "depth" / (std::to_string(n) + ".png"), cv::IMREAD_ANYDEPTH));
    double lo, hi;
    cv::minMaxLoc(depths.back(), &lo, &hi);
    max_mm = std::max(max_mm, hi);
  }
  std::vector<cv::Mat> rows(3);
  for (size_t c = 0; c < picked.size(); ++c) {
    const std::string stem = std::to_string(picked[c]);
    cv::Mat tiles[3] = {read(d / "color" / (stem + ".jpg"), cv::IMREAD_COLOR), depth_tile(depths[c], max_mm),
                        id_tile(read(d / "plane_id" / (stem + ".png"), cv::IMREAD_ANYDEPTH))};
    const char* what[3] = {"rgb", "depth", "plane id"};
    for (int r = 0; r < 3; ++r) {
      cv::Mat t;
      const int h = tiles[r].rows * tile_width / tiles[r].cols;
      cv::resize(tiles[r], t, {tile_width, h}, 0, 0, r == 0 ? cv::INTER_AREA : cv::INTER_NEAREST);
      label(t,
            "frame " + stem + " " + what[r] + (r == 1 ? " (0-" + std::to_string(int(max_mm)) + " mm)" : ""));
      if (rows[size_t(r)].empty())
        rows[size_t(r)] = t;
      else
        cv::hconcat(rows[size_t(r)], t, rows[size_t(r)]);
    }
  }
  cv::Mat sheet;
  cv::vconcat(rows, sheet);
  return sheet;
}

void write_contact_sheet(const std::string& scene_dir, const std::string& png_path, int columns,
                         int tile_width) {
  const cv::Mat sheet = make_contact_sheet(scene_dir, columns, tile_width);
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", sheet, bytes))
    throw Error(png_path + ": OpenCV could not encode the contact sheet");
  write_file_atomically(png_path, std::string(bytes.begin(), bytes.end()), true);
}

}  // namespace uniplane::host::synth
