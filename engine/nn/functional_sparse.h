// Tape-aware wrappers (see functional.h) for the per-voxel ops of the sparse 3D network: sparse
// convolution (engine/ops/sparse_conv), channel concat (engine/ops/concat) and group norm
// (engine/ops/group_norm). Weights are plain tensors (a Parameter's value, or any tracked leaf).
#pragma once

#include "engine/nn/tape.h"
#include "engine/ops/activation.h"
#include "engine/tensor.h"

namespace uniplane::nn {

// y (nbr.dim(1), Cout) = act(sparse-conv(x, weight (K, Cin, Cout)) + bias); bias may be undefined. nbr and
// nbr_t are the kernel map (engine/ops/sparse_conv.h); the up convolution passes the down map swapped.
Tensor sparse_conv(vk::Recorder& rec, Tape* tape, const Tensor& x, const Tensor& weight, const Tensor& bias,
                   const Tensor& nbr, const Tensor& nbr_t, ops::Activation act);

// [a | b] along the channels.
Tensor concat_columns(vk::Recorder& rec, Tape* tape, const Tensor& a, const Tensor& b);

// Group norm over all voxels, groups of C / groups channels.
Tensor group_norm(vk::Recorder& rec, Tape* tape, const Tensor& x, const Tensor& gamma, const Tensor& beta,
                  int groups, float eps = 1e-5f);

// relu?(group_norm(x) + residual) in one apply pass (engine/ops/group_norm.h GroupNormEpilogue); residual
// may be undefined.
Tensor group_norm_act(vk::Recorder& rec, Tape* tape, const Tensor& x, const Tensor& gamma, const Tensor& beta,
                      int groups, float eps, const Tensor& residual, bool relu);

}  // namespace uniplane::nn
