// The tape's gradient lookups with reshapes in the chain. A reshape of a tensor shares its gradient (same
// elements, same order), and the gradient tensor is made by whichever view first receives one, so every
// backward must get it in the shape of its own tensor:
//   x (3, 8) -> tanh -> reshape (4, 6) -> linear (W 5 x 6, b 5) -> reshape (2, 10) -> mse against t.
// Here linear's backward makes tanh's upstream gradient as a (4, 6) tensor and mse makes linear's as
// (2, 10); tanh's and linear's backwards both check their shapes, so a lookup that returned the stored
// view would throw. Gradients of x, W and b against central differences of the double reference
// (h = 1e-6; the loss is smooth, so the differences are exact to ~1e-9): atol 1e-5 max|g|, rtol 1e-4,
// the tolerance of the other tape tests (float forward and backward of a few dozen terms).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include "engine/nn/functional_elementwise.h"
#include "engine/nn/functional_linear.h"
#include "engine/nn/functional_losses.h"
#include "engine/nn/parameter.h"
#include "engine/nn/rng.h"
#include "engine/nn/tape.h"
#include "engine/nn/tape_grads.h"
#include "tests/reference/compare.h"
#include "tests/reference/linear.h"
#include "tests/reference/losses.h"
#include "tests/support/random_vectors.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using test::max_abs;
using test::random_floats;
using test::widen;

class TapeReshape : public test::VkTest {};

nn::Parameter parameter(vk::Context& ctx, const std::string& name, const Shape& shape,
                        const std::vector<float>& v) {
  nn::Parameter p;
  p.name = name;
  p.shape = shape;
  p.value = Tensor::from(ctx, shape, v, name);
  p.grad = Tensor::from(ctx, shape, std::vector<float>(v.size(), 0.0f), name + ".grad");
  return p;
}

TEST_F(TapeReshape, GradientsThroughReshapesMatchCentralDifferences) {
  nn::Rng rng(41);
  const auto xv = random_floats(rng, 24, -1.5, 1.5), wv = random_floats(rng, 30, -0.6, 0.6),
             bv = random_floats(rng, 5, -0.3, 0.3), tv = random_floats(rng, 20, -1, 1);
  const Tensor x = Tensor::from(ctx(), {3, 8}, xv, "x"), t = Tensor::from(ctx(), {2, 10}, tv, "t");
  const nn::Parameter w = parameter(ctx(), "w", {5, 6}, wv), b = parameter(ctx(), "b", {5}, bv);

  nn::Tape tape(ctx());
  tape.track(x);
  tape.track(w);
  tape.track(b);
  vk::Recorder rec(ctx());
  const Tensor a = nn::activation(rec, &tape, x, ops::Activation::tanh);
  const Tensor z = nn::linear(rec, &tape, a.reshape({4, 6}), w, &b, ops::Activation::none);
  const Tensor loss = nn::mse_loss(rec, &tape, z.reshape({2, 10}), t);
  tape.backward(rec, loss);
  rec.submit_and_wait();

  // Every lookup gives the gradient in the shape asked for, whichever view made it.
  EXPECT_EQ(nn::upstream(tape, a, "test").shape(), (Shape{3, 8}));
  EXPECT_EQ(nn::upstream(tape, a.reshape({4, 6}), "test").shape(), (Shape{4, 6}));
  EXPECT_EQ(nn::upstream(tape, z, "test").shape(), (Shape{4, 5}));
  EXPECT_FALSE(nn::upstream_if_any(tape, Tensor::empty(ctx(), {2}, DType::f32, "unused")).defined());

  const std::vector<double> td = widen(tv);
  const auto loss_of = [&](const std::vector<double>& xd, const std::vector<double>& wd,
                           const std::vector<double>& bd) {
    std::vector<double> ad(xd.size());
    for (size_t i = 0; i < xd.size(); ++i) ad[i] = std::tanh(xd[i]);
    return ref::mse(ref::linear(ad, 4, wd, bd, 6, 5, ops::Activation::none), td);
  };
  const std::vector<double> xd = widen(xv), wd = widen(wv), bd = widen(bv);
  EXPECT_NEAR(loss.download<float>()[0], loss_of(xd, wd, bd), 1e-6);
  const auto gx = ref::central_difference(xd, 1e-6, [&](const auto& v) { return loss_of(v, wd, bd); });
  const auto gw = ref::central_difference(wd, 1e-6, [&](const auto& v) { return loss_of(xd, v, bd); });
  const auto gb = ref::central_difference(bd, 1e-6, [&](const auto& v) { return loss_of(xd, wd, v); });
  ASSERT_NE(tape.find_grad(x), nullptr);
  for (const auto& [name, got, want] :
       {std::tuple{"x", tape.find_grad(x)->download<float>(), gx},
        std::tuple{"w", w.grad.download<float>(), gw}, std::tuple{"b", b.grad.download<float>(), gb}}) {
    SCOPED_TRACE(name);
    ASSERT_GT(max_abs(want), 1e-3);
    EXPECT_TRUE(ref::all_close(got, want, 1e-5 * max_abs(want), 1e-4));
  }
}

}  // namespace
}  // namespace uniplane
