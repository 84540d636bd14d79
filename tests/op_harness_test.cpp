// The tests the op harness generates from the families' declarations (tests/ops/<family>.cpp), one test
// per family (each ctest entry is a process with its own device and its own shader compiles, so neither
// cases nor checks are entries of their own): every case's forward against the double reference, every
// case with a backward the gradients of each differentiated input against central differences of the
// reference, and the FLOPs and bytes the dispatches of both declare (tests/support/op_harness.h). The
// harness's own test: each check fails on a case whose op is deliberately wrong (a gradient with another
// derivative, one scaled by 1 + 1e-3, one recorded on the tape with a wrong closure or not at all; a
// forward off by 1e-4; a miscounted cost), and a gradient check that could not fail is refused.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/nn/tape_grads.h"
#include "engine/ops/basic.h"
#include "engine/ops/elementwise.h"
#include "tests/ops/families.h"
#include "tests/support/op_harness.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

std::vector<std::string> family_names() {
  std::vector<std::string> out;
  for (const test::OpFamily& f : test::op_families()) out.push_back(f.name);
  return out;
}

test::OpFamily family(const std::string& name) {
  for (test::OpFamily& f : test::op_families())
    if (f.name == name) return f;
  throw std::logic_error("no op family " + name);
}

std::unique_ptr<vk::Context> profiled_context() {
  vk::ContextOptions o;
  o.profile = true;
  return test::TestDevice::get().make_context(o);
}

class OpFamilyTest : public test::VkTest, public ::testing::WithParamInterface<std::string> {};

TEST_P(OpFamilyTest, MatchesReferenceAndCentralDifferences) {
  const std::unique_ptr<vk::Context> ctx = profiled_context();
  int forwards = 0, backwards = 0;
  for (const test::OpCase& c : family(GetParam()).test_cases()) {
    if (c.supported && !c.supported(*ctx)) continue;
    SCOPED_TRACE(GetParam() + " " + c.name);
    EXPECT_TRUE(test::check_forward(*ctx, c));
    ++forwards;
    if (c.backward_via == test::OpCase::Backward::none) continue;
    EXPECT_TRUE(test::check_gradients(*ctx, c));
    ++backwards;
  }
  EXPECT_GT(forwards, 0);
  RecordProperty("backward_cases", backwards);
}

// y = tanh(x) on 37 elements in [-3, 3], with the correct explicit backward and the tolerances of the
// elementwise family; the self-tests break one part at a time.
test::OpCase tanh_case() {
  test::OpCase c;
  c.name = "tanh_37";
  c.inputs = {{"x", {37}, -3, 3}};
  c.seed = 7;
  c.forward = [](vk::Recorder& rec, nn::Tape*, const std::vector<Tensor>& x) {
    const Tensor y = Tensor::empty(x[0].context(), x[0].shape(), DType::f32, "y");
    ops::activation(rec, ops::Activation::tanh, x[0], y);
    return std::vector<Tensor>{y};
  };
  c.reference = [](const test::HostInputs& x) {
    std::vector<double> y;
    for (double v : x[0]) y.push_back(std::tanh(v));
    return std::vector<std::vector<double>>{y};
  };
  c.forward_tol = {2e-7, 2e-6};
  c.flops = 37;
  c.bytes = 8 * 37;
  c.backward_via = test::OpCase::Backward::explicit_op;
  c.backward = [](vk::Recorder& rec, const std::vector<Tensor>& x, const std::vector<Tensor>&,
                  const Tensor& dy) {
    const Tensor dx = Tensor::empty(x[0].context(), x[0].shape(), DType::f32, "dx");
    ops::activation_backward(rec, ops::Activation::tanh, x[0], dy, dx);
    return std::vector<Tensor>{dx};
  };
  c.grad_tol = {1e-6, 2e-6};
  c.grad_tol.atol_times_dy = true;
  c.backward_flops = 3 * 37;
  c.backward_bytes = 12 * 37;
  return c;
}

// A tape forward for tanh_case whose backward closure writes `act`'s derivative scaled by `scale`, or
// records nothing when `record` is false.
test::OpCase tape_tanh_case(ops::Activation act, float scale, bool record) {
  test::OpCase c = tanh_case();
  c.backward_via = test::OpCase::Backward::tape;
  c.forward = [act, scale, record](vk::Recorder& rec, nn::Tape* tape, const std::vector<Tensor>& in) {
    const Tensor x = in[0], y = Tensor::empty(x.context(), x.shape(), DType::f32, "y");
    ops::activation(rec, ops::Activation::tanh, x, y);
    if (tape && record)
      tape->record("tanh under test", {y}, [=](vk::Recorder& r, nn::Tape& t) {
        const ops::GradOut g = nn::target_of(r, t, x);
        ops::activation_backward(r, act, x, nn::upstream(t, y, "tanh under test"), g.tensor);
        ops::scale_shift(r, g.tensor, g.tensor, scale, 0.0f);
      });
    return std::vector<Tensor>{y};
  };
  return c;
}

class OpHarnessSelfTest : public test::VkTest {};

// One test, not one per check: each test is a process of its own under ctest.
TEST_F(OpHarnessSelfTest, PassesTheRightOpAndCatchesWrongOnes) {
  const std::unique_ptr<vk::Context> ctx = profiled_context();
  EXPECT_TRUE(test::check_forward(*ctx, tanh_case()));
  EXPECT_TRUE(test::check_gradients(*ctx, tanh_case()));
  EXPECT_TRUE(test::check_gradients(*ctx, tape_tanh_case(ops::Activation::tanh, 1.0f, true)));

  test::OpCase other = tanh_case();  // sigmoid's derivative in place of tanh's
  other.backward = [](vk::Recorder& rec, const std::vector<Tensor>& x, const std::vector<Tensor>&,
                      const Tensor& dy) {
    const Tensor dx = Tensor::empty(x[0].context(), x[0].shape(), DType::f32, "dx");
    ops::activation_backward(rec, ops::Activation::sigmoid, x[0], dy, dx);
    return std::vector<Tensor>{dx};
  };
  EXPECT_FALSE(test::check_gradients(*ctx, other));
  test::OpCase scaled = tanh_case();  // right direction, 0.1% too large
  const auto right = scaled.backward;
  scaled.backward = [right](vk::Recorder& rec, const std::vector<Tensor>& x, const std::vector<Tensor>& y,
                            const Tensor& dy) {
    std::vector<Tensor> dx = right(rec, x, y, dy);
    ops::scale_shift(rec, dx[0], dx[0], 1.001f, 0.0f);
    return dx;
  };
  scaled.backward_flops += 2 * 37;  // the scaling's own cost, so that only the gradient is wrong
  scaled.backward_bytes += 8 * 37;
  EXPECT_FALSE(test::check_gradients(*ctx, scaled));
  test::OpCase none = tanh_case();  // a backward that gives no gradient
  none.backward = [](vk::Recorder&, const std::vector<Tensor>&, const std::vector<Tensor>&, const Tensor&) {
    return std::vector<Tensor>{Tensor()};
  };
  none.backward_flops = none.backward_bytes = 0;
  EXPECT_FALSE(test::check_gradients(*ctx, none));
  EXPECT_FALSE(test::check_gradients(*ctx, tape_tanh_case(ops::Activation::sigmoid, 1.0f, true)));
  EXPECT_FALSE(test::check_gradients(*ctx, tape_tanh_case(ops::Activation::tanh, 1.001f, true)));
  EXPECT_FALSE(test::check_gradients(*ctx, tape_tanh_case(ops::Activation::tanh, 1.0f, false)));
  test::OpCase flat = tanh_case();  // a constant op and a zero gradient: right, but it proves nothing
  flat.reference = [](const test::HostInputs& x) {
    return std::vector<std::vector<double>>{std::vector<double>(x[0].size(), 0.5)};
  };
  flat.backward = [](vk::Recorder& rec, const std::vector<Tensor>& x, const std::vector<Tensor>&,
                     const Tensor&) {
    const Tensor dx = Tensor::empty(x[0].context(), x[0].shape(), DType::f32, "dx");
    ops::fill(rec, dx, 0.0f);
    return std::vector<Tensor>{dx};
  };
  flat.check_cost = false;
  EXPECT_FALSE(test::check_gradients(*ctx, flat));
  flat.gradient_may_vanish = true;
  EXPECT_TRUE(test::check_gradients(*ctx, flat));

  test::OpCase off = tanh_case();  // the reference 1e-4 relative away from the op
  const auto right_ref = off.reference;
  off.reference = [right_ref](const test::HostInputs& x) {
    auto y = right_ref(x);
    for (double& v : y[0]) v *= 1 + 1e-4;
    return y;
  };
  EXPECT_FALSE(test::check_forward(*ctx, off));
  test::OpCase one = tanh_case();  // one element wrong
  one.reference = [right_ref](const test::HostInputs& x) {
    auto y = right_ref(x);
    y[0][36] += 1e-4;
    return y;
  };
  EXPECT_FALSE(test::check_forward(*ctx, one));
  test::OpCase flops = tanh_case();
  flops.flops += 1;
  EXPECT_FALSE(test::check_forward(*ctx, flops));
  EXPECT_TRUE(test::check_gradients(*ctx, flops));  // the backward's cost is still right
  test::OpCase bytes = tanh_case();
  bytes.backward_bytes -= 4;
  EXPECT_TRUE(test::check_forward(*ctx, bytes));
  EXPECT_FALSE(test::check_gradients(*ctx, bytes));
}

std::string param_name(const ::testing::TestParamInfo<std::string>& info) {
  return info.param;
}

INSTANTIATE_TEST_SUITE_P(Ops, OpFamilyTest, ::testing::ValuesIn(family_names()), param_name);

}  // namespace
}  // namespace uniplane
