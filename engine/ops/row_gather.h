// The backward of ops::gather_rows (engine/ops/sparse_voxels.h): out (M, C) = src[rows[m], :] gives
//   dsrc[rows[m], :] (+)= dout[m, :],
// rows of src that `rows` does not name get nothing (0 when dsrc is overwritten). One invocation per
// texel of dout (4 floats where C % 4 == 0 and the views are 16-byte aligned, else 1; SSBO floats where
// a view is not texel-aligned or too large for a texel buffer), a plain read-add-write: the rows must be
// DISTINCT (then no two invocations touch one element, and the result is deterministic without atomics).
// Distinctness is the caller's contract, not checked on the device (that would need a readback); with
// duplicates the sum is undefined. Rows outside [0, N) are skipped.
#pragma once

#include "engine/ops/grad_out.h"
#include "engine/tensor.h"

namespace uniplane::ops {

// dout (M, C) f32, rows (M) i32, dsrc.tensor (N, C) f32 (overwritten: zero-filled first, or accumulated).
void gather_rows_backward(vk::Recorder& rec, const Tensor& dout, const Tensor& rows, const GradOut& dsrc);

// Throws unless every value of rows (R) i32 is in [0, n) and no value repeats: the gather's contract,
// checked on the host (a download, so call it only once the work that wrote rows has been submitted and
// waited for; meant for debugging and tests, not for every step).
void check_distinct_rows(const Tensor& rows, int64_t n);

}  // namespace uniplane::ops
