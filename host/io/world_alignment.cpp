#include "host/io/world_alignment.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>

#include "engine/util/error.h"
#include "host/io/floor_height.h"
#include "host/io/surface_samples.h"
#include "host/io/text_numbers.h"
#include "host/io/world_up.h"

namespace uniplane::host {
namespace {

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / std::numbers::pi;
}

std::string vec(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s.precision(4);
  s << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

std::vector<Eigen::Matrix4d> poses_of(const Scene& scene) {
  std::vector<Eigen::Matrix4d> poses;
  poses.reserve(scene.frames.size());
  for (const auto& f : scene.frames) poses.push_back(f.pose);
  return poses;
}

}  // namespace

Eigen::Vector3d read_gravity_file(const std::string& path) {
  const auto n = read_numbers(path);
  if (n.size() != 3)
    throw Error(path + ": a gravity file must hold 3 numbers (a unit vector pointing down), it holds " +
                std::to_string(n.size()));
  const Eigen::Vector3d g(n[0].value, n[1].value, n[2].value);
  if (!g.allFinite()) throw Error(path + ": the gravity vector must be finite");
  if (std::abs(g.norm() - 1) > 0.05)
    throw Error(path + ": the gravity vector must be a unit vector (norm 1 ± 0.05), its norm is " +
                std::to_string(g.norm()));
  return g.normalized();
}

Eigen::Matrix3d rotation_up_to_z(const Eigen::Vector3d& up) {
  return Eigen::Quaterniond::FromTwoVectors(up.normalized(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

WorldAlignment compute_world_alignment(const std::vector<Eigen::Matrix4d>& poses, bool has_depth,
                                       const std::function<std::vector<SurfaceSample>()>& surfaces_of,
                                       const std::string& gravity_file, bool world_z_up,
                                       const SceneReadOptions& options) {
  WorldAlignment a;
  std::ostringstream detail;
  std::error_code ec;
  std::vector<SurfaceSample> samples;  // input world; made at most once
  bool sampled = false;
  auto surfaces = [&]() -> const std::vector<SurfaceSample>& {
    if (!sampled) samples = surfaces_of(), sampled = true;
    return samples;
  };

  if (options.up) {
    if (!options.up->allFinite() || options.up->norm() < 1e-9)
      throw Error("--up " + vec(*options.up) + ": the up vector must be finite and non-zero");
    a.up_source = UpSource::option;
    a.up_input = options.up->normalized();
  } else if (options.use_gravity_file && !gravity_file.empty() &&
             std::filesystem::is_regular_file(gravity_file, ec)) {
    a.up_source = UpSource::gravity_file;
    a.up_input = -read_gravity_file(gravity_file);
  } else if (world_z_up) {
    a.up_source = UpSource::layout;
    a.up_input = Eigen::Vector3d::UnitZ();
  } else if (options.estimate_up) {
    const UpEstimate cams = estimate_up_from_cameras(poses);
    a.up_source = UpSource::cameras;
    a.up_input = cams.up;
    detail << cams.detail;
    if (options.refine_up_with_depth && has_depth) {
      std::string why;
      if (auto refined = refine_up_with_normals(surfaces(), cams.up, &why)) {
        a.up_source = UpSource::cameras_and_depth;
        a.up_input = refined->up;
        detail << "; " << refined->detail;
      } else {
        detail << "; " << why;
      }
    }
  } else {
    a.up_source = UpSource::assumed;
    a.up_input = Eigen::Vector3d::UnitZ();
  }
  if (a.up_source == UpSource::option || a.up_source == UpSource::gravity_file) {
    const UpEstimate cams = estimate_up_from_cameras(poses);
    std::ostringstream c;
    c.precision(3);
    c << "the camera-axes estimate " << vec(cams.up) << " is " << angle_deg(cams.up, a.up_input) << "° away";
    detail << c.str();
  }
  a.tilt_deg = angle_deg(a.up_input, Eigen::Vector3d::UnitZ());

  const Eigen::Matrix3d R = rotation_up_to_z(a.up_input);
  std::vector<double> camera_z;
  for (const auto& p : poses) camera_z.push_back((R * p.topRightCorner<3, 1>()).z());
  std::nth_element(camera_z.begin(), camera_z.begin() + camera_z.size() / 2, camera_z.end());
  const double median_z = camera_z.empty() ? 0.0 : camera_z[camera_z.size() / 2];

  FloorMode floor = options.floor;
  if (floor == FloorMode::automatic)
    floor = a.up_source == UpSource::layout ? FloorMode::keep : FloorMode::depth;
  a.floor_shift_m = 0;
  a.floor_source = "kept";
  if (floor == FloorMode::depth && has_depth) {
    std::vector<SurfaceSample> rotated = surfaces();
    for (auto& s : rotated) s.point = R * s.point, s.normal = R * s.normal;
    std::string why;
    if (auto z = floor_height_from_samples(rotated, median_z, &why)) {
      a.floor_shift_m = -*z;
      a.floor_source = "depth";
    } else {
      detail << (detail.tellp() > 0 ? "; " : "") << why;
      floor = FloorMode::camera_height;
    }
  } else if (floor == FloorMode::depth) {
    floor = FloorMode::camera_height;
  }
  if (floor == FloorMode::camera_height) {
    a.floor_shift_m = options.assumed_camera_height_m - median_z;
    a.floor_source = "camera height";
  }

  a.world_from_input = Eigen::Matrix4d::Identity();
  a.world_from_input.topLeftCorner<3, 3>() = R;
  a.world_from_input(2, 3) = a.floor_shift_m;
  a.detail = detail.str();
  return a;
}

void align_world(Scene& scene, bool world_z_up, const SceneReadOptions& options) {
  const std::string gravity_file = (std::filesystem::path(scene.root) / "gravity-direction.txt").string();
  scene.alignment = compute_world_alignment(
      poses_of(scene), scene.has_depth(), [&] { return sample_scene_surfaces(scene); }, gravity_file,
      world_z_up, options);
  for (auto& f : scene.frames) {
    f.pose = scene.alignment.world_from_input * f.pose;
    f.pose.row(3) << 0, 0, 0, 1;
  }
}

}  // namespace uniplane::host
