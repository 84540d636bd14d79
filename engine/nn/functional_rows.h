// Tape-aware row ops (see functional.h) for the plane decoder and the fragment pipeline: gathering rows
// (queries' voxels, kept voxels), stacking two row sets (learned + tracking queries) and a matrix product
// against another row set (mask logits). All tensors f32 unless stated; gradients route to every input
// that requires grad, accumulating into the tape's targets.
#pragma once

#include "engine/nn/tape.h"
#include "engine/tensor.h"

namespace uniplane::nn {

// y (R, C) = src[rows[i], :] for src (N, C) and rows (R) i32, each in [0, N) and DISTINCT; R may be 0.
// Checked: shapes, dtypes, R <= N. Not checked here (it needs a readback): the values;
// ops::check_distinct_rows (engine/ops/row_gather.h) checks them on the host for debugging and tests.
// Out-of-range rows are undefined in the forward and get no gradient; duplicate rows make the backward
// undefined. Backward: grad(src)[rows[i]] += dy[i], a deterministic scatter without float atomics (the rows
// are distinct); rows not named get nothing. rows carries no gradient.
Tensor gather_rows(vk::Recorder& rec, Tape* tape, const Tensor& src, const Tensor& rows);

// [a; b] along dimension 0: a (Ra, ...), b (Rb, ...) with equal trailing dimensions, either may have 0
// rows. Gradients: grad(a) += dy[:Ra], grad(b) += dy[Ra:] (a and b may be the same tensor).
Tensor concat_rows(vk::Recorder& rec, Tape* tape, const Tensor& a, const Tensor& b);

// y (M, N) = a (M, K) * b (N, K)^T (engine/ops/gemm.h), e.g. mask logits = e * xi^T. Gradients:
// grad(a) += dy b, grad(b) += dy^T a (a and b may be the same tensor). Any of M, N, K may be 0 (K = 0
// gives zeros).
Tensor matmul_nt(vk::Recorder& rec, Tape* tape, const Tensor& a, const Tensor& b);

}  // namespace uniplane::nn
