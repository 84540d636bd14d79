// The library API's frames (include/uniplane/reconstructor.h) checked and turned into the engine's types:
// poses and intrinsics into Eigen, colour images into 8-bit RGB cv::Mats, depth into metres. Every
// failure is an Error naming the frame number and the rule broken.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstddef>
#include <string>

#include "uniplane/reconstructor.h"

namespace uniplane::api {

Eigen::Matrix4d to_eigen(const Matrix4& m);
Eigen::Matrix3d to_eigen(const Matrix3& m);
Matrix4 from_eigen(const Eigen::Matrix4d& m);

// "frame 12".
std::string frame_name(size_t index);

// The scene readers' checks (host/io/camera_files.h): a finite rigid pose (rotation orthonormal within
// kRotationTolerance, det > 0, bottom row 0 0 0 1), returned with its rotation projected to the nearest
// rotation; K finite with fx, fy > 0 and the form [fx s cx; 0 fy cy; 0 0 1].
Eigen::Matrix4d checked_pose(const Matrix4& pose, const std::string& what);
Eigen::Matrix3d checked_intrinsics(const Matrix3& K, const std::string& what);

size_t bytes_per_pixel(PixelFormat format);
// The row pitch in bytes (row_bytes, or width * bytes per pixel when 0); Error when below the pixel row.
size_t row_pitch(int width, size_t row_bytes, PixelFormat format, const std::string& what);

// A copy of `pixels` (height rows of `pitch` bytes in `format`) as 8-bit RGB.
cv::Mat rgb_copy(const void* pixels, int width, int height, size_t pitch, PixelFormat format);

// Depth in metres (CV_32FC1; non-finite, negative and beyond max_depth_m become 0).
cv::Mat depth_copy(const HostDepth& depth, double max_depth_m, const std::string& what);

}  // namespace uniplane::api
