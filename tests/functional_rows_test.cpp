// The tape-aware row ops of engine/nn/functional_rows.h: gather_rows, concat_rows and matmul_nt, forward
// against the double references (gathers and concats exactly, products to 1e-5 relative), and their
// backwards through a tape with an MSE loss against central differences (h = 1e-5) of the same chain
// built from the references, tolerance 1e-5 * max|g| + 1e-4 |g|. Also: rows not gathered get exactly zero
// gradient, the scatter at every texel width, empty operands, an operand used twice, bad shapes and
// ops::check_distinct_rows.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

#include "engine/nn/functional_losses.h"
#include "engine/nn/functional_rows.h"
#include "engine/nn/rng.h"
#include "engine/ops/row_gather.h"
#include "tests/reference/compare.h"
#include "tests/reference/losses.h"
#include "tests/reference/rows.h"
#include "tests/support/random_vectors.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using test::max_abs;
using test::random_floats;
using test::widen;

class FunctionalRows : public test::VkTest {};

// `count` distinct rows of [0, n) in a seeded random order.
std::vector<int32_t> distinct_rows(nn::Rng& rng, int32_t n, int32_t count) {
  std::vector<int32_t> all(static_cast<size_t>(n));
  std::iota(all.begin(), all.end(), 0);
  for (int32_t i = n - 1; i > 0; --i) std::swap(all[size_t(i)], all[size_t(rng.below(uint64_t(i) + 1))]);
  all.resize(size_t(count));
  return all;
}

// Central differences of `loss` with respect to each of `inputs` (every element).
template <class Loss>
std::vector<std::vector<double>> finite_differences(std::vector<std::vector<double>> inputs,
                                                    const Loss& loss) {
  std::vector<std::vector<double>> out;
  for (size_t w = 0; w < inputs.size(); ++w) {
    out.push_back(ref::central_difference(inputs[w], 1e-5, [&](const std::vector<double>& v) {
      auto p = inputs;
      p[w] = v;
      return loss(p);
    }));
  }
  return out;
}

void expect_grad(const nn::Tape& tape, const Tensor& leaf, const std::vector<double>& fd) {
  SCOPED_TRACE(leaf.name());
  const Tensor* g = tape.find_grad(leaf);
  ASSERT_NE(g, nullptr);
  EXPECT_TRUE(ref::all_close(g->download<float>(), fd, 1e-5 * max_abs(fd), 1e-4));
}

// gather_rows_backward at every texel width, overwriting (rows not named become 0) and accumulating.
TEST_F(FunctionalRows, ScatterMatchesReferenceForEveryTexelWidth) {
  nn::Rng rng(5);
  for (const int64_t c : {37, 66, 96}) {
    for (const bool accumulate : {false, true}) {
      SCOPED_TRACE("C " + std::to_string(c) + (accumulate ? " accumulate" : ""));
      const int32_t n = 301, r = 37;
      const auto rows = distinct_rows(rng, n, r);
      const auto dv = random_floats(rng, size_t(r * c)), base = random_floats(rng, size_t(n * c));
      const Tensor dout = Tensor::from(ctx(), {r, c}, dv), ri = Tensor::from(ctx(), {r}, rows);
      const Tensor dsrc = Tensor::from(ctx(), {n, c}, base);
      vk::Recorder rec(ctx());
      ops::gather_rows_backward(rec, dout, ri, {dsrc, accumulate});
      rec.submit_and_wait();
      std::vector<double> want = accumulate ? widen(base) : std::vector<double>(base.size(), 0.0);
      for (int32_t i = 0; i < r; ++i)
        for (int64_t j = 0; j < c; ++j) want[size_t(rows[size_t(i)] * c + j)] += dv[size_t(i * c + j)];
      EXPECT_TRUE(ref::all_close(dsrc.download<float>(), want, 1e-6, 1e-6));
    }
  }
}

TEST_F(FunctionalRows, GatherMatchesReferenceForEveryTexelWidth) {
  nn::Rng rng(3);
  for (const int64_t c : {37, 66, 96}) {  // r32f, rg32f and rgba32f texels
    for (const int32_t r : {1, 37, 301}) {
      SCOPED_TRACE("C " + std::to_string(c) + " R " + std::to_string(r));
      const int32_t n = 301;
      const auto sv = random_floats(rng, size_t(n * c));
      const auto rows = distinct_rows(rng, n, r);
      const Tensor src = Tensor::from(ctx(), {n, c}, sv, "src");
      const Tensor ri = Tensor::from(ctx(), {int64_t(r)}, rows, "rows");
      vk::Recorder rec(ctx());
      const Tensor y = nn::gather_rows(rec, nullptr, src, ri);
      rec.submit_and_wait();
      ASSERT_EQ(y.shape(), (Shape{r, c}));
      EXPECT_TRUE(ref::all_close(y.download<float>(), ref::gather_rows(widen(sv), c, rows), 0, 0));
    }
  }
}

// src -> gather (two row sets, overlapping each other) -> concat with b -> e * z^T -> MSE.
TEST_F(FunctionalRows, ChainGradientsMatchFiniteDifferences) {
  nn::Rng rng(17);
  const int64_t n = 37, c = 5, rb = 7, m = 11;
  const auto r1 = distinct_rows(rng, int32_t(n), 13), r2 = distinct_rows(rng, int32_t(n), 6);
  const auto sv = random_floats(rng, size_t(n * c)), bv = random_floats(rng, size_t(rb * c)),
             ev = random_floats(rng, size_t(m * c));
  const int64_t rz = 13 + rb + 6;
  const auto tv = random_floats(rng, size_t(m * rz));
  const Tensor src = Tensor::from(ctx(), {n, c}, sv, "src"), b = Tensor::from(ctx(), {rb, c}, bv, "b"),
               e = Tensor::from(ctx(), {m, c}, ev, "e"), target = Tensor::from(ctx(), {m, rz}, tv, "target");
  const Tensor t1 = Tensor::from(ctx(), {13}, r1, "rows1"), t2 = Tensor::from(ctx(), {6}, r2, "rows2");

  nn::Tape tape(ctx());
  for (const Tensor* t : {&src, &b, &e}) tape.track(*t);
  vk::Recorder rec(ctx());
  const Tensor g1 = nn::gather_rows(rec, &tape, src, t1), g2 = nn::gather_rows(rec, &tape, src, t2);
  const Tensor z = nn::concat_rows(rec, &tape, nn::concat_rows(rec, &tape, g1, b), g2);
  const Tensor logits = nn::matmul_nt(rec, &tape, e, z);
  const Tensor loss = nn::mse_loss(rec, &tape, logits, target);
  tape.backward(rec, loss);
  rec.submit_and_wait();

  const auto ref_z = [&](const std::vector<double>& s, const std::vector<double>& bb) {
    return ref::concat_rows(ref::concat_rows(ref::gather_rows(s, c, r1), bb), ref::gather_rows(s, c, r2));
  };
  const auto ref_loss = [&](const std::vector<std::vector<double>>& p) {
    return ref::mse(ref::matmul_nt(p[2], ref_z(p[0], p[1]), m, rz, c), widen(tv));
  };
  const std::vector<std::vector<double>> base{widen(sv), widen(bv), widen(ev)};
  EXPECT_TRUE(ref::all_close(z.download<float>(), ref_z(base[0], base[1]), 0, 0));
  EXPECT_TRUE(ref::all_close(logits.download<float>(),
                             ref::matmul_nt(base[2], ref_z(base[0], base[1]), m, rz, c), 1e-6, 1e-5));
  EXPECT_NEAR(loss.download<float>()[0], ref_loss(base), 1e-5 * std::max(1.0, ref_loss(base)));
  const auto fd = finite_differences(base, ref_loss);
  expect_grad(tape, src, fd[0]);
  expect_grad(tape, b, fd[1]);
  expect_grad(tape, e, fd[2]);
  // Rows gathered by neither set get exactly nothing.
  const std::vector<float> gs = tape.find_grad(src)->download<float>();
  for (int64_t i = 0; i < n; ++i) {
    if (std::count(r1.begin(), r1.end(), i) || std::count(r2.begin(), r2.end(), i)) continue;
    for (int64_t j = 0; j < c; ++j) EXPECT_EQ(gs[size_t(i * c + j)], 0.0f) << "row " << i;
  }
}

// concat_rows(x, x) and matmul_nt(x, x): each operand's gradient is the sum of both uses.
TEST_F(FunctionalRows, OperandUsedTwiceGetsBothGradients) {
  nn::Rng rng(29);
  const int64_t r = 9, c = 6;
  const auto xv = random_floats(rng, size_t(r * c)), tv = random_floats(rng, size_t(2 * r * 2 * r));
  const Tensor x = Tensor::from(ctx(), {r, c}, xv, "x"), target = Tensor::from(ctx(), {2 * r, 2 * r}, tv);
  nn::Tape tape(ctx());
  tape.track(x);
  vk::Recorder rec(ctx());
  const Tensor xx = nn::concat_rows(rec, &tape, x, x);
  const Tensor loss = nn::mse_loss(rec, &tape, nn::matmul_nt(rec, &tape, xx, xx), target);
  tape.backward(rec, loss);
  rec.submit_and_wait();
  const auto ref_loss = [&](const std::vector<std::vector<double>>& p) {
    const auto z = ref::concat_rows(p[0], p[0]);
    return ref::mse(ref::matmul_nt(z, z, 2 * r, 2 * r, c), widen(tv));
  };
  expect_grad(tape, x, finite_differences({widen(xv)}, ref_loss)[0]);
}

// Empty operands: a gather of no rows, a concat with an empty part, products with M = 0 and K = 0.
TEST_F(FunctionalRows, EmptyOperands) {
  nn::Rng rng(41);
  const int64_t c = 4, rb = 5;
  const auto sv = random_floats(rng, size_t(3 * c)), bv = random_floats(rng, size_t(rb * c)),
             tv = random_floats(rng, size_t(rb * c));
  const Tensor src = Tensor::from(ctx(), {3, c}, sv, "src"), b = Tensor::from(ctx(), {rb, c}, bv, "b"),
               target = Tensor::from(ctx(), {rb, c}, tv);
  const Tensor no_rows = Tensor::empty(ctx(), {0}, DType::i32, "no_rows");
  nn::Tape tape(ctx());
  tape.track(src);
  tape.track(b);
  vk::Recorder rec(ctx());
  const Tensor g = nn::gather_rows(rec, &tape, src, no_rows);
  EXPECT_EQ(g.shape(), (Shape{0, c}));
  const Tensor z = nn::concat_rows(rec, &tape, g, b);
  EXPECT_EQ(z.shape(), (Shape{rb, c}));
  const Tensor none = nn::matmul_nt(rec, &tape, g, b);
  EXPECT_EQ(none.shape(), (Shape{0, rb}));
  const Tensor k0 = Tensor::empty(ctx(), {2, 0}, DType::f32), k0b = Tensor::empty(ctx(), {3, 0}, DType::f32);
  const Tensor zeros = nn::matmul_nt(rec, nullptr, k0, k0b);
  const Tensor loss = nn::mse_loss(rec, &tape, z, target);
  tape.backward(rec, loss);
  rec.submit_and_wait();
  EXPECT_EQ(zeros.download<float>(), std::vector<float>(6, 0.0f));
  EXPECT_TRUE(ref::all_close(z.download<float>(), widen(bv), 0, 0));
  const auto fd = finite_differences(
      {widen(bv)}, [&](const std::vector<std::vector<double>>& p) { return ref::mse(p[0], widen(tv)); });
  expect_grad(tape, b, fd[0]);
  // src was gathered by nothing: its gradient is all zeros.
  EXPECT_EQ(tape.find_grad(src)->download<float>(), std::vector<float>(size_t(3 * c), 0.0f));
}

TEST_F(FunctionalRows, BadShapesThrow) {
  const Tensor src = Tensor::empty(ctx(), {4, 3}, DType::f32, "src");
  const Tensor rows = Tensor::from(ctx(), {2}, std::vector<int32_t>{0, 1});
  const Tensor five = Tensor::from(ctx(), {5}, std::vector<int32_t>{0, 1, 2, 3, 0});
  const Tensor frows = Tensor::empty(ctx(), {2}, DType::f32);
  const Tensor rows2d = Tensor::from(ctx(), {1, 2}, std::vector<int32_t>{0, 1});
  EXPECT_NO_THROW(ops::check_distinct_rows(rows, 4));
  EXPECT_THROW(ops::check_distinct_rows(five, 4), Error);  // 0 twice, and 4 is out of range
  EXPECT_THROW(ops::check_distinct_rows(five, 5), Error);  // 0 twice
  EXPECT_THROW(ops::check_distinct_rows(rows, 1), Error);  // 1 is out of range
  EXPECT_NO_THROW(ops::check_distinct_rows(Tensor::empty(ctx(), {0}, DType::i32), 0));
  vk::Recorder rec(ctx());
  EXPECT_THROW(nn::gather_rows(rec, nullptr, src, frows), Error);
  EXPECT_THROW(nn::gather_rows(rec, nullptr, src, rows2d), Error);
  EXPECT_THROW(nn::gather_rows(rec, nullptr, src, five), Error);  // more rows than distinct ones exist
  EXPECT_THROW(nn::gather_rows(rec, nullptr, src.reshape({4, 3, 1}), rows), Error);
  EXPECT_THROW(nn::concat_rows(rec, nullptr, src, Tensor::empty(ctx(), {2, 4})), Error);
  EXPECT_THROW(nn::concat_rows(rec, nullptr, src, Tensor::empty(ctx(), {12})), Error);
  EXPECT_THROW(nn::concat_rows(rec, nullptr, src, Tensor::empty(ctx(), {2, 3}, DType::i32)), Error);
  EXPECT_THROW(nn::matmul_nt(rec, nullptr, src, Tensor::empty(ctx(), {2, 4})), Error);
  EXPECT_THROW(nn::matmul_nt(rec, nullptr, src, Tensor::empty(ctx(), {3})), Error);
  rec.submit_and_wait();
}

}  // namespace
}  // namespace uniplane
