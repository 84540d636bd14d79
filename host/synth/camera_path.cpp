#include "host/synth/camera_path.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "engine/util/error.h"
#include "host/synth/synth_rng.h"

namespace uniplane::host::synth {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180;

// A smooth random signal in about [-1, 1]: three sinusoids of random frequency in [f_lo, f_hi] Hz.
struct Wobble {
  std::array<double, 3> freq{}, phase{};
  Wobble(Rng& rng, double f_lo, double f_hi) {
    for (int i = 0; i < 3; ++i) {
      freq[size_t(i)] = rng.uniform(f_lo, f_hi);
      phase[size_t(i)] = rng.uniform(0, 2 * kPi);
    }
  }
  double operator()(double t) const {
    return (std::sin(2 * kPi * freq[0] * t + phase[0]) + 0.6 * std::sin(2 * kPi * freq[1] * t + phase[1]) +
            0.35 * std::sin(2 * kPi * freq[2] * t + phase[2])) /
           1.95;
  }
};

Eigen::Vector2d catmull_rom(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& p2,
                            const Eigen::Vector2d& p3, double t) {
  const double t2 = t * t, t3 = t2 * t;
  return 0.5 * ((2 * p1) + (-p0 + p2) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t2 +
                (-p0 + 3 * p1 - 3 * p2 + p3) * t3);
}

bool segment_free(const SynthScene& s, const Eigen::Vector2d& a, const Eigen::Vector2d& b, double margin,
                  double clearance) {
  const int steps = std::max(1, int(std::ceil((b - a).norm() / 0.03)));
  for (int i = 0; i <= steps; ++i)
    if (!s.is_free(a + (b - a) * (double(i) / steps), margin, clearance)) return false;
  return true;
}

Eigen::Vector2d random_free_point(const SynthScene& s, Rng& rng, double margin, double clearance) {
  const Eigen::Vector2d lo = s.footprint_min(), hi = s.footprint_max();
  for (int tries = 0; tries < 20000; ++tries) {
    const Eigen::Vector2d p(rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()));
    if (s.is_free(p, margin, clearance)) return p;
  }
  throw Error("synth: camera_path: scene " + std::to_string(s.seed) + " has no free floor for the camera");
}

// Waypoints joined by free straight segments (with extra margin), at least `length` long in total.
std::vector<Eigen::Vector2d> waypoints(const SynthScene& s, Rng& rng, double length, double margin,
                                       double clearance) {
  std::vector<Eigen::Vector2d> pts{random_free_point(s, rng, margin, clearance)};
  double total = 0;
  while (total < length) {
    bool moved = false;
    for (int tries = 0; tries < 200 && !moved; ++tries) {
      const double a = rng.uniform(0, 2 * kPi), r = rng.uniform(0.6, 2.0);
      const Eigen::Vector2d q = pts.back() + r * Eigen::Vector2d(std::cos(a), std::sin(a));
      if (!segment_free(s, pts.back(), q, margin, clearance)) continue;
      pts.push_back(q);
      total += r;
      moved = true;
    }
    if (!moved) {
      // Boxed in: turn back along the way we came (or stay, for a single point).
      pts.push_back(pts.size() > 1 ? pts[pts.size() - 2] : pts.back());
      total += (pts.back() - pts[pts.size() - 2]).norm() + 0.3;
    }
  }
  return pts;
}

// Dense samples of the curve through the waypoints (Catmull-Rom, or the polyline when `smooth` is off).
std::vector<Eigen::Vector2d> dense_curve(const std::vector<Eigen::Vector2d>& w, bool smooth) {
  std::vector<Eigen::Vector2d> out{w.front()};
  for (size_t i = 0; i + 1 < w.size(); ++i) {
    const Eigen::Vector2d& p0 = w[i == 0 ? 0 : i - 1];
    const Eigen::Vector2d& p3 = w[std::min(i + 2, w.size() - 1)];
    const int steps = std::max(2, int(std::ceil((w[i + 1] - w[i]).norm() / 0.01)));
    for (int k = 1; k <= steps; ++k) {
      const double t = double(k) / steps;
      out.push_back(smooth ? catmull_rom(p0, w[i], w[i + 1], p3, t)
                           : Eigen::Vector2d(w[i] + t * (w[i + 1] - w[i])));
    }
  }
  return out;
}

Eigen::Matrix4d pose_from_angles(const Eigen::Vector3d& centre, double yaw, double pitch, double roll) {
  const Eigen::Vector3d forward(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw),
                                std::sin(pitch));
  const Eigen::Vector3d right0 = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down0 = forward.cross(right0);
  const Eigen::Vector3d right = std::cos(roll) * right0 + std::sin(roll) * down0;
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
  pose.block<3, 1>(0, 0) = right;
  pose.block<3, 1>(0, 1) = down;
  pose.block<3, 1>(0, 2) = forward;
  pose.block<3, 1>(0, 3) = centre;
  return pose;
}

}  // namespace

Eigen::Matrix3d scannet_like_K(int width, int height) {
  const double f = 577.87 * width / 640.0;
  Eigen::Matrix3d K;
  K << f, 0, (width - 1) / 2.0, 0, f, (height - 1) / 2.0, 0, 0, 1;
  return K;
}

std::vector<Eigen::Matrix4d> camera_path(const SynthScene& scene, int frames, uint64_t seed,
                                         const CameraPathOptions& o) {
  if (frames < 1) throw Error("synth: camera_path needs at least one frame");
  Rng rng(derive_seed(seed, 2));
  const double duration = (frames - 1) / o.fps;
  // Speed: a base speed with a slow swing, peaking at 0.9 of the limit or less.
  const double v0 = rng.uniform(0.35, 0.65) * o.max_speed, swing = 0.35, v_period = rng.uniform(4, 8);
  const double v_phase = rng.uniform(0, 2 * kPi);
  auto arc_at = [&](double t) {
    const double w = 2 * kPi / v_period;
    return v0 * (t - swing / w * (std::cos(w * t + v_phase) - std::cos(v_phase)));
  };
  const double needed = arc_at(duration) + 0.05;

  // Waypoints with an extra 0.1 m of margin, so that the smoothed curve stays clear; retries, then the
  // polyline itself, which is clear by construction.
  std::vector<Eigen::Vector2d> curve;
  for (int attempt = 0; attempt < 40 && curve.empty(); ++attempt) {
    const auto w = waypoints(scene, rng, needed, o.wall_margin + 0.1, o.clearance + 0.1);
    auto c = dense_curve(w, attempt < 39);
    if (std::all_of(c.begin(), c.end(),
                    [&](const auto& p) { return scene.is_free(p, o.wall_margin, o.clearance); }))
      curve = std::move(c);
  }
  if (curve.empty())
    throw Error("synth: camera_path found no clear path in scene " + std::to_string(scene.seed));
  std::vector<double> arc(curve.size(), 0);
  for (size_t i = 1; i < curve.size(); ++i) arc[i] = arc[i - 1] + (curve[i] - curve[i - 1]).norm();
  auto position_at = [&](double s) {
    if (s >= arc.back()) return curve.back();
    const size_t i = size_t(std::upper_bound(arc.begin(), arc.end(), s) - arc.begin());
    const double span = arc[i] - arc[i - 1];
    const double f = span > 0 ? (s - arc[i - 1]) / span : 0;
    return Eigen::Vector2d(curve[i - 1] + f * (curve[i] - curve[i - 1]));
  };

  // Look towards the middle of the room at first, then sweep.
  const Eigen::Vector2d mid = 0.5 * (scene.footprint_min() + scene.footprint_max());
  const Eigen::Vector2d to_mid = mid - curve.front();
  const double yaw0 = std::atan2(to_mid.y(), to_mid.x()) + rng.uniform(-40, 40) * kDeg;
  const double drift = (rng.chance(0.5) ? 1 : -1) * rng.uniform(8, 20) * kDeg;
  const double sweep = rng.uniform(20, 45) * kDeg, sweep_period = rng.uniform(6, 10),
               sweep_phase = rng.uniform(0, 2 * kPi);
  const double pitch0 = rng.uniform(-25, -8) * kDeg;
  const double h0 = rng.uniform(o.min_height + 0.15, o.max_height - 0.15);
  const Wobble pitch_w(rng, 0.05, 0.4), roll_w(rng, 0.05, 0.4), height_w(rng, 0.05, 0.3);
  const Wobble shake_a(rng, 1.5, 3.5), shake_b(rng, 1.5, 3.5), shake_c(rng, 1.5, 3.5);

  std::vector<Eigen::Matrix4d> poses;
  poses.reserve(size_t(frames));
  for (int k = 0; k < frames; ++k) {
    const double t = k / o.fps;
    const Eigen::Vector2d xy = position_at(arc_at(t));
    const double z = std::clamp(h0 + 0.04 * height_w(t) + 0.002 * shake_c(t), o.min_height, o.max_height);
    const double yaw = yaw0 + drift * t + sweep * std::sin(2 * kPi * t / sweep_period + sweep_phase) +
                       0.3 * kDeg * shake_a(t);
    const double pitch = pitch0 + 5 * kDeg * pitch_w(t) + 0.3 * kDeg * shake_b(t);
    const double roll = 2.5 * kDeg * roll_w(t) + 0.3 * kDeg * shake_c(t + 0.37);
    poses.push_back(pose_from_angles({xy.x(), xy.y(), z}, yaw, pitch, roll));
  }
  return poses;
}

}  // namespace uniplane::host::synth
