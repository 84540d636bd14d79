#include "host/io/camera_files.h"

#include <Eigen/Dense>

#include <cmath>
#include <sstream>

#include "engine/util/error.h"
#include "host/io/text_numbers.h"

namespace uniplane::host {
namespace {

std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

}  // namespace

PoseFileContents read_pose_file(const std::string& path) {
  return parse_pose_text(read_text_file(path), path);
}

PoseFileContents parse_pose_text(std::string_view text, const std::string& path) {
  const auto numbers = parse_numbers(text, path);
  if (numbers.size() != 16)
    throw Error(path + ": a pose file must hold 16 numbers (a 4x4 camera-to-world matrix), it holds " +
                std::to_string(numbers.size()));
  PoseFileContents out;
  for (int i = 0; i < 16; ++i) {
    out.matrix(i / 4, i % 4) = numbers[i].value;
    if (!std::isfinite(numbers[i].value) && out.finite) {
      out.finite = false;
      out.first_non_finite_line = numbers[i].line;
    }
  }
  return out;
}

Eigen::Matrix4d check_rigid_pose(const Eigen::Matrix4d& pose, const std::string& where) {
  for (int i = 0; i < 16; ++i)
    if (!std::isfinite(pose(i / 4, i % 4)))
      throw Error(where + ": pose entry (" + std::to_string(i / 4) + "," + std::to_string(i % 4) + ") is " +
                  num(pose(i / 4, i % 4)) + "; a pose must be finite");
  const Eigen::RowVector4d bottom = pose.row(3);
  if ((bottom - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > kBottomRowTolerance)
    throw Error(where + ": the bottom row of a 4x4 pose must be 0 0 0 1, it is " + num(bottom[0]) + " " +
                num(bottom[1]) + " " + num(bottom[2]) + " " + num(bottom[3]));
  const Eigen::Matrix3d R = pose.topLeftCorner<3, 3>();
  const double err = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(err < kRotationTolerance))
    throw Error(where + ": the rotation (upper-left 3x3) is not orthonormal: max|RᵀR − I| = " + num(err) +
                " (tolerance " + num(kRotationTolerance) + "; is the pose scaled or not camera-to-world?)");
  if (R.determinant() <= 0)
    throw Error(where + ": the rotation (upper-left 3x3) has det = " + num(R.determinant()) +
                " (a reflection); a camera pose needs det > 0");
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix4d out = pose;
  out.topLeftCorner<3, 3>() = svd.matrixU() * svd.matrixV().transpose();
  out.row(3) << 0, 0, 0, 1;
  return out;
}

Eigen::Matrix3d check_intrinsics(const Eigen::Matrix3d& K, const std::string& where) {
  for (int i = 0; i < 9; ++i)
    if (!std::isfinite(K(i / 3, i % 3))) throw Error(where + ": intrinsics must be finite");
  if (!(K(0, 0) > 0) || !(K(1, 1) > 0))
    throw Error(where + ": intrinsics need fx > 0 and fy > 0, got fx = " + num(K(0, 0)) +
                ", fy = " + num(K(1, 1)));
  if (std::abs(K(1, 0)) > 1e-9 || std::abs(K(2, 0)) > 1e-9 || std::abs(K(2, 1)) > 1e-9 ||
      std::abs(K(2, 2) - 1) > 1e-9)
    throw Error(where + ": intrinsics must have the form [fx s cx; 0 fy cy; 0 0 1]");
  return K;
}

Eigen::Matrix3d read_intrinsics_file(const std::string& path) {
  return parse_intrinsics_text(read_text_file(path), path);
}

Eigen::Matrix3d parse_intrinsics_text(std::string_view text, const std::string& path) {
  const auto n = parse_numbers(text, path);
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  if (n.size() == 9 || n.size() == 16) {
    const int stride = n.size() == 9 ? 3 : 4;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) K(r, c) = n[r * stride + c].value;
  } else if (n.size() == 4) {
    K(0, 0) = n[0].value;
    K(1, 1) = n[1].value;
    K(0, 2) = n[2].value;
    K(1, 2) = n[3].value;
  } else {
    throw Error(path +
                ": an intrinsics file must hold 9 numbers (3x3 K), 16 (4x4) or 4 (fx fy cx cy), it "
                "holds " +
                std::to_string(n.size()));
  }
  return check_intrinsics(K, path);
}

void check_image_matches_intrinsics(const Eigen::Matrix3d& K, int width, int height,
                                    const std::string& image_path, const std::string& k_source) {
  const double cx = K(0, 2), cy = K(1, 2);
  if (std::abs(cx - 0.5 * width) > 0.25 * width || std::abs(cy - 0.5 * height) > 0.25 * height)
    throw Error(image_path + ": image is " + std::to_string(width) + "x" + std::to_string(height) +
                " but the principal point (" + num(cx) + ", " + num(cy) + ") from " + k_source +
                " is not in its central half (|cx − W/2| ≤ W/4, |cy − H/2| ≤ H/4): the intrinsics are "
                "for another image size");
}

Eigen::Matrix3d scale_intrinsics(const Eigen::Matrix3d& K, int w0, int h0, int w1, int h1) {
  Eigen::Matrix3d out = K;
  out.row(0) *= static_cast<double>(w1) / w0;
  out.row(1) *= static_cast<double>(h1) / h0;
  return out;
}

}  // namespace uniplane::host
