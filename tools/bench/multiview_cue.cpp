#include "tools/bench/multiview_cue.h"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <vector>

#include "engine/util/error.h"
#include "host/pipeline/synth_fragment.h"
#include "host/synth/scene_generator.h"

namespace uniplane::bench {

namespace {

constexpr std::array<double, 7> kDeltas{-0.32, -0.16, -0.08, 0.0, 0.08, 0.16, 0.32};
constexpr int kZero = 3;  // index of delta 0
constexpr std::array<const char*, 3> kKinds{"floor", "wall", "other"};

struct KindSums {
  int64_t pixels = 0;
  std::array<double, kDeltas.size()> std{};
  double parallax = 0;  // pixels the projections move for +16 cm, summed over (pixel, view)
  int64_t parallax_n = 0;
};

// Bilinear RGB / 255 of an 8-bit frame at (u, v), inside [0, w - 1] x [0, h - 1].
Eigen::Vector3d sample(const host::synth::RenderedFrame& f, double u, double v) {
  const int x0 = std::min(int(u), f.width - 2), y0 = std::min(int(v), f.height - 2);
  const double ax = u - x0, ay = v - y0;
  Eigen::Vector3d c;
  for (int k = 0; k < 3; ++k) {
    auto at = [&](int x, int y) { return double(f.rgb[size_t((y * f.width + x) * 3 + k)]); };
    c[k] = ((1 - ax) * (1 - ay) * at(x0, y0) + ax * (1 - ay) * at(x0 + 1, y0) +
            (1 - ax) * ay * at(x0, y0 + 1) + ax * ay * at(x0 + 1, y0 + 1)) /
           255.0;
  }
  return c;
}

bool project(const host::CameraView& cam, const Eigen::Vector3d& world, Eigen::Vector3d& uvz) {
  const Eigen::Vector3d q = (cam.pose.inverse() * world.homogeneous()).head<3>();
  if (q.z() <= 0.05) return false;
  uvz = {cam.K(0, 0) * q.x() / q.z() + cam.K(0, 1) * q.y() / q.z() + cam.K(0, 2),
         cam.K(1, 1) * q.y() / q.z() + cam.K(1, 2), q.z()};
  return uvz.x() >= 0 && uvz.y() >= 0 && uvz.x() <= cam.width - 1 && uvz.y() <= cam.height - 1;
}

// Mean over the channels of the colours' std across the views.
double colour_std(const std::vector<Eigen::Vector3d>& cs) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
  for (const auto& c : cs) {
    sum += c;
    sum2 += c.cwiseProduct(c);
  }
  const double n = double(cs.size());
  const Eigen::Vector3d mean = sum / n;
  return (sum2 / n - mean.cwiseProduct(mean)).cwiseMax(0.0).cwiseSqrt().mean();
}

void print_row(std::ostream& out, const std::string& label, const char* kind, const KindSums& s) {
  char line[256];
  int n = std::snprintf(line, sizeof line, "%-14s %-6s %7lld", label.c_str(), kind, (long long)s.pixels);
  for (size_t d = 0; d < kDeltas.size(); ++d)
    n += std::snprintf(line + n, sizeof line - size_t(n), " %6.2f",
                       s.pixels ? 255.0 * s.std[d] / s.pixels : 0.0);
  const double at0 = s.std[kZero], at16 = 0.5 * (s.std[1] + s.std[5]);
  std::snprintf(line + n, sizeof line - size_t(n), " %8.2f %9.2f\n", at0 > 0 ? at16 / at0 : 0.0,
                s.parallax_n ? s.parallax / double(s.parallax_n) : 0.0);
  out << line;
}

}  // namespace

void run_multiview_cue(vk::Context& ctx, const MultiviewCueOptions& o, std::ostream& out) {
  if (o.scenes < 1 || o.views < 3 || o.frame_step < 1 || o.pixel_step < 1)
    throw Error(
        "bench multiview-cue: --scenes must be >= 1, --views >= 3, --frame-step and --pixel-step >= 1");
  out << "bench multiview-cue: scenes " << o.first_seed << ".." << o.first_seed + uint64_t(o.scenes) - 1
      << ", " << o.views << " views " << o.frame_step << " frames apart at " << o.width << "x" << o.height
      << "; the middle view's pixels by plane kind; colour std across the views (8-bit levels) of the point "
         "moved by delta along the pixel's ray\n";
  out << "scene          kind    pixels";
  for (double d : kDeltas) {
    char h[16];
    std::snprintf(h, sizeof h, " %+6.2f", d);
    out << h;
  }
  out << " std16/std0 px/16cm\n";
  std::array<KindSums, kKinds.size()> all{};
  for (int s = 0; s < o.scenes; ++s) {
    const uint64_t seed = o.first_seed + uint64_t(s);
    pipeline::SynthFragmentOptions so;
    so.scene_seed = seed;
    so.views = o.views;
    so.frame_step = o.frame_step;
    so.width = o.width;
    so.height = o.height;
    so.occupancy_strides = {};
    const pipeline::SynthFragment sf = pipeline::synth_fragment(ctx, so);
    const host::synth::SynthScene scene = host::synth::generate_scene(seed);
    const auto& cams = sf.inputs.views;
    const int mid = o.views / 2;
    const host::synth::RenderedFrame& fm = sf.frames[size_t(mid)];
    const Eigen::Vector3d centre = cams[size_t(mid)].pose.block<3, 1>(0, 3);
    std::array<KindSums, kKinds.size()> sums{};
    for (int y = 0; y < fm.height; y += o.pixel_step)
      for (int x = 0; x < fm.width; x += o.pixel_step) {
        const size_t px = size_t(y * fm.width + x);
        const int id = fm.ids[px];
        const float depth = fm.depth[px];
        if (id < 0 || depth <= 0) continue;
        const auto kind = scene.planes[size_t(id)].kind;
        const int k = kind == host::synth::PlaneKind::floor  ? 0
                      : kind == host::synth::PlaneKind::wall ? 1
                                                             : 2;
        const Eigen::Vector3d cam_ray = cams[size_t(mid)].K.inverse() * Eigen::Vector3d(x, y, 1);
        const Eigen::Vector3d ray = cams[size_t(mid)].pose.topLeftCorner<3, 3>() * cam_ray.normalized();
        const double dist = cam_ray.norm() * depth;
        // The views that see this surface point (not an occluder in front of it).
        std::vector<int> seen;
        for (int v = 0; v < o.views; ++v) {
          Eigen::Vector3d uvz;
          if (v == mid || !project(cams[size_t(v)], centre + dist * ray, uvz)) continue;
          const auto& f = sf.frames[size_t(v)];
          const float d = f.depth[size_t(std::lround(uvz.y()) * f.width + std::lround(uvz.x()))];
          if (d > 0 && std::abs(d - uvz.z()) < 0.05 + 0.02 * uvz.z()) seen.push_back(v);
        }
        if (seen.size() < 2) continue;
        std::array<double, kDeltas.size()> stds{};
        bool inside = true;
        for (size_t di = 0; di < kDeltas.size() && inside; ++di) {
          std::vector<Eigen::Vector3d> cs{sample(fm, x, y)};
          for (int v : seen) {
            Eigen::Vector3d uvz;
            if (!project(cams[size_t(v)], centre + (dist + kDeltas[di]) * ray, uvz)) {
              inside = false;
              break;
            }
            cs.push_back(sample(sf.frames[size_t(v)], uvz.x(), uvz.y()));
          }
          stds[di] = inside ? colour_std(cs) : 0;
        }
        if (!inside) continue;
        KindSums& ks = sums[size_t(k)];
        ++ks.pixels;
        for (size_t di = 0; di < kDeltas.size(); ++di) ks.std[di] += stds[di];
        for (int v : seen) {
          Eigen::Vector3d a, b;
          if (project(cams[size_t(v)], centre + dist * ray, a) &&
              project(cams[size_t(v)], centre + (dist + 0.16) * ray, b)) {
            ks.parallax += (b - a).head<2>().norm();
            ++ks.parallax_n;
          }
        }
      }
    const Eigen::Vector3d c0 = cams.front().pose.block<3, 1>(0, 3), c1 = cams.back().pose.block<3, 1>(0, 3);
    char label[64];
    std::snprintf(label, sizeof label, "%llu %.2fm", (unsigned long long)seed, (c1 - c0).norm());
    for (size_t k = 0; k < kKinds.size(); ++k) {
      if (sums[k].pixels) print_row(out, label, kKinds[k], sums[k]);
      all[k].pixels += sums[k].pixels;
      for (size_t d = 0; d < kDeltas.size(); ++d) all[k].std[d] += sums[k].std[d];
      all[k].parallax += sums[k].parallax;
      all[k].parallax_n += sums[k].parallax_n;
    }
  }
  for (size_t k = 0; k < kKinds.size(); ++k)
    if (all[k].pixels) print_row(out, "all scenes", kKinds[k], all[k]);
  out << "(the label's metres: the fragment's first-to-last camera baseline; std16/std0: the std at +-16 cm "
         "over "
         "the std at the true depth, 1 = the views say nothing about depth there; px/16cm: how far a 16 cm "
         "depth error moves the point in the other views, mean over pixels and views)\n";
}

}  // namespace uniplane::bench
