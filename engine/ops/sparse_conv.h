// Sparse 3D convolution over the occupied voxels of a fragment, f32, output-stationary (no atomics):
//   forward      y[i]  = act(sum_k x[nbr[k, i]] W[k] + bias)          (rows with nbr = -1 contribute 0)
//   input grad   dx[j] = sum_k dz[nbr_t[k, j]] W[k]^T                 (the same kernel, transposed map)
//   weight grad  dW[k] = sum_i x[nbr[k, i]]^T dz[i]                   (fixed row chunks, partials added in
//                                                                      chunk order: deterministic)
//   bias grad    db    = column sums of dz, dz = dy * act'(y)          (ops::bias_act_backward)
// Kernel maps follow engine/ops/kernel_map.h's contract: nbr is (K, n_out) int32 with the input row feeding
// output i through offset k, or -1; nbr_t is (K, n_in) with the output row fed by input j, or -1. Offsets:
// submanifold 3x3x3 k = (dx+1) + 3(dy+1) + 9(dz+1); 1x1x1 K = 1; strided 2x2x2 down k = ox + 2oy + 4oz. The
// transposed (up) convolution is this convolution with the down map's nbr and nbr_t swapped.
// Features are (N, C) row-major, weights (K, Cin, Cout), bias Cout values.
//
// Two formulations, picked by ctx.cpu_kernels() like ops::gemm: on CPU devices the weights are packed
// and the rows gathered into the subgroup-rotation kernel (shaders/sparse_conv/gather_rotate), and the
// weight gradient is the rotation GEMM x_seg^T dz_seg over per-(offset, chunk) pair lists compacted from
// nbr, their rows gathered and transposed into the GEMM's packed layout first (compact_pairs +
// weight_grad_pack + weight_grad_gemm); on GPUs a plain one-invocation-per-(row, 4 channels) kernel
// (gather_simple) and 4 x 8 tiles per invocation (weight_grad_vec4 / weight_grad_scalar).
#pragma once

#include <string>

#include "engine/ops/activation.h"
#include "engine/ops/grad_out.h"
#include "engine/tensor.h"

namespace uniplane::ops {

// Which kernel sparse_conv_forward uses on this context ("rotate" or "simple"), for reports.
std::string sparse_conv_kernel_name(vk::Context& ctx);

// y (n_out, Cout) = act(gather-conv(x (n_in, Cin), W) + bias); bias may be undefined. accumulate adds the
// convolution (before the activation, which must then be none) to y's contents.
void sparse_conv_forward(vk::Recorder& rec, const Tensor& x, const Tensor& weight, const Tensor& bias,
                         const Tensor& nbr, Activation act, const Tensor& y, bool accumulate = false);

// dx (n_in, Cin) (+)= sum_k dz[nbr_t[k, j]] W[k]^T.
void sparse_conv_input_grad(vk::Recorder& rec, const Tensor& dz, const Tensor& weight, const Tensor& nbr_t,
                            const GradOut& dx);

// dW (K, Cin, Cout) (+)= sum_i x[nbr[k, i]]^T dz[i], deterministic.
void sparse_conv_weight_grad(vk::Recorder& rec, const Tensor& x, const Tensor& dz, const Tensor& nbr,
                             const GradOut& dweight);

struct SparseConvGrads {
  GradOut dx, dweight, dbias;
};

// The whole backward: y is the forward's output, dy the gradient at y, dz scratch of y's shape (unused,
// may be undefined, when act is none and no bias gradient is wanted).
void sparse_conv_backward(vk::Recorder& rec, const Tensor& x, const Tensor& weight, const Tensor& nbr,
                          const Tensor& nbr_t, Activation act, const Tensor& y, const Tensor& dy,
                          const Tensor& dz, const SparseConvGrads& grads);

}  // namespace uniplane::ops
