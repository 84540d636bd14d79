#include "tests/support/op_harness.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "engine/nn/rng.h"
#include "engine/nn/tape_grads.h"
#include "engine/ops/basic.h"
#include "engine/vk/profiler.h"
#include "tests/reference/losses.h"

namespace uniplane::test {

namespace {

HostInputs widen_all(const std::vector<std::vector<float>>& v) {
  HostInputs out;
  for (const auto& x : v) out.emplace_back(x.begin(), x.end());
  return out;
}

// The upstream gradient of the first output: w in [-1, 1) from the case's seed (a stream of its own).
std::vector<float> upstream_weights(const OpCase& c, size_t n) {
  nn::Rng rng(c.seed, "op_harness.dy");
  std::vector<float> w(n);
  for (float& x : w) x = float(rng.uniform(-1, 1));
  return w;
}

::testing::AssertionResult compare(const std::vector<float>& got, const std::vector<double>& want,
                                   const Tolerance& tol, const std::vector<double>* scale,
                                   const std::vector<float>* dy = nullptr) {
  if (tol.atol_times_dy && (!dy || dy->size() != want.size()))
    return ::testing::AssertionFailure() << "atol_times_dy needs dy of the gradient's size";
  if (got.size() != want.size())
    return ::testing::AssertionFailure() << "size " << got.size() << " vs reference " << want.size();
  if (scale && scale->size() != want.size())
    return ::testing::AssertionFailure()
           << "tolerance scale has " << scale->size() << " elements, not " << want.size();
  double max_want = 0;
  for (double w : want) max_want = std::max(max_want, std::abs(w));
  const double atol = tol.atol + tol.atol_of_max * max_want;
  size_t bad = 0, worst_i = 0;
  double worst = 0;
  std::ostringstream first;
  first.precision(9);
  for (size_t i = 0; i < got.size(); ++i) {
    const double err = std::abs(double(got[i]) - want[i]);
    const double lim = atol * (tol.atol_times_dy ? std::abs(double((*dy)[i])) : 1.0) +
                       tol.rtol * std::abs(scale ? (*scale)[i] : want[i]);
    if (!(err <= lim)) {  // NaN fails
      if (bad < 5)
        first << " [" << i << "] got " << got[i] << " want " << want[i] << " (tolerance " << lim << ")";
      ++bad;
    }
    if (err > worst || (std::isnan(err) && !std::isnan(worst))) {
      worst = err;
      worst_i = i;
    }
  }
  if (bad == 0) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << bad << " of " << got.size() << " elements outside tolerance:" << first.str() << "; worst error "
         << worst << " at " << worst_i;
}

double sum_declared(const vk::Profiler& p, double vk::ProfiledDispatch::*field) {
  double s = 0;
  for (const vk::ProfiledDispatch& e : p.events()) s += e.*field;
  return s;
}

bool same_cost(double got, double want) {
  return std::abs(got - want) <= 1e-9 * std::max(1.0, std::abs(want));
}

// With a profiler on ctx: the FLOPs and bytes its recorded dispatches declare against the case's.
::testing::AssertionResult declared_cost_matches(vk::Context& ctx, double flops, double bytes,
                                                 const char* what) {
  const vk::Profiler* p = ctx.profiler();
  if (!p) return ::testing::AssertionSuccess();
  const double f = sum_declared(*p, &vk::ProfiledDispatch::flops),
               b = sum_declared(*p, &vk::ProfiledDispatch::bytes);
  if (same_cost(f, flops) && same_cost(b, bytes)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << what << " dispatches declare " << f << " FLOPs and " << b
                                       << " bytes; the case declares " << flops << " and " << bytes;
}

}  // namespace

std::vector<Tensor> upload_inputs(vk::Context& ctx, const OpCase& c,
                                  const std::vector<std::vector<float>>& values) {
  std::vector<Tensor> out;
  for (size_t i = 0; i < c.inputs.size(); ++i)
    out.push_back(Tensor::from(ctx, c.inputs[i].shape, values[i], c.inputs[i].name));
  return out;
}

Tensor upstream_gradient(vk::Context& ctx, const OpCase& c, const Tensor& y0) {
  return Tensor::from(ctx, y0.shape(), upstream_weights(c, size_t(y0.numel())), "harness.dy");
}

std::vector<std::vector<float>> draw_inputs(const OpCase& c) {
  nn::Rng rng(c.seed);
  std::vector<std::vector<float>> values;
  for (const OpInput& in : c.inputs) {
    std::vector<float> v(size_t(shape_numel(in.shape)));
    for (float& x : v) x = float(rng.uniform(in.lo, in.hi));
    values.push_back(std::move(v));
  }
  if (c.prepare) c.prepare(values);
  return values;
}

::testing::AssertionResult check_forward(vk::Context& ctx, const OpCase& c) {
  const auto values = draw_inputs(c);
  const std::vector<Tensor> x = upload_inputs(ctx, c, values);
  if (ctx.profiler()) ctx.profiler()->clear();
  std::vector<Tensor> y;
  {
    vk::Recorder rec(ctx);
    y = c.forward(rec, nullptr, x);
    rec.submit_and_wait();
  }
  if (c.check_cost)
    if (auto r = declared_cost_matches(ctx, c.flops, c.bytes, "forward"); !r) return r;
  const HostInputs host = widen_all(values);
  const auto want = c.reference(host);
  if (want.size() != y.size())
    return ::testing::AssertionFailure() << y.size() << " outputs, reference gives " << want.size();
  const std::vector<double> scale = c.forward_tol.scale ? c.forward_tol.scale(host) : std::vector<double>();
  for (size_t k = 0; k < y.size(); ++k) {
    const Tolerance& tol = k > 0 && k <= c.output_tol.size() ? c.output_tol[k - 1] : c.forward_tol;
    auto r = compare(y[k].download<float>(), want[k], tol, k == 0 && c.forward_tol.scale ? &scale : nullptr);
    if (!r) return r << " (output " << k << ")";
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult check_gradients(vk::Context& ctx, const OpCase& c) {
  if (c.backward_via == OpCase::Backward::none)
    return ::testing::AssertionFailure() << "the case declares no backward";
  const auto values = draw_inputs(c);
  const std::vector<Tensor> x = upload_inputs(ctx, c, values);
  std::vector<std::vector<float>> got(x.size());
  {
    nn::Tape tape(ctx);
    const bool via_tape = c.backward_via == OpCase::Backward::tape;
    if (via_tape)
      for (size_t i = 0; i < x.size(); ++i)
        if (c.inputs[i].differentiate) tape.track(x[i]);
    vk::Recorder rec(ctx);
    const std::vector<Tensor> y = c.forward(rec, via_tape ? &tape : nullptr, x);
    const Tensor dy = upstream_gradient(ctx, c, y[0]);
    std::vector<Tensor> dx;
    if (via_tape) {
      // dy seeds the output's gradient; the root is a fresh one-element tensor no op wrote, so the replay
      // runs exactly the backwards that dy reaches.
      ops::copy(rec, dy, tape.grad_target(rec, y[0]).tensor);
      tape.backward(rec, Tensor::empty(ctx, {1}, DType::f32, "harness.root"));
      for (size_t i = 0; i < x.size(); ++i)
        dx.push_back(c.inputs[i].differentiate ? nn::upstream_if_any(tape, x[i]) : Tensor());
      rec.submit_and_wait();
    } else {
      // The backward in a submission of its own, so that a profiler sees its dispatches alone.
      rec.submit_and_wait();
      if (ctx.profiler()) ctx.profiler()->clear();
      vk::Recorder brec(ctx);
      dx = c.backward(brec, x, y, dy);
      brec.submit_and_wait();
      if (c.check_cost)
        if (auto r = declared_cost_matches(ctx, c.backward_flops, c.backward_bytes, "backward"); !r) return r;
    }
    for (size_t i = 0; i < x.size(); ++i) {
      if (!c.inputs[i].differentiate) continue;
      if (i >= dx.size() || !dx[i].defined())
        return ::testing::AssertionFailure() << "no gradient for input '" << c.inputs[i].name << "'";
      got[i] = dx[i].download<float>();
    }
  }
  const HostInputs host = widen_all(values);
  const auto w = upstream_weights(c, c.reference(host)[0].size());
  const std::vector<double> scale = c.grad_tol.scale ? c.grad_tol.scale(host) : std::vector<double>();
  for (size_t i = 0; i < x.size(); ++i) {
    if (!c.inputs[i].differentiate) continue;
    HostInputs h = host;
    const auto fd = ref::central_difference(host[i], c.fd_step, [&](const std::vector<double>& v) {
      h[i] = v;
      const auto y = c.reference(h)[0];
      double l = 0;
      for (size_t j = 0; j < y.size(); ++j) l += double(w[j]) * y[j];
      return l;
    });
    double max_fd = 0;
    for (double g : fd) max_fd = std::max(max_fd, std::abs(g));
    if (!(max_fd > 0) && !c.gradient_may_vanish)
      return ::testing::AssertionFailure() << "the gradient of '" << c.inputs[i].name
                                           << "' is zero everywhere: the check would prove nothing";
    auto r = compare(got[i], fd, c.grad_tol, c.grad_tol.scale ? &scale : nullptr, &w);
    if (!r) return r << " (gradient of '" << c.inputs[i].name << "')";
  }
  return ::testing::AssertionSuccess();
}

}  // namespace uniplane::test
