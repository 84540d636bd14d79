#include "host/io/image_files.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "engine/util/error.h"
#include "engine/util/input_limits.h"

namespace uniplane::host {
namespace {

cv::Mat decode(const std::string& path, int flags, const char* what) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error(path + ": " + what + " image is missing (no such file)");
  cv::Mat image;
  try {
    image = cv::imread(path, flags);
  } catch (const cv::Exception& e) {
    throw Error(path + ": cannot decode the " + what + " image: " + e.what());
  }
  if (image.empty())
    throw Error(path + ": cannot decode the " + what + " image (unreadable or not an image file)");
  if (image.cols > limits::kMaxImageSide || image.rows > limits::kMaxImageSide)
    throw limits::input_limit_error(path, std::string("the ") + what + " image's larger side (pixels)",
                                    uint64_t(std::max(image.cols, image.rows)), limits::kMaxImageSide);
  if (uint64_t(image.cols) * uint64_t(image.rows) > limits::kMaxImagePixels)
    throw limits::input_limit_error(path, std::string("the ") + what + " image's pixel count",
                                    uint64_t(image.cols) * uint64_t(image.rows), limits::kMaxImagePixels);
  return image;
}

void check_size(const cv::Mat& image, const std::string& path, int width, int height, const char* what) {
  if (width <= 0 || height <= 0) return;
  if (image.cols != width || image.rows != height)
    throw Error(path + ": " + what + " image is " + std::to_string(image.cols) + "x" +
                std::to_string(image.rows) + " but the scene's " + what + " images are " +
                std::to_string(width) + "x" + std::to_string(height));
}

}  // namespace

cv::Mat read_color_image(const std::string& path, int expected_width, int expected_height) {
  cv::Mat bgr = decode(path, cv::IMREAD_COLOR, "colour");
  check_size(bgr, path, expected_width, expected_height, "colour");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

cv::Mat read_depth_image(const std::string& path, const DepthEncoding& encoding, int expected_width,
                         int expected_height, double max_depth_m) {
  const cv::Mat raw = decode(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE, "depth");
  check_size(raw, path, expected_width, expected_height, "depth");
  if (raw.channels() != 1)
    throw Error(path + ": depth image must have one channel, it has " + std::to_string(raw.channels()));
  cv::Mat metres(raw.rows, raw.cols, CV_32FC1);
  if (raw.depth() == CV_16U) {
    const float scale = static_cast<float>(encoding.metres_per_unit);
    for (int r = 0; r < raw.rows; ++r) {
      const uint16_t* in = raw.ptr<uint16_t>(r);
      float* out = metres.ptr<float>(r);
      for (int c = 0; c < raw.cols; ++c) {
        const bool invalid = in[c] == 0 || (encoding.max_value_invalid && in[c] == 65535);
        const float d = invalid ? 0.f : in[c] * scale;
        out[c] = d > max_depth_m ? 0.f : d;
      }
    }
  } else if (raw.depth() == CV_32F) {
    for (int r = 0; r < raw.rows; ++r) {
      const float* in = raw.ptr<float>(r);
      float* out = metres.ptr<float>(r);
      for (int c = 0; c < raw.cols; ++c) {
        const float d = in[c];
        out[c] = (!std::isfinite(d) || d <= 0.f || d > max_depth_m) ? 0.f : d;
      }
    }
  } else {
    throw Error(path + ": depth image must be 16-bit (millimetres or a scaled unit) or 32-bit float " +
                "(metres); this one has " + std::to_string(8 * static_cast<int>(raw.elemSize1())) + "-bit " +
                (raw.depth() == CV_8U ? "unsigned" : "other") + " pixels");
  }
  return metres;
}

cv::Size read_image_size(const std::string& path, bool depth) {
  const cv::Mat image = depth ? decode(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE, "depth")
                              : decode(path, cv::IMREAD_COLOR, "colour");
  return image.size();
}

}  // namespace uniplane::host
