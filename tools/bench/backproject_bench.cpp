#include "tools/bench/backproject_bench.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "engine/ops/backproject.h"
#include "engine/ops/volume.h"
#include "engine/tensor.h"
#include "engine/vk/context.h"
#include "engine/vk/profiler.h"
#include "tools/bench/bench_util.h"

namespace uniplane::bench {

namespace {

// Camera-to-world looking from eye at target (OpenCV axes, world z up).
Eigen::Matrix4d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 1>(0, 0) = x;
  T.block<3, 1>(0, 1) = y;
  T.block<3, 1>(0, 2) = z;
  T.block<3, 1>(0, 3) = eye;
  return T;
}

struct Timing {
  double wall_ms = 0, gpu_ms = 0, flops = 0;
};

// Median wall time (submit to fence) and median summed device time of `record` over the repeats.
template <typename F>
Timing time_it(vk::Context& ctx, int repeats, F record) {
  auto once = [&] {
    const auto t0 = std::chrono::steady_clock::now();
    vk::Recorder rec(ctx);
    record(rec);
    rec.submit_and_wait();
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  };
  once();  // warm-up: pipelines, first touch
  ctx.profiler()->clear();
  std::vector<double> wall;
  for (int r = 0; r < repeats; ++r) wall.push_back(once());
  std::map<uint64_t, std::pair<double, double>> per_submission;  // ms, flops
  for (const vk::ProfiledDispatch& e : ctx.profiler()->events()) {
    per_submission[e.submission].first += e.ms();
    per_submission[e.submission].second += e.flops;
  }
  std::vector<double> gpu;
  double flops = 0;
  for (const auto& [s, v] : per_submission) {
    gpu.push_back(v.first);
    flops = v.second;
  }
  return {median(wall), median(gpu), flops};
}

}  // namespace

void run_backproject_bench(vk::Context& ctx, const BackprojectBenchOptions& o, std::ostream& out) {
  if (o.image_width < 32 || o.image_height < 32 || o.views < 1 || o.repeats < 1 || o.voxels_level1 < 1 ||
      o.voxels_level2 < 1)
    throw Error("bench backproject: image >= 32x32, views, repeats and voxel counts >= 1 required");
  if (!ctx.profiler()) throw Error("bench backproject: the context needs profiling on for kernel timestamps");
  const ops::FragmentGrid grid;  // 96³ at 4 cm, origin (0, 0, 0)
  std::mt19937 rng(1);

  // 9 keyframes 0.3 m apart walking past the fragment and looking into it.
  std::vector<Eigen::Matrix4d> w2c;
  for (int v = 0; v < o.views; ++v) {
    const Eigen::Vector3d eye(0.6 + 0.3 * v, -0.4, 1.5);
    w2c.push_back(look_at(eye, Eigen::Vector3d(1.92 + 0.1 * (v - 4), 1.92, 1.0)).inverse());
  }
  const double f = 0.9 * o.image_width;

  struct Level {
    int stride, channels, scale;  // scale: feature map = image / scale
    int64_t voxels;
  };
  const Level levels[3] = {{4, 80, 16, 13824}, {2, 40, 8, o.voxels_level1}, {1, 24, 4, o.voxels_level2}};
  out << "backproject on " << ctx.caps().name << ": one fragment (96^3 at 4 cm), " << o.views
      << " views, input " << o.image_width << "x" << o.image_height << ", median of " << o.repeats
      << " repeats; GPU = summed per-dispatch timestamps, wall = submit to fence\n";
  double total_fwd = 0, total_bwd = 0, total_fwd_wall = 0, total_bwd_wall = 0;
  for (int li = 0; li < 3; ++li) {
    const Level& L = levels[li];
    const int W = o.image_width / L.scale, H = o.image_height / L.scale, C = L.channels;
    const auto dims = ops::level_dims(grid, L.stride);
    const int64_t dense = int64_t(dims[0]) * dims[1] * dims[2];
    const int64_t N = std::min(L.voxels, dense);
    std::vector<int64_t> ids(static_cast<size_t>(dense));
    std::iota(ids.begin(), ids.end(), 0);
    if (N < dense) std::shuffle(ids.begin(), ids.end(), rng);
    ids.resize(size_t(N));
    std::sort(ids.begin(), ids.end());
    std::vector<int32_t> coords;
    for (int64_t id : ids) {
      const int32_t x = int32_t(id % dims[0]), y = int32_t(id / dims[0] % dims[1]),
                    z = int32_t(id / (int64_t(dims[0]) * dims[1]));
      coords.insert(coords.end(), {x * L.stride, y * L.stride, z * L.stride, 0});
    }
    std::uniform_real_distribution<float> u(-1, 1);
    std::vector<float> feat(size_t(o.views) * size_t(H) * size_t(W) * size_t(C));
    for (float& x : feat) x = u(rng);
    std::vector<ops::BackprojectView> views;
    for (int v = 0; v < o.views; ++v) {
      ops::BackprojectView bv;
      // PlanarRecon scales fx, fy, cx, cy by 1 / scale.
      bv.K = {f / L.scale, 0,           0.5 * o.image_width / L.scale,
              0,           f / L.scale, 0.5 * o.image_height / L.scale,
              0,           0,           1};
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) bv.world_to_camera[size_t(4 * r + c)] = w2c[size_t(v)](r, c);
      views.push_back(bv);
    }
    const ops::VoxelLevel level{L.stride, Tensor::from(ctx, {N, 4}, coords, "coords")};
    const Tensor features = Tensor::from(ctx, {o.views, H, W, C}, feat, "features");
    std::vector<float> g(size_t(N) * size_t(C));
    for (float& x : g) x = u(rng);
    const Tensor gm = Tensor::from(ctx, {N, C}, g, "grad_mean");
    const Tensor gs = Tensor::from(ctx, {N, C}, g, "grad_std");
    const Tensor grad = Tensor::empty(ctx, features.shape(), DType::f32, "grad_features");
    ops::BackprojectResult fwd;
    const Timing tf = time_it(ctx, o.repeats, [&](vk::Recorder& rec) {
      fwd = ops::backproject(rec, grid, level, features, views);
    });
    const Timing tb = time_it(ctx, o.repeats, [&](vk::Recorder& rec) {
      ops::backproject_backward(rec, grid, level, features, views, fwd, gm, gs, grad);
    });
    const auto count = fwd.count.download<int32_t>();
    double seen = 0, samples = 0;
    for (int32_t k : count) seen += k > 0, samples += k;
    out << "  level " << li << " (" << 4 * L.stride << " cm): " << N << " voxels, " << C << " ch @ " << W
        << "x" << H << ", " << fmt("%.1f", 100 * seen / double(N)) << "% seen, "
        << fmt("%.2f", samples / double(N)) << " views/voxel\n";
    out << "    forward : GPU " << fmt("%8.3f", tf.gpu_ms) << " ms  wall " << fmt("%8.3f", tf.wall_ms)
        << " ms  " << fmt("%6.2f", tf.flops / (tf.gpu_ms * 1e6)) << " GFLOP/s ("
        << fmt("%.1f", tf.flops * 1e-6) << " MFLOP declared)\n";
    out << "    backward: GPU " << fmt("%8.3f", tb.gpu_ms) << " ms  wall " << fmt("%8.3f", tb.wall_ms)
        << " ms  " << fmt("%6.2f", tb.flops / (tb.gpu_ms * 1e6)) << " GFLOP/s ("
        << fmt("%.1f", tb.flops * 1e-6) << " MFLOP declared)\n";
    total_fwd += tf.gpu_ms;
    total_bwd += tb.gpu_ms;
    total_fwd_wall += tf.wall_ms;
    total_bwd_wall += tb.wall_ms;
  }
  out << "  per fragment (3 levels): forward GPU " << fmt("%.3f", total_fwd) << " ms (wall "
      << fmt("%.3f", total_fwd_wall) << "), backward GPU " << fmt("%.3f", total_bwd) << " ms (wall "
      << fmt("%.3f", total_bwd_wall) << ")\n";
}

}  // namespace uniplane::bench
