// conv2d's edge cases (engine/ops/conv2d, shaders/conv2d/*): every scheme's backward accumulates exactly
// onto its targets and is bit-identical on a second run (no atomics); bad shapes and parameters are
// refused. Every scheme's forward against the double reference, its backward against central differences
// and nn::conv2d on the tape are op-harness cases (tests/ops/conv2d.cpp).
//
// Tolerance: an accumulated gradient is the overwritten one plus the start to 1e-5 (one rounding of sums
// of a few dozen products below 1).
#include <gtest/gtest.h>

#include <array>
#include <string>
#include <vector>

#include "engine/nn/rng.h"
#include "engine/ops/conv2d.h"
#include "engine/util/error.h"
#include "tests/reference/compare.h"
#include "tests/support/random_vectors.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using ops::Activation;
using test::random_floats;
using test::widen;

class Conv2d : public test::VkTest {};

TEST_F(Conv2d, BackwardAccumulatesAndIsDeterministic) {
  struct Case {
    int64_t cin, cout, k, stride, groups;
    const char* scheme;  // forced; "" automatic
  };
  nn::Rng rng(12);
  for (const Case& c : std::vector<Case>{{3, 5, 3, 1, 1, ""},
                                         {4, 6, 3, 2, 1, "im2col+gemm"},
                                         {5, 3, 1, 1, 1, "gemm"},
                                         {8, 8, 3, 1, 8, "depthwise"},
                                         {8, 8, 3, 1, 8, "direct"},
                                         {4, 6, 3, 2, 2, "direct"}}) {
    SCOPED_TRACE(std::string(c.scheme) + " k" + std::to_string(c.k) + " g" + std::to_string(c.groups));
    ops::Conv2dParams p;
    p.kernel = c.k, p.stride = c.stride, p.padding = c.k / 2, p.groups = c.groups, p.scheme = c.scheme;
    p.activation = Activation::tanh;
    const int64_t ho = ops::conv2d_output_size(9, p), wo = ops::conv2d_output_size(7, p);
    const Tensor x =
        Tensor::from(ctx(), {2, 9, 7, c.cin}, random_floats(rng, size_t(2 * 9 * 7 * c.cin)), "x");
    const Shape ws{c.cout, c.k, c.k, c.cin / c.groups};
    const Tensor w = Tensor::from(ctx(), ws, random_floats(rng, size_t(shape_numel(ws))), "w");
    const Tensor b = Tensor::from(ctx(), {c.cout}, random_floats(rng, size_t(c.cout)), "b");
    const Tensor y = Tensor::empty(ctx(), {2, ho, wo, c.cout}, DType::f32, "y");
    const Tensor dy = Tensor::from(ctx(), y.shape(), random_floats(rng, size_t(y.numel())), "dy");
    const auto run = [&](bool accumulate) {
      std::array<Tensor, 3> g;
      std::array<std::vector<float>, 3> out;
      for (size_t i = 0; i < 3; ++i) {
        const Tensor& t = i == 0 ? x : i == 1 ? w : b;
        g[i] =
            Tensor::from(ctx(), t.shape(), std::vector<float>(size_t(t.numel()), accumulate ? 0.5f : 0.0f));
      }
      vk::Recorder rec(ctx());
      ops::conv2d_forward(rec, x, w, b, p, y);
      ops::conv2d_backward(rec, x, w, p, y, dy, {{g[0], accumulate}, {g[1], accumulate}, {g[2], accumulate}});
      rec.submit_and_wait();
      for (size_t i = 0; i < 3; ++i) out[i] = g[i].download<float>();
      return out;
    };
    const auto first = run(false), again = run(false), accumulated = run(true);
    const char* names[] = {"dx", "dw", "db"};
    for (size_t i = 0; i < 3; ++i) {
      SCOPED_TRACE(names[i]);
      EXPECT_EQ(first[i], again[i]) << "not deterministic";
      std::vector<double> want = widen(first[i]);
      for (double& v : want) v += 0.5;
      EXPECT_TRUE(ref::all_close(accumulated[i], want, 1e-5, 0));
    }
  }
}

TEST_F(Conv2d, RejectsBadShapes) {
  const Tensor x = Tensor::empty(ctx(), {1, 5, 5, 6}, DType::f32, "x");
  const Tensor w = Tensor::empty(ctx(), {4, 3, 3, 6}, DType::f32, "w");
  const Tensor y_bad = Tensor::empty(ctx(), {1, 5, 5, 3}, DType::f32, "y");
  vk::Recorder rec(ctx());
  ops::Conv2dParams p;
  EXPECT_THROW(ops::conv2d_forward(rec, x, w, Tensor(), p, y_bad), Error);
  p.groups = 4;  // 6 input channels are not divisible by 4 groups
  EXPECT_THROW(ops::conv2d_forward(rec, x, w, Tensor(), p, Tensor::empty(ctx(), {1, 5, 5, 4})), Error);
  p.groups = 1;
  p.kernel = 7;  // does not fit 5 + 2 padding
  p.padding = 0;
  EXPECT_THROW(ops::conv2d_output_size(5, p), Error);
  p.kernel = 3;
  p.padding = 1;
  const Tensor y = Tensor::empty(ctx(), {1, 5, 5, 4}, DType::f32, "y");
  EXPECT_THROW(ops::conv2d_forward(rec, x, w, Tensor::empty(ctx(), {3}, DType::f32, "b"), p, y), Error);
  const Tensor dx_bad = Tensor::empty(ctx(), {1, 5, 4, 6}, DType::f32, "dx");
  EXPECT_THROW(ops::conv2d_backward(rec, x, w, p, y, y, {{dx_bad, false}, {}, {}}), Error);
  EXPECT_THROW(ops::conv2d_backward(rec, x, w, p, y, Tensor::empty(ctx(), {1, 5, 5, 3}), {}), Error);
  p.scheme = "depthwise";  // 6 -> 4 channels with one group is not depthwise
  EXPECT_THROW(ops::conv2d_scheme(ctx(), p, 6, 4), Error);
}

}  // namespace
}  // namespace uniplane
