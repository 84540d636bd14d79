// The backward of ops::gather_rows (engine/ops/sparse_voxels.h): out (M, C) = src[rows[m], :] gives
//   dsrc[rows[m], :] (+)= dout[m, :],
// rows of src that `rows` does not name get nothing (0 when dsrc is overwritten). One invocation per
// texel of dout (4 floats where C % 4 == 0 and the views are 16-byte aligned, else 1; SSBO floats where
// a view is not texel-aligned or too large for a texel buffer), a plain read-add-write: the rows must be
// DISTINCT (then no two invocations touch one element, and the result is deterministic without atomics).
// Distinctness is the caller's contract, not checked on the device (that would need a readback); with
// duplicates the sum is undefined. Rows outside [0, N) are skipped.
#pragma once

#include "engine/ops/linear.h"
#include "engine/tensor.h"

namespace uniplane::ops {

// dout (M, C) f32, rows (M) i32, dsrc.tensor (N, C) f32 (overwritten: zero-filled first, or accumulated).
void gather_rows_backward(vk::Recorder& rec, const Tensor& dout, const Tensor& rows, const GradOut& dsrc);

}  // namespace uniplane::ops
