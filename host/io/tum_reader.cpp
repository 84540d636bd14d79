// TUM RGB-D: rgb.txt and depth.txt ("timestamp filename" per line), groundtruth.txt ("t tx ty tz qx qy qz
// qw": colour-camera-to-world, Hamilton quaternion), '#' comments. Each rgb frame takes the nearest
// groundtruth pose and the nearest depth image in time; frames with none within the tolerance are
// skipped (one warning line each kind). Depth is uint16 with 5000 units per metre.
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/util/error.h"
#include "engine/util/input_limits.h"
#include "host/io/camera_files.h"
#include "host/io/layout_readers.h"
#include "host/io/text_numbers.h"

namespace uniplane::host {

namespace fs = std::filesystem;

namespace {

struct Stamped {
  double t;
  std::string text;  // the timestamp as written (frame id) or the file name
  std::string file;
  Eigen::Matrix4d pose;
  int line;
};

std::vector<Stamped> read_file_list(const fs::path& path) {
  std::vector<Stamped> out;
  const auto lines = read_lines(path.string());
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string where = path.string() + ":" + std::to_string(i + 1);
    const auto f = split_fields(lines[i]);
    if (f.empty()) continue;
    if (f.size() != 2)
      throw Error(where + ": expected 'timestamp filename', got " + std::to_string(f.size()) + " fields");
    const double t = parse_number(f[0], where);
    if (!std::isfinite(t)) throw Error(where + ": timestamp must be finite");
    if (out.size() == limits::kMaxFramesPerScene)
      throw limits::input_limit_error(path.string(), "the number of entries", out.size() + 1,
                                      limits::kMaxFramesPerScene);
    out.push_back({t, f[0], (path.parent_path() / f[1]).string(), Eigen::Matrix4d::Identity(),
                   static_cast<int>(i + 1)});
  }
  std::stable_sort(out.begin(), out.end(), [](const Stamped& a, const Stamped& b) { return a.t < b.t; });
  return out;
}

std::vector<Stamped> read_groundtruth(const fs::path& path) {
  std::vector<Stamped> out;
  const auto lines = read_lines(path.string());
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string where = path.string() + ":" + std::to_string(i + 1);
    const auto f = split_fields(lines[i]);
    if (f.empty()) continue;
    if (f.size() != 8)
      throw Error(where + ": expected 't tx ty tz qx qy qz qw' (8 numbers), got " + std::to_string(f.size()) +
                  " fields");
    double v[8];
    for (int k = 0; k < 8; ++k) {
      v[k] = parse_number(f[k], where);
      if (!std::isfinite(v[k])) throw Error(where + ": field " + std::to_string(k + 1) + " is not finite");
    }
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1) > 1e-2)
      throw Error(where + ": quaternion (qx qy qz qw) has norm " + std::to_string(q.norm()) +
                  "; it must be a unit quaternion (1 ± 0.01)");
    if (out.size() == limits::kMaxFramesPerScene)
      throw limits::input_limit_error(path.string(), "the number of poses", out.size() + 1,
                                      limits::kMaxFramesPerScene);
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = q.normalized().toRotationMatrix();
    T.topRightCorner<3, 1>() << v[1], v[2], v[3];
    out.push_back({v[0], f[0], "", check_rigid_pose(T, where), static_cast<int>(i + 1)});
  }
  std::stable_sort(out.begin(), out.end(), [](const Stamped& a, const Stamped& b) { return a.t < b.t; });
  return out;
}

// The entry nearest to t, or nullptr when none is within tolerance.
const Stamped* nearest(const std::vector<Stamped>& list, double t, double tolerance) {
  auto it = std::lower_bound(list.begin(), list.end(), t, [](const Stamped& s, double v) { return s.t < v; });
  const Stamped* best = nullptr;
  if (it != list.end()) best = &*it;
  if (it != list.begin() && (!best || t - std::prev(it)->t <= best->t - t)) best = &*std::prev(it);
  return best && std::abs(best->t - t) <= tolerance ? best : nullptr;
}

Eigen::Matrix3d tum_camera_K(const std::string& camera) {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  auto set = [&K](double fx, double fy, double cx, double cy) {
    K(0, 0) = fx, K(1, 1) = fy, K(0, 2) = cx, K(1, 2) = cy;
  };
  // TUM's published colour-camera calibrations (vision.in.tum.de, "intrinsic_calibration"); "default"
  // is the value TUM gives for converting its registered depth images.
  if (camera == "fr1")
    set(517.3, 516.5, 318.6, 255.3);
  else if (camera == "fr2")
    set(520.9, 521.0, 325.1, 249.7);
  else if (camera == "fr3")
    set(535.4, 539.2, 320.1, 247.6);
  else if (camera == "default")
    set(525.0, 525.0, 319.5, 239.5);
  else
    throw Error("TUM camera '" + camera + "' is unknown (fr1, fr2, fr3 or default)");
  return K;
}

std::string camera_from_folder_name(const fs::path& dir) {
  const std::string name = fs::absolute(dir).lexically_normal().string();
  for (const char* c : {"freiburg1", "freiburg2", "freiburg3"})
    if (name.find(c) != std::string::npos) return std::string("fr") + c[8];
  return "";
}

}  // namespace

LayoutRead read_tum_folder(const fs::path& dir, const SceneReadOptions& options) {
  LayoutRead out;
  Scene& scene = out.scene;
  scene.layout = SceneLayout::tum;
  scene.depth_encoding.metres_per_unit = 1.0 / 5000.0;
  scene.depth_encoding.max_value_invalid = false;

  // The lists first, so that a folder that is not TUM at all says so before asking for intrinsics.
  const auto rgb = read_file_list(dir / "rgb.txt");
  Eigen::Matrix3d K;
  if (auto k = intrinsics_override(options, &out.k_source)) {
    K = *k;
  } else {
    const std::string camera = options.tum_camera.empty() ? camera_from_folder_name(dir) : options.tum_camera;
    if (camera.empty())
      throw Error(dir.string() +
                  ": TUM RGB-D needs intrinsics: give them (fx,fy,cx,cy or a file) or name the "
                  "camera (fr1, fr2, fr3, default); the folder name does not say freiburg1/2/3");
    K = tum_camera_K(camera);
    out.k_source = "the TUM " + camera + " calibration";
  }

  std::error_code ec;
  const bool has_depth_list = fs::is_regular_file(dir / "depth.txt", ec);
  const auto depth = has_depth_list ? read_file_list(dir / "depth.txt") : std::vector<Stamped>{};
  const auto gt = read_groundtruth(dir / "groundtruth.txt");
  const double tol = options.tum_max_time_difference_s;

  size_t no_pose = 0, no_depth = 0;
  for (const auto& r : rgb) {
    const Stamped* p = nearest(gt, r.t, tol);
    if (!p) {
      ++no_pose;
      scene.skipped.push_back({r.text, "no groundtruth pose within " + std::to_string(tol) + " s"});
      continue;
    }
    const Stamped* d = has_depth_list ? nearest(depth, r.t, tol) : nullptr;
    if (has_depth_list && !d) {
      ++no_depth;
      scene.skipped.push_back({r.text, "no depth image within " + std::to_string(tol) + " s"});
      continue;
    }
    Frame f;
    f.id = r.text;
    f.timestamp_s = r.t;
    f.K = f.K_depth = K;  // TUM's depth is registered to the colour camera
    f.pose = p->pose;
    f.color_path = r.file;
    f.depth_path = d ? d->file : "";
    f.pose_source = (dir / "groundtruth.txt").string() + ":" + std::to_string(p->line);
    scene.frames.push_back(std::move(f));
  }
  auto warn = [&](size_t n, const char* what) {
    if (n == 0) return;
    std::ostringstream w;
    w << "skipped " << n << " of " << rgb.size() << " rgb frames with no " << what << " within " << tol
      << " s";
    scene.warnings.push_back(w.str());
  };
  warn(no_pose, "groundtruth pose");
  warn(no_depth, "depth image");
  return out;
}

}  // namespace uniplane::host
