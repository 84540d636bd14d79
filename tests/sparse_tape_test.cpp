// The tape wrappers of engine/nn/functional_sparse: a small chain of the sparse network's per-voxel ops,
//   x -> sparse_conv 3x3x3 (bias, tanh) -> group_norm -> concat with x2 -> MSE against a target,
// with every input and parameter tracked, against central finite differences (h = 1e-6) of the same chain
// built from the double references. Tolerance 1e-5 * max|g| + 1e-4 |g|. The fused group_norm_act (norm +
// residual + ReLU) is an op-harness case (tests/ops/group_norm.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "engine/nn/functional_losses.h"
#include "engine/nn/functional_sparse.h"
#include "engine/nn/rng.h"
#include "tests/reference/compare.h"
#include "tests/reference/group_norm.h"
#include "tests/reference/losses.h"
#include "tests/reference/sparse_conv.h"
#include "tests/support/random_vectors.h"
#include "tests/support/test_device.h"
#include "tools/bench/sparse_map_cpu.h"

namespace uniplane {
namespace {

using test::max_abs;
using test::random_floats;
using test::widen;

class SparseTape : public test::VkTest {};

TEST_F(SparseTape, ChainGradientsMatchFiniteDifferences) {
  nn::Rng rng(9);
  // A small surface patch with a hole and an isolated voxel, stride 1.
  std::vector<bench::VoxelCoord> coords;
  for (int x = 0; x < 5; ++x)
    for (int y = 0; y < 4; ++y)
      if (!(x == 2 && y == 1)) coords.push_back({x, y, (x + y) % 2});
  coords.push_back({20, 20, 20});
  coords = bench::sort_unique(std::move(coords));
  const bench::CpuKernelMap m = bench::submanifold_map(coords, 1, 3);
  const int64_t n = m.n_out, cin = 3, cmid = 6, c2 = 3;
  const int groups = 2;
  const float eps = 1e-3f;
  const ref::SparseConvShape s{n, n, cin, cmid, 27};
  const auto xv = random_floats(rng, size_t(n * cin)),
             wv = random_floats(rng, size_t(27 * cin * cmid), -0.5, 0.5),
             bv = random_floats(rng, size_t(cmid)), gv = random_floats(rng, size_t(cmid), 0.5, 1.5),
             betav = random_floats(rng, size_t(cmid)), x2v = random_floats(rng, size_t(n * c2)),
             tv = random_floats(rng, size_t(n * (cmid + c2)));
  const Tensor x = Tensor::from(ctx(), {n, cin}, xv, "x"), w = Tensor::from(ctx(), {27, cin, cmid}, wv, "w"),
               b = Tensor::from(ctx(), {cmid}, bv, "b"), gamma = Tensor::from(ctx(), {cmid}, gv, "gamma"),
               beta = Tensor::from(ctx(), {cmid}, betav, "beta"),
               x2 = Tensor::from(ctx(), {n, c2}, x2v, "x2"),
               target = Tensor::from(ctx(), {n, cmid + c2}, tv, "target");
  const Tensor nbr = Tensor::from(ctx(), {27, n}, m.nbr), nbr_t = Tensor::from(ctx(), {27, n}, m.nbr_t);

  nn::Tape tape(ctx());
  for (const Tensor* t : {&x, &w, &b, &gamma, &beta, &x2}) tape.track(*t);
  vk::Recorder rec(ctx());
  const Tensor h = nn::sparse_conv(rec, &tape, x, w, b, nbr, nbr_t, ops::Activation::tanh);
  const Tensor g = nn::group_norm(rec, &tape, h, gamma, beta, groups, eps);
  const Tensor c = nn::concat_columns(rec, &tape, g, x2);
  const Tensor loss = nn::mse_loss(rec, &tape, c, target);
  tape.backward(rec, loss);
  rec.submit_and_wait();

  auto xd = widen(xv), wd = widen(wv), bd = widen(bv), gd = widen(gv), betad = widen(betav), x2d = widen(x2v);
  const auto ref_loss = [&] {
    const auto hh = ref::sparse_conv(s, xd, wd, bd, m.nbr, ops::Activation::tanh);
    const auto gg = ref::group_norm(hh, n, cmid, groups, gd, betad, double(eps));
    std::vector<double> cc;
    for (int64_t i = 0; i < n; ++i) {
      cc.insert(cc.end(), gg.begin() + i * cmid, gg.begin() + (i + 1) * cmid);
      cc.insert(cc.end(), x2d.begin() + i * c2, x2d.begin() + (i + 1) * c2);
    }
    return ref::mse(cc, widen(tv));
  };
  EXPECT_NEAR(loss.download<float>()[0], ref_loss(), 1e-5 * std::max(1.0, ref_loss()));
  const auto fd = [&](std::vector<double>& p) {
    const std::vector<double> keep = p;
    const auto out = ref::central_difference(keep, 1e-6, [&](const std::vector<double>& v) {
      p = v;
      return ref_loss();
    });
    p = keep;
    return out;
  };
  const std::vector<std::pair<const Tensor*, std::vector<double>*>> checks = {
      {&x, &xd}, {&w, &wd}, {&b, &bd}, {&gamma, &gd}, {&beta, &betad}, {&x2, &x2d}};
  for (const auto& [t, p] : checks) {
    SCOPED_TRACE(t->name());
    const Tensor* grad = tape.find_grad(*t);
    ASSERT_NE(grad, nullptr);
    const auto want = fd(*p);
    EXPECT_TRUE(ref::all_close(grad->download<float>(), want, 1e-5 * max_abs(want), 1e-4));
  }
}

}  // namespace
}  // namespace uniplane
