// ops::binary against the double-precision reference (tests/reference/elementwise.h) on fixed seeds:
// NumPy broadcasting cases, in-place outputs, tails that must not write past the tensor, saturating
// activations and the error cases. ops::unary and the activations' forward and backward on odd sizes are
// op-harness cases (tests/ops/elementwise.cpp).
//
// Tolerances, |got - want| <= atol + rtol |want|: exact-in-float ops (add, sub, mul, max, min, square,
// relu): rtol 1.2e-7 (one rounding of the float result), atol 0; div: rtol 3e-7 (2.5 ulp, Vulkan's bound);
// pow: rtol 2e-6, atol 2e-7 (about 30 ulp); tanh backward: atol 5e-7 |dy|, rtol 2e-6 (1 - tanh^2
// cancels near saturation, so the float error there is absolute, about 2 ulp of 1).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "engine/ops/broadcast.h"
#include "engine/ops/elementwise.h"
#include "engine/tensor.h"
#include "tests/reference/compare.h"
#include "tests/reference/elementwise.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using ops::Activation;
using ops::BinaryOp;
using ops::UnaryOp;
using test::VkTest;

class Elementwise : public VkTest {};

std::vector<float> random_vector(size_t n, std::mt19937& rng, float lo, float hi) {
  std::uniform_real_distribution<float> u(lo, hi);
  std::vector<float> v(n);
  for (float& x : v) x = u(rng);
  return v;
}

TEST_F(Elementwise, SaturatingActivationsStayFinite) {
  // Far outside the range where exp overflows: sigmoid must give 0/1 and tanh -1/1, not NaN.
  const std::vector<float> x = {-1e4f, -200.0f, -89.0f, 89.0f, 200.0f, 1e4f, 0.0f};
  Tensor tx = Tensor::from(ctx(), {7}, x, "x");
  for (UnaryOp op : {UnaryOp::sigmoid, UnaryOp::tanh}) {
    SCOPED_TRACE(ops::unary_op_name(op));
    Tensor ty = Tensor::empty(ctx(), {7}, DType::f32, "y");
    vk::Recorder rec(ctx());
    ops::unary(rec, op, tx, ty);
    rec.submit_and_wait();
    EXPECT_TRUE(ref::all_close(ty.download<float>(), ref::unary(op, x), 1e-7, 0));
  }
}

TEST_F(Elementwise, UnaryInPlaceAndTailStaysInside) {
  // A 9-element view at the start of a 24-element buffer: the partial last texel must not write
  // elements 9..11, which belong to the rest of the parent.
  std::mt19937 rng(12);
  const auto x = random_vector(24, rng, -2, 2);
  Tensor parent = Tensor::from(ctx(), {8, 3}, x, "parent");
  Tensor view = parent.slice(0, 3);
  vk::Recorder rec(ctx());
  ops::unary(rec, UnaryOp::square, view, view);
  rec.submit_and_wait();
  const auto y = parent.download<float>();
  for (size_t i = 0; i < 24; ++i) EXPECT_EQ(y[i], i < 9 ? x[i] * x[i] : x[i]) << i;
}

TEST_F(Elementwise, UnaryRejectsBadArguments) {
  Tensor x = Tensor::empty(ctx(), {4, 5}, DType::f32, "x");
  Tensor wrong = Tensor::empty(ctx(), {5, 4}, DType::f32, "wrong");
  Tensor xi = Tensor::empty(ctx(), {4, 5}, DType::i32, "xi");
  vk::Recorder rec(ctx());
  EXPECT_THROW(ops::unary(rec, UnaryOp::exp, x, wrong), Error);
  EXPECT_THROW(ops::unary(rec, UnaryOp::exp, xi, x), Error);
  EXPECT_THROW(ops::unary(rec, UnaryOp(99), x, x), Error);
  // Output overlapping the input shifted by one row: neither disjoint nor in place.
  Tensor big = Tensor::empty(ctx(), {8, 4}, DType::f32, "big");
  EXPECT_THROW(ops::unary(rec, UnaryOp::neg, big.slice(0, 4), big.slice(1, 5)), Error);
}

struct BinaryCase {
  Shape a, b;
};

const BinaryCase kBinaryCases[] = {
    {{13, 29}, {13, 29}},                      // equal shapes: vec4 path
    {{5, 1, 7}, {1, 3, 1}},                    // both operands broadcast
    {{4, 6}, {6}},                             // bias-like row broadcast
    {{6, 1}, {6, 5}},                          // column broadcast
    {{}, {3, 5}},                              // scalar op tensor
    {{3, 5}, {}},                              // tensor op scalar
    {{1}, {7}},                                // rank-1 scalar operand
    {{1}, {1}},                                // single element
    {{2, 1, 3, 1, 2, 3}, {2, 2, 1, 3, 1, 3}},  // 6 dimensions, several stay after collapsing
    {{2, 1, 3, 1, 2, 1}, {1, 2, 1, 3, 1, 5}},  // 6 alternating broadcast dimensions
    {{1, 1, 9}, {4, 1}},                       // size-1 dimensions dropped
};

double binary_rtol(BinaryOp op) {
  if (op == BinaryOp::div) return 3e-7;
  if (op == BinaryOp::pow) return 2e-6;
  return 1.2e-7;
}

void check_binary(vk::Context& ctx, BinaryOp op, const BinaryCase& c, std::mt19937& rng) {
  SCOPED_TRACE(std::string(ops::binary_op_name(op)) + " " + shape_string(c.a) + " , " + shape_string(c.b));
  // pow needs a > 0; div keeps |b| >= 0.5.
  auto a = random_vector(size_t(shape_numel(c.a)), rng, op == BinaryOp::pow ? 0.1f : -3.0f, 3.0f);
  auto b = random_vector(size_t(shape_numel(c.b)), rng, op == BinaryOp::pow ? -2.0f : 0.5f, 2.0f);
  if (op != BinaryOp::pow)
    for (size_t i = 0; i < b.size(); i += 2) b[i] = -b[i];
  Shape out;
  const auto want = ref::binary(op, a, c.a, b, c.b, &out);
  ASSERT_EQ(ops::broadcast_shape(c.a, c.b), out);
  Tensor ta = Tensor::from(ctx, c.a, a, "a");
  Tensor tb = Tensor::from(ctx, c.b, b, "b");
  Tensor ty = Tensor::empty(ctx, out, DType::f32, "y");
  vk::Recorder rec(ctx);
  ops::binary(rec, op, ta, tb, ty);
  rec.submit_and_wait();
  EXPECT_TRUE(ref::all_close(ty.download<float>(), want, op == BinaryOp::pow ? 2e-7 : 0.0, binary_rtol(op)));
}

// Every op on each formulation (equal shapes, scalar operand, general broadcast); every shape on the
// non-commutative ops. (Each op and rank is its own pipeline, so the full product would mostly
// measure shader compilation.)
TEST_F(Elementwise, BinaryBroadcastMatchesReference) {
  std::mt19937 rng(21);
  for (BinaryOp op : {BinaryOp::add, BinaryOp::sub, BinaryOp::mul, BinaryOp::div, BinaryOp::max,
                      BinaryOp::min, BinaryOp::pow})
    for (const BinaryCase& c : {kBinaryCases[0], kBinaryCases[1], kBinaryCases[4]})
      check_binary(ctx(), op, c, rng);
  for (BinaryOp op : {BinaryOp::sub, BinaryOp::div})
    for (const BinaryCase& c : kBinaryCases) check_binary(ctx(), op, c, rng);
}

TEST_F(Elementwise, BinaryInPlace) {
  std::mt19937 rng(22);
  const auto a = random_vector(4 * 6, rng, -1, 1);
  const auto b = random_vector(6, rng, -1, 1);
  Shape out;
  // a += b (row broadcast) with y aliasing a.
  Tensor ta = Tensor::from(ctx(), {4, 6}, a, "a");
  Tensor tb = Tensor::from(ctx(), {6}, b, "b");
  {
    vk::Recorder rec(ctx());
    ops::add(rec, ta, tb, ta);
    rec.submit_and_wait();
  }
  EXPECT_TRUE(
      ref::all_close(ta.download<float>(), ref::binary(BinaryOp::add, a, {4, 6}, b, {6}, &out), 0, 1.2e-7));
  // b = a - b with equal shapes, y aliasing the second operand.
  Tensor tc = Tensor::from(ctx(), {4, 6}, a, "c");
  Tensor td = Tensor::from(ctx(), {4, 6}, a, "d");
  const auto d = random_vector(24, rng, -1, 1);
  td.upload(d);
  {
    vk::Recorder rec(ctx());
    ops::sub(rec, tc, td, td);
    rec.submit_and_wait();
  }
  EXPECT_TRUE(ref::all_close(td.download<float>(), ref::binary(BinaryOp::sub, a, {4, 6}, d, {4, 6}, &out), 0,
                             1.2e-7));
}

TEST_F(Elementwise, BinaryRejectsBadArguments) {
  Tensor a = Tensor::empty(ctx(), {3, 4}, DType::f32, "a");
  Tensor b = Tensor::empty(ctx(), {5}, DType::f32, "b");
  Tensor y = Tensor::empty(ctx(), {3, 4}, DType::f32, "y");
  Tensor y_wrong = Tensor::empty(ctx(), {4, 3}, DType::f32, "y_wrong");
  Tensor ai = Tensor::empty(ctx(), {3, 4}, DType::i32, "ai");
  Tensor row = Tensor::empty(ctx(), {4}, DType::f32, "row");
  vk::Recorder rec(ctx());
  EXPECT_THROW(ops::add(rec, a, b, y), Error);          // (3,4) and (5) do not broadcast
  EXPECT_THROW(ops::add(rec, a, row, y_wrong), Error);  // output of the wrong shape
  EXPECT_THROW(ops::add(rec, ai, row, y), Error);       // dtype mismatch
  Tensor row_as_out = Tensor::empty(ctx(), {3, 4}, DType::f32, "o");
  EXPECT_THROW(ops::add(rec, a, row_as_out.slice(0, 1).reshape({4}), row_as_out),
               Error);  // y overlaps a broadcast b
  // 7 alternating broadcast dimensions cannot be collapsed to 6.
  Tensor p = Tensor::empty(ctx(), {2, 1, 2, 1, 2, 1, 2}, DType::f32, "p");
  Tensor q = Tensor::empty(ctx(), {1, 2, 1, 2, 1, 2, 1}, DType::f32, "q");
  Tensor pq = Tensor::empty(ctx(), {2, 2, 2, 2, 2, 2, 2}, DType::f32, "pq");
  EXPECT_THROW(ops::mul(rec, p, q, pq), Error);
  try {
    ops::add(rec, a, b, y);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("do not broadcast"), std::string::npos) << e.what();
  }
}

TEST(Broadcast, PlanCollapsesDimensions) {
  // Equal shapes collapse to one contiguous dimension; a bias over rows to (rows, cols) with b stride 0.
  auto p = ops::plan_broadcast({4, 5, 6}, {4, 5, 6}, {4, 5, 6});
  EXPECT_EQ(p.dims, (std::vector<int64_t>{120}));
  p = ops::plan_broadcast({7, 3, 6}, {6}, {7, 3, 6});
  EXPECT_EQ(p.dims, (std::vector<int64_t>{21, 6}));
  EXPECT_EQ(p.a_strides, (std::vector<int64_t>{6, 1}));
  EXPECT_EQ(p.b_strides, (std::vector<int64_t>{0, 1}));
  p = ops::plan_broadcast({5, 1, 7}, {1, 3, 1}, {5, 3, 7});
  EXPECT_EQ(p.dims, (std::vector<int64_t>{5, 3, 7}));
  EXPECT_EQ(p.a_strides, (std::vector<int64_t>{7, 0, 1}));
  EXPECT_EQ(p.b_strides, (std::vector<int64_t>{0, 1, 0}));
  EXPECT_THROW(ops::broadcast_shape({2, 3}, {4, 3}), Error);
  EXPECT_EQ(ops::broadcast_shape({0, 1}, {1, 5}), (Shape{0, 5}));
}

TEST(Broadcast, MagicDividerIsExact) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<uint32_t> any(0, (1u << 31) - 1);
  for (uint32_t d :
       {1u, 2u, 3u, 5u, 6u, 7u, 29u, 641u, 1000u, 65535u, 65536u, 100003u, (1u << 31) - 1, 1u << 31}) {
    const ops::Divider dv = ops::make_divider(d);
    for (uint32_t x : {0u, 1u, d - 1, d, d + 1, 2 * d - 1, (1u << 31) - 1})
      if (x < (1u << 31)) {
        ASSERT_EQ(ops::divide(x, dv), x / d) << x << " / " << d;
      }
    for (int i = 0; i < 20000; ++i) {
      const uint32_t x = any(rng);
      ASSERT_EQ(ops::divide(x, dv), x / d) << x << " / " << d;
    }
  }
}

TEST_F(Elementwise, ActivationBackwardInPlaceAndErrors) {
  std::mt19937 rng(32);
  const auto x = random_vector(13, rng, -2, 2), dy = random_vector(13, rng, -1, 1);
  Tensor tx = Tensor::from(ctx(), {13}, x, "x"), tdy = Tensor::from(ctx(), {13}, dy, "dy");
  {
    vk::Recorder rec(ctx());
    ops::activation_backward(rec, Activation::tanh, tx, tdy, tdy);  // dx aliases dy
    rec.submit_and_wait();
  }
  EXPECT_TRUE(
      ref::all_close(tdy.download<float>(), ref::activation_backward(Activation::tanh, x, dy), 5e-7, 2e-6));
  Tensor wrong = Tensor::empty(ctx(), {12}, DType::f32, "wrong");
  vk::Recorder rec(ctx());
  EXPECT_THROW(ops::activation_backward(rec, Activation::relu, tx, tdy, wrong), Error);
}

}  // namespace
}  // namespace uniplane
