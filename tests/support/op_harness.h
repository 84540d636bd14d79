// The op harness: an op family declares each case once (its inputs with shapes, ranges and a seed; how to
// run the forward and the backward; its double reference; the FLOPs and bytes its dispatches declare), and
// from that one declaration come
//  - the forward check: every output against the double reference,
//  - the gradient check: the gradient of L = sum_j w_j y_j (y the first output, w drawn in [-1, 1] from
//    the case's seed) with respect to every differentiated input against central differences of the
//    double reference (ref::central_difference),
//  - the cost check (in both, on a profiled context): the FLOPs and bytes the dispatches report to the
//    profiler against the declared ones,
//  - the bench row (tests/op_bench.cpp): device ms, GFLOP/s, GB/s and temporaries of the forward and the
//    explicit backward, beside the case's CPU peer when it has one.
// The families' declarations live in tests/ops/ and are listed by the build (tests/ops/families.h); the
// generated tests are tests/op_harness_test.cpp.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "engine/nn/tape.h"
#include "engine/tensor.h"
#include "engine/vk/context.h"
#include "engine/vk/recorder.h"

namespace uniplane::test {

// The inputs' values in double (exactly the f32 values uploaded), in declaration order.
using HostInputs = std::vector<std::vector<double>>;

// |got_i - want_i| <= atol + atol_of_max * max_j |want_j| + rtol * |scale_i|, where scale defaults to
// want (the usual relative tolerance) and may be given per element (e.g. a row's sum of |x|). For the
// gradients of elementwise ops, atol_times_dy scales atol by |dy_i| (dy is the first output's gradient).
struct Tolerance {
  double atol = 0, rtol = 0, atol_of_max = 0;
  bool atol_times_dy = false;
  std::function<std::vector<double>(const HostInputs&)> scale;  // optional, for the first output
};

struct OpInput {
  std::string name;
  Shape shape;
  double lo = -1, hi = 1;     // values drawn uniformly in [lo, hi)
  bool differentiate = true;  // its gradient is checked, when the case has one
};

struct OpCase {
  std::string name;  // unique within its family, e.g. "13x29_lane"
  std::vector<OpInput> inputs;
  uint64_t seed = 1;
  // Optional: edits the drawn values before upload (e.g. moves samples off a kink).
  std::function<void(std::vector<std::vector<float>>&)> prepare;
  // Optional: false where the device cannot run this case (it is then skipped, with the reason).
  std::function<bool(vk::Context&)> supported;

  // Records the op on the uploaded inputs and returns its outputs. With a tape, the op's tape wrapper
  // records its backward (how `Backward::tape` runs the gradient).
  std::function<std::vector<Tensor>(vk::Recorder&, nn::Tape*, const std::vector<Tensor>&)> forward;
  std::function<std::vector<std::vector<double>>(const HostInputs&)> reference;
  Tolerance forward_tol;
  std::vector<Tolerance> output_tol;  // outputs 1, 2, ... where theirs differ from forward_tol

  enum class Backward { none, tape, explicit_op };
  Backward backward_via = Backward::none;
  // For explicit_op: the gradient of every input (undefined where not differentiated) given the inputs,
  // the forward's outputs and dy for the first output.
  std::function<std::vector<Tensor>(vk::Recorder&, const std::vector<Tensor>& x, const std::vector<Tensor>& y,
                                    const Tensor& dy)>
      backward;
  double fd_step = 1e-6;
  // The check fails on an input whose central differences are zero everywhere (it would prove nothing)
  // unless the true gradient may be zero (softmax over one column; relu of one negative sample).
  bool gradient_may_vanish = false;
  Tolerance grad_tol;  // scale, if given, is per element of the input's gradient (all inputs alike)

  // What the forward's (and an explicit backward's) dispatches declare to the profiler, summed.
  double flops = 0, bytes = 0, backward_flops = 0, backward_bytes = 0;
  // False where the dispatches' costs follow a kernel's own work split (chunk counts chosen from the
  // device), which a declaration would only copy; the bench rows then report device time alone.
  bool check_cost = true;

  // Bench cases only: a CPU peer of the case (tools/bench) that op_bench times beside the device, on the
  // drawn inputs (after `prepare`), over `repeats` runs; one row per peer configuration (e.g. thread count).
  struct PeerTiming {
    std::string name;
    double forward_ms = 0, backward_ms = 0;  // medians; 0 where the peer has no such pass
  };
  std::function<std::vector<PeerTiming>(const std::vector<std::vector<float>>& x, int repeats)> cpu_peer;
};

struct OpFamily {
  std::string name;
  std::function<std::vector<OpCase>()> test_cases;   // tiny odd shapes, fixed seeds
  std::function<std::vector<OpCase>()> bench_cases;  // the shapes the bench rows report
};

// The drawn inputs (after `prepare`), in f32.
std::vector<std::vector<float>> draw_inputs(const OpCase& c);
// Those values as the case's input tensors, in declaration order.
std::vector<Tensor> upload_inputs(vk::Context& ctx, const OpCase& c,
                                  const std::vector<std::vector<float>>& values);
// The upstream gradient dy the checks give the first output y0: w in [-1, 1) from the case's seed.
Tensor upstream_gradient(vk::Context& ctx, const OpCase& c, const Tensor& y0);

// Each check also compares the FLOPs and bytes the dispatches declare with the case's when ctx has the
// profiler on (the forward's; an explicit backward's).
::testing::AssertionResult check_forward(vk::Context& ctx, const OpCase& c);
::testing::AssertionResult check_gradients(vk::Context& ctx, const OpCase& c);

}  // namespace uniplane::test
