#include "host/synth/scene_writer.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "engine/util/error.h"
#include "host/export/ply_writer.h"
#include "host/synth/frame_look.h"
#include "host/synth/observed_mesh.h"
#include "host/synth/synth_ground_truth.h"
#include "host/synth/synth_rng.h"
#include "host/util/atomic_file.h"

namespace uniplane::host::synth {

namespace fs = std::filesystem;

namespace {

std::string matrix_text(const Eigen::Matrix4d& m) {
  std::string s;
  char buf[64];
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      std::snprintf(buf, sizeof(buf), "%.9f%s", m(r, c), c == 3 ? "\n" : " ");
      s += buf;
    }
  return s;
}

void write_png_or_jpg(const std::string& path, const cv::Mat& image, const std::vector<int>& params = {}) {
  std::vector<uchar> bytes;
  const std::string ext = fs::path(path).extension().string();
  if (!cv::imencode(ext, image, bytes, params)) throw Error(path + ": OpenCV could not encode the image");
  write_file_atomically(path, std::string(bytes.begin(), bytes.end()), true);
}

SynthWriteResult write_into(vk::Context& ctx, const std::string& dir, const fs::path& partial, uint64_t seed,
                            const SynthWriteOptions& o, const SynthProgress& progress,
                            std::chrono::steady_clock::time_point t0);

}  // namespace

SynthWriteResult write_synth_scene(vk::Context& ctx, const std::string& dir, uint64_t seed,
                                   const SynthWriteOptions& o, const SynthProgress& progress) {
  if (o.frames < 1 || o.width < 8 || o.height < 8)
    throw Error("synth: need at least 1 frame and 8x8 pixels (got " + std::to_string(o.frames) + " frames, " +
                std::to_string(o.width) + "x" + std::to_string(o.height) + ")");
  const auto t0 = std::chrono::steady_clock::now();
  std::error_code ec;
  if (fs::exists(dir, ec) && !o.overwrite)
    throw Error(dir + ": already exists (choose another --out or pass --overwrite)");
  const fs::path partial = dir + ".partial";
  fs::remove_all(partial, ec);
  for (const char* sub : {"color", "depth", "pose", "intrinsic", "plane_id"}) {
    fs::create_directories(partial / sub, ec);
    if (ec) throw Error((partial / sub).string() + ": cannot create the folder: " + ec.message());
  }

  try {
    return write_into(ctx, dir, partial, seed, o, progress, t0);
  } catch (...) {
    fs::remove_all(partial, ec);
    throw;
  }
}

namespace {

SynthWriteResult write_into(vk::Context& ctx, const std::string& dir, const fs::path& partial, uint64_t seed,
                            const SynthWriteOptions& o, const SynthProgress& progress,
                            std::chrono::steady_clock::time_point t0) {
  std::error_code ec;
  const SynthScene scene = generate_scene(seed, o.scene);
  const auto poses = camera_path(scene, o.frames, seed, o.camera);
  const auto looks = frame_looks(o.frames, o.camera.fps, seed);
  const Eigen::Matrix3d K = scannet_like_K(o.width, o.height);
  Eigen::Matrix4d K4 = Eigen::Matrix4d::Identity();
  K4.topLeftCorner<3, 3>() = K;
  write_file_atomically((partial / "intrinsic" / "intrinsic_color.txt").string(), matrix_text(K4));
  write_file_atomically((partial / "intrinsic" / "intrinsic_depth.txt").string(), matrix_text(K4));

  SynthRenderer renderer(ctx, scene, o.render);
  // The eval GT mesh holds only what the video's depth observes, as a scanned mesh would.
  const PlaneSet all_planes = synth_plane_set(scene, {}, o.mesh_max_edge_m);
  ObservedVertices observed(all_planes);
  std::vector<int64_t> seen(scene.planes.size(), 0);
  std::vector<std::vector<int>> seen_in(scene.planes.size());  // frames showing each plane
  double render_ms = 0;
  for (int i = 0; i < o.frames; ++i) {
    const auto r0 = std::chrono::steady_clock::now();
    const RenderedFrame f = renderer.render(poses[size_t(i)], K, o.width, o.height, looks[size_t(i)]);
    render_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - r0).count();
    const std::string stem = std::to_string(i);
    cv::Mat rgb(o.height, o.width, CV_8UC3, const_cast<uint8_t*>(f.rgb.data())), bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    write_png_or_jpg((partial / "color" / (stem + ".jpg")).string(), bgr,
                     {cv::IMWRITE_JPEG_QUALITY, o.jpeg_quality});
    cv::Mat depth(o.height, o.width, CV_16UC1), ids(o.height, o.width, CV_16UC1);
    std::vector<char> in_frame(scene.planes.size(), 0);
    for (int y = 0; y < o.height; ++y)
      for (int x = 0; x < o.width; ++x) {
        const size_t k = size_t(y) * size_t(o.width) + size_t(x);
        const double mm = std::nearbyint(double(f.depth[k]) * 1000.0);
        depth.at<uint16_t>(y, x) = uint16_t(std::clamp(mm, 0.0, 65534.0));
        const int id = f.ids[k];
        ids.at<uint16_t>(y, x) = uint16_t(id + 1);
        if (id >= 0) ++seen.at(size_t(id)), in_frame[size_t(id)] = 1;
      }
    for (size_t k = 0; k < seen.size(); ++k)
      if (in_frame[k]) seen_in[k].push_back(i);
    observed.observe(poses[size_t(i)], K, o.width, o.height, f.depth);
    write_png_or_jpg((partial / "depth" / (stem + ".png")).string(), depth);
    write_png_or_jpg((partial / "plane_id" / (stem + ".png")).string(), ids);
    write_file_atomically((partial / "pose" / (stem + ".txt")).string(), matrix_text(poses[size_t(i)]));
    if (progress) progress(i + 1, o.frames, render_ms / (i + 1));
  }

  std::vector<int> listed, unseen;
  for (size_t k = 0; k < seen.size(); ++k) (seen[k] > 0 ? listed : unseen).push_back(int(k));
  if (listed.empty()) throw Error("synth: scene " + std::to_string(seed) + ": the camera saw no plane");
  PlaneSet set = synth_plane_set(scene, listed, o.mesh_max_edge_m);
  for (auto& p : set.planes) p.frames = seen_in[size_t(p.id)];
  write_file_atomically((partial / "planes.json").string(),
                        synth_planes_json(scene, set, unseen).dump(1) + "\n");
  PlaneSet observed_set;
  for (Plane& p : observed.observed_part().planes)
    if (seen[size_t(p.id)] > 0) {
      p.frames = seen_in[size_t(p.id)];
      observed_set.planes.push_back(std::move(p));
    }
  if (observed_set.planes.empty())
    throw Error("synth: scene " + std::to_string(seed) + ": the depth observed no plane's mesh");
  write_planarrecon_ply((partial / "planes_mesh.ply").string(), observed_set);

  if (fs::exists(dir, ec)) fs::remove_all(dir, ec);
  fs::rename(partial, dir, ec);
  if (ec) throw Error(dir + ": cannot move the finished scene into place: " + ec.message());

  SynthWriteResult out;
  out.dir = dir;
  out.frames = o.frames;
  out.planes_generated = int(scene.planes.size());
  out.planes_listed = int(listed.size());
  out.render_ms_per_frame = render_ms / o.frames;
  out.observed_fraction = observed.observed_fraction();
  out.total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace

}  // namespace uniplane::host::synth
