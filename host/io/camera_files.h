// Pose and intrinsics files, and the rules a camera must obey before the rest of the system sees it.
// Every violation is an Error naming the file (and line where there is one) and the rule broken.
#pragma once

#include <Eigen/Core>

#include <string>
#include <string_view>

namespace uniplane::host {

// A rotation is accepted when max|RᵀR − I| < kRotationTolerance and det R > 0; it is then projected to
// the nearest rotation (SVD), so that text files printed with 7-8 digits give exact rotations.
inline constexpr double kRotationTolerance = 1e-3;
// The bottom row of a 4x4 pose must be 0 0 0 1 within this.
inline constexpr double kBottomRowTolerance = 1e-6;

struct PoseFileContents {
  Eigen::Matrix4d matrix;  // as written, row-major 4x4
  bool finite = true;      // false when any entry is inf or nan (ScanNet's "invalid pose" marker)
  int first_non_finite_line = 0;
};

// Reads 16 numbers (a row-major 4x4 matrix). Throws Error when the file is missing, holds a token that is
// not a number, or holds other than 16 numbers. Non-finite entries are reported, not thrown.
PoseFileContents read_pose_file(const std::string& path);
// The same rules for a pose file's text in memory; `source` names it in errors.
PoseFileContents parse_pose_text(std::string_view text, const std::string& source);

// Checks a camera-to-world matrix (all entries finite, bottom row 0 0 0 1, orthonormal rotation with
// det > 0) and returns it with the rotation re-orthonormalised. `where` names the source in errors.
Eigen::Matrix4d check_rigid_pose(const Eigen::Matrix4d& pose, const std::string& where);

// Reads intrinsics: 9 numbers (3x3), 16 (4x4; the upper-left 3x3 is used, as ScanNet's
// intrinsic_color.txt) or 4 (fx fy cx cy). The result passes check_intrinsics.
Eigen::Matrix3d read_intrinsics_file(const std::string& path);
Eigen::Matrix3d parse_intrinsics_text(std::string_view text, const std::string& source);

// fx, fy > 0, all finite, bottom row 0 0 1.
Eigen::Matrix3d check_intrinsics(const Eigen::Matrix3d& K, const std::string& where);

// The principal point must lie in the central half of the image (|cx − W/2| ≤ W/4, |cy − H/2| ≤ H/4):
// real lenses are within a few percent of the centre, and a K made for another resolution (e.g. ScanNet's
// 1296x968 K with 640x480 images) breaks this. Throws Error naming the image and the K source.
void check_image_matches_intrinsics(const Eigen::Matrix3d& K, int width, int height,
                                    const std::string& image_path, const std::string& k_source);

// fx fy cx cy scaled from an image of size (w0, h0) to (w1, h1).
Eigen::Matrix3d scale_intrinsics(const Eigen::Matrix3d& K, int w0, int h0, int w1, int h1);

}  // namespace uniplane::host
