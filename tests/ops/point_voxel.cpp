// SPVCNN's point branch (engine/ops/point_voxel.h) through its tape wrappers
// (engine/nn/functional_point_voxel.h) in the op harness: q = devoxelize(voxelize_mean(x) + y) +
// devoxelize(y) + x on a random point set at stride 1 and coarse voxels at stride 4 of a 9x7x6 fragment
// (points with missing corners, cells without points), so x reaches q through both ops and directly and y
// through devoxelize twice (both backwards also accumulate); C = 3 runs the scalar kernels, C = 4 the rgba32f
// ones. Forward against the double reference (tests/reference/point_voxel.h) on its map, gradients of x and y
// against central differences. The map itself, the ops one by one and their edge cases are in
// tests/point_voxel_test.cpp.
//
// Tolerances: sums of at most 8 corner products and cell means, 1e-5 + 1e-5 |want|; gradients
// 1e-5 max|g| + 1e-4 |g|. The map's sizes follow the sets: the costs are not declared. Bench rows: the
// surface voxels of a 96^3 fragment (the six walls, stride 1) and their parents at stride 4, C 32: the
// map, devoxelize and voxelize_mean with their backwards, beside the OpenMP CPU peer
// (tools/bench/point_voxel_peer.h) on 2 threads and on 1.
#include <array>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "engine/nn/functional_elementwise.h"
#include "engine/nn/functional_point_voxel.h"
#include "engine/ops/point_voxel.h"
#include "tests/ops/families.h"
#include "tests/reference/point_voxel.h"
#include "tests/reference/sparse_voxels.h"
#include "tools/bench/bench_util.h"
#include "tools/bench/point_voxel_peer.h"

namespace uniplane::test {

namespace {

using ref::Coord;

ops::SparseVoxels upload(vk::Context& ctx, const std::vector<Coord>& set, int stride) {
  std::vector<int32_t> flat;
  for (const Coord& c : set) flat.insert(flat.end(), c.begin(), c.end());
  return {stride, Tensor::from(ctx, {int64_t(set.size()), 4}, flat, "coords"), {}};
}

// Sorted unique cells of the level grid at `stride`, each kept with probability `density`.
std::vector<Coord> random_set(std::mt19937& rng, const ops::FragmentGrid& grid, int stride, double density) {
  const auto d = ops::level_dims(grid, stride);
  std::bernoulli_distribution keep(density);
  std::vector<Coord> out;
  for (int z = 0; z < d[2]; ++z)
    for (int y = 0; y < d[1]; ++y)
      for (int x = 0; x < d[0]; ++x)
        if (keep(rng)) out.push_back({stride * x, stride * y, stride * z, 0});
  return ref::sort_unique(out).unique;
}

struct Sets {
  ops::FragmentGrid grid;
  std::vector<Coord> points, coarse;
  int s = 1, S = 4;
};

OpCase chain_case(int64_t ch) {
  std::mt19937 crng(41);
  auto sets = std::make_shared<Sets>();
  sets->grid = {{0, 0, 0}, 0.04, {9, 7, 6}};
  sets->points = random_set(crng, sets->grid, 1, 0.35);
  sets->coarse = random_set(crng, sets->grid, 4, 0.7);
  const int64_t np = int64_t(sets->points.size()), nv = int64_t(sets->coarse.size());
  OpCase o;
  o.name = "tape_chain_C" + std::to_string(ch);
  o.inputs = {{"x", {np, ch}}, {"y", {nv, ch}}};
  o.seed = 8;
  o.forward = [sets](vk::Recorder& rec, nn::Tape* tape, const std::vector<Tensor>& in) {
    vk::Context& ctx = in[0].context();
    const ops::PointVoxelMap m =
        ops::point_voxel_map(rec, sets->grid, upload(ctx, sets->points, 1), upload(ctx, sets->coarse, 4));
    const Tensor direct = nn::devoxelize(rec, tape, m, in[1]);
    const Tensor v = nn::voxelize_mean(rec, tape, m, in[0]);
    const Tensor through = nn::devoxelize(rec, tape, m, nn::add(rec, tape, v, in[1]));
    return std::vector<Tensor>{nn::add(rec, tape, nn::add(rec, tape, through, direct), in[0])};
  };
  const auto rm = std::make_shared<ref::RefPointVoxelMap>(
      ref::point_voxel_map(sets->grid, sets->points, 1, sets->coarse, 4));
  o.reference = [rm, ch](const HostInputs& in) {
    auto s = ref::voxelize_mean(*rm, in[0], ch);
    for (size_t i = 0; i < s.size(); ++i) s[i] += in[1][i];
    auto out = ref::devoxelize(*rm, s, ch);
    const auto d = ref::devoxelize(*rm, in[1], ch);
    for (size_t i = 0; i < out.size(); ++i) out[i] += d[i] + in[0][i];
    return std::vector<std::vector<double>>{out};
  };
  o.forward_tol = {1e-5, 1e-5};
  o.check_cost = false;
  o.backward_via = OpCase::Backward::tape;
  o.grad_tol = {0, 1e-4, 1e-5};
  return o;
}

// The bench's sets, shared by its cases; the map is built on the device on first use.
struct BenchSets {
  ops::FragmentGrid grid{{0, 0, 0}, 0.04, {96, 96, 96}};
  std::vector<Coord> walls, coarse;
  std::unique_ptr<ops::PointVoxelMap> map;
  const ops::PointVoxelMap& get(vk::Context& ctx) {
    if (!map) {
      vk::Recorder rec(ctx);
      map = std::make_unique<ops::PointVoxelMap>(
          ops::point_voxel_map(rec, grid, upload(ctx, walls, 1), upload(ctx, coarse, 4)));
      rec.submit_and_wait();
    }
    return *map;
  }
};

std::shared_ptr<BenchSets> bench_sets() {
  auto b = std::make_shared<BenchSets>();
  const auto& d = b->grid.dims;
  for (int z = 0; z < d[2]; ++z)
    for (int y = 0; y < d[1]; ++y)
      for (int x = 0; x < d[0]; ++x)
        if (x == 0 || y == 0 || z == 0 || x == d[0] - 1 || y == d[1] - 1 || z == d[2] - 1)
          b->walls.push_back({x, y, z, 0});
  b->coarse = ref::sort_unique(b->walls, 4).unique;
  return b;
}

// pass 0: devoxelize (input: coarse features) and its backward; 2: voxelize_mean (input: point
// features) and its backward; the peer times the same two passes.
OpCase bench_pass(const std::shared_ptr<BenchSets>& b, int pass) {
  const int64_t ch = 32, np = int64_t(b->walls.size()), nv = int64_t(b->coarse.size());
  const bool devox = pass == 0;
  OpCase o;
  o.name = std::string(devox ? "devoxelize" : "voxelize_mean") + "_96cube_walls_S4_C32";
  o.inputs = {{devox ? "voxel" : "points", {devox ? nv : np, ch}}};
  o.forward = [b, devox](vk::Recorder& rec, nn::Tape*, const std::vector<Tensor>& x) {
    const ops::PointVoxelMap& m = b->get(x[0].context());
    return std::vector<Tensor>{devox ? ops::devoxelize(rec, m, x[0]) : ops::voxelize_mean(rec, m, x[0])};
  };
  o.backward_via = OpCase::Backward::explicit_op;
  o.backward = [b, devox](vk::Recorder& rec, const std::vector<Tensor>& x, const std::vector<Tensor>&,
                          const Tensor& dy) {
    const ops::PointVoxelMap& m = b->get(x[0].context());
    return std::vector<Tensor>{devox ? ops::devoxelize_backward(rec, m, dy)
                                     : ops::voxelize_mean_backward(rec, m, dy)};
  };
  o.cpu_peer = [b, pass, np, nv, ch](const std::vector<std::vector<float>>& x, int repeats) {
    const ops::PointVoxelMap& m = *b->map;  // built by the device runs before
    const std::vector<int32_t> corner_rows = m.corner_rows.download<int32_t>(),
                               cell_rows = m.cell_rows.download<int32_t>();
    const std::vector<float> corner_weights = m.corner_weights.download<float>();
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-1, 1);
    std::vector<float> voxel(size_t(nv * ch)), points(size_t(np * ch));
    for (auto* v : {&voxel, &points})
      for (float& f : *v) f = u(rng);
    (pass == 0 ? voxel : points) = x[0];
    const bench::PeerPointVoxelProblem p{np,         nv,     ch,      &corner_rows, &corner_weights,
                                         &cell_rows, &voxel, &points, &voxel};
    std::vector<OpCase::PeerTiming> out;
    for (const int threads : {2, 1}) {
      const bench::PeerPointVoxelResult r = bench::cpu_point_voxel(p, repeats, threads);
      out.push_back({"OpenMP " + std::to_string(threads) + " thr", bench::median(r.seconds[pass]) * 1e3,
                     bench::median(r.seconds[pass + 1]) * 1e3});
    }
    return out;
  };
  return o;
}

std::vector<OpCase> bench_cases() {
  const std::shared_ptr<BenchSets> b = bench_sets();
  OpCase map;
  map.name = "map_96cube_walls_S4";
  map.inputs = {{"unused", {1}}};
  map.forward = [b](vk::Recorder& rec, nn::Tape*, const std::vector<Tensor>& x) {
    vk::Context& ctx = x[0].context();
    const ops::PointVoxelMap m =
        ops::point_voxel_map(rec, b->grid, upload(ctx, b->walls, 1), upload(ctx, b->coarse, 4));
    return std::vector<Tensor>{m.corner_weights, m.corner_rows,   m.cell_rows,
                               m.cell_counts,    m.voxel_offsets, m.voxel_points};
  };
  return {map, bench_pass(b, 0), bench_pass(b, 2)};
}

}  // namespace

OpFamily point_voxel_family() {
  return {"point_voxel", [] { return std::vector<OpCase>{chain_case(3), chain_case(4)}; }, bench_cases};
}

}  // namespace uniplane::test
