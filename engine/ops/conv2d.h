// 2D convolution, f32, channels-last (DESIGN §3-4):
//   x      N x H x W x Cin
//   weight Cout x k x k x (Cin / groups)    (PyTorch's OIHW with the channel axis moved last)
//   bias   Cout values (optional)
//   y      N x Ho x Wo x Cout,  Ho = (H + 2 pad - k) / stride + 1 (likewise Wo), zero padding,
//   y = act(conv(x, weight) + bias), the activation fused (engine/ops/activation.h).
// Output channel co belongs to group co / (Cout / groups) and reads input channels
// [g Cin/groups, (g+1) Cin/groups).
//
// Schemes (conv2d_scheme names the one used; measured by tests/op_bench --family conv2d):
//  - "gemm":        groups 1, 1x1, stride 1, no padding: y (N H W x Cout) = x (N H W x Cin) W^T, one
//  ops::gemm.
//  - "implicit-gemm": other groups-1 convolutions where ops::gemm uses its packed (rotate) kernel (CPU
//                   devices): shaders/conv2d/im2col_pack writes the patch matrix straight into the
//                   GEMM's packed A layout (ops::gemm_packed_a), so it is never stored; fused epilogue.
//  - "im2col+gemm": the same elsewhere (GPUs): shaders/conv2d/im2col gathers the k k Cin patch of every
//                   output pixel into rows of a scratch matrix (in row chunks bounded by the device's
//                   binding limits), then ops::gemm with the fused bias/activation epilogue.
//  - "depthwise":   groups == Cin == Cout: the direct kernel shaders/conv2d/depthwise (4 channels per
//                   invocation when C % 4 == 0).
//  - "direct":      any other grouping: shaders/conv2d/direct, one output per invocation.
// Backward (conv2d_backward): dz = dy act'(y) and the bias gradient come from ops::bias_act_backward on
// the (N Ho Wo x Cout) view; the GEMM schemes (implicit-gemm included: the patch matrix is the B operand
// of dW there, so it is stored; at stride 1, dx is the implicit-gemm convolution of dz with the flipped
// weight, shaders/conv2d/flip_weight, padding k - 1 - pad) take dW and the patch-matrix gradient as GEMMs and
// fold the latter back to dx with the gather shaders/conv2d/col2im; the depthwise scheme uses the gather
// shaders/conv2d/depthwise_dx and per-output-row partials shaders/conv2d/depthwise_dw; the grouped
// direct scheme the gather shaders/conv2d/direct_dx and fixed 256-pixel chunks shaders/conv2d/direct_dw.
// Partials are summed in order by linear/column_sum. No atomics: every gradient is deterministic.
#pragma once

#include <cstdint>
#include <string>

#include "engine/ops/activation.h"
#include "engine/ops/grad_out.h"
#include "engine/tensor.h"

namespace uniplane::ops {

struct Conv2dParams {
  int64_t kernel = 3;  // k (square kernels)
  int64_t stride = 1;
  int64_t padding = 1;  // zero padding on every side
  int64_t groups = 1;
  Activation activation = Activation::none;
  // Largest patch-matrix chunk (im2col+gemm) or packed-A chunk (implicit-gemm) in bytes; 0: the device's
  // binding limits. Smaller values split the output rows into more chunks (tests exercise that).
  uint64_t max_patch_bytes = 0;
  // "" picks the scheme by the rules above; otherwise one of the four names, where it applies ("direct"
  // applies to every convolution): benchmarks use this to measure the alternatives.
  std::string scheme;
};

// Output size along one axis; throws when the kernel does not fit.
int64_t conv2d_output_size(int64_t in, const Conv2dParams& p);
// "gemm", "implicit-gemm", "im2col+gemm", "depthwise" or "direct" for these channel counts (p.scheme if set;
// throws where a forced scheme does not apply).
std::string conv2d_scheme(vk::Context& ctx, const Conv2dParams& p, int64_t cin, int64_t cout);

void conv2d_forward(vk::Recorder& rec, const Tensor& x, const Tensor& weight, const Tensor& bias,
                    const Conv2dParams& p, const Tensor& y);  // bias may be undefined

struct Conv2dGrads {
  GradOut dx, dweight, dbias;  // undefined tensors are not computed
};

// y is the forward's output (act' is evaluated from it), dy the gradient arriving at y.
void conv2d_backward(vk::Recorder& rec, const Tensor& x, const Tensor& weight, const Conv2dParams& p,
                     const Tensor& y, const Tensor& dy, const Conv2dGrads& grads);

}  // namespace uniplane::ops
