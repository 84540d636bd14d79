#include "host/api/frame_checks.h"

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "host/io/camera_files.h"

namespace uniplane::api {

Eigen::Matrix4d to_eigen(const Matrix4& m) {
  Eigen::Matrix4d e;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) e(r, c) = m[size_t(4 * r + c)];
  return e;
}

Eigen::Matrix3d to_eigen(const Matrix3& m) {
  Eigen::Matrix3d e;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) e(r, c) = m[size_t(3 * r + c)];
  return e;
}

Matrix4 from_eigen(const Eigen::Matrix4d& e) {
  Matrix4 m{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m[size_t(4 * r + c)] = e(r, c);
  return m;
}

std::string frame_name(size_t index) {
  return "frame " + std::to_string(index);
}

Eigen::Matrix4d checked_pose(const Matrix4& pose, const std::string& what) {
  return host::check_rigid_pose(to_eigen(pose), what);
}

Eigen::Matrix3d checked_intrinsics(const Matrix3& K, const std::string& what) {
  return host::check_intrinsics(to_eigen(K), what);
}

size_t bytes_per_pixel(PixelFormat format) {
  return format == PixelFormat::rgba8 || format == PixelFormat::bgra8 ? 4 : 3;
}

size_t row_pitch(int width, size_t row_bytes, PixelFormat format, const std::string& what) {
  const size_t tight = size_t(width) * bytes_per_pixel(format);
  if (row_bytes == 0) return tight;
  if (row_bytes < tight)
    throw Error(what + ": row_bytes " + std::to_string(row_bytes) + " is less than a row of " +
                std::to_string(width) + " pixels (" + std::to_string(tight) + " bytes)");
  return row_bytes;
}

cv::Mat rgb_copy(const void* pixels, int width, int height, size_t pitch, PixelFormat format) {
  const int type = bytes_per_pixel(format) == 4 ? CV_8UC4 : CV_8UC3;
  const cv::Mat view(height, width, type, const_cast<void*>(pixels), pitch);
  cv::Mat rgb;
  switch (format) {
    case PixelFormat::rgb8:
      rgb = view.clone();
      break;
    case PixelFormat::bgr8:
      cv::cvtColor(view, rgb, cv::COLOR_BGR2RGB);
      break;
    case PixelFormat::rgba8:
      cv::cvtColor(view, rgb, cv::COLOR_RGBA2RGB);
      break;
    case PixelFormat::bgra8:
      cv::cvtColor(view, rgb, cv::COLOR_BGRA2RGB);
      break;
  }
  return rgb;
}

cv::Mat depth_copy(const HostDepth& depth, double max_depth_m, const std::string& what) {
  if (!depth.metres) throw Error(what + ": depth is given but its pointer is null");
  if (depth.width <= 0 || depth.height <= 0) throw Error(what + ": the depth image size must be positive");
  const size_t tight = size_t(depth.width) * sizeof(float);
  const size_t pitch = depth.row_bytes == 0 ? tight : depth.row_bytes;
  if (pitch < tight || pitch % sizeof(float) != 0)
    throw Error(what + ": the depth row_bytes must be a multiple of 4 and hold a row of " +
                std::to_string(depth.width) + " floats");
  checked_intrinsics(depth.K, what + " (depth)");
  cv::Mat out(depth.height, depth.width, CV_32FC1);
  for (int y = 0; y < depth.height; ++y) {
    const float* row =
        reinterpret_cast<const float*>(reinterpret_cast<const char*>(depth.metres) + size_t(y) * pitch);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < depth.width; ++x)
      o[x] = std::isfinite(row[x]) && row[x] > 0 && row[x] <= max_depth_m ? row[x] : 0.0f;
  }
  return out;
}

}  // namespace uniplane::api
