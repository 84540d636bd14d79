// Channel concatenation of per-voxel features: y (N, C1 + C2) = [a (N, C1) | b (N, C2)], and its
// backward, the split of dy into da, db (each overwritten or accumulated). One copy shader
// (shaders/concat/copy_columns) per part.
// Row concatenation: y (Ra + Rb, C) = [a (Ra, C); b (Rb, C)] (either may have 0 rows; any rank >= 1 with
// equal trailing dimensions, rows along dimension 0), and its split backward: the same shader over the
// tensors viewed as one row each, so no view needs a descriptor-aligned offset.
#pragma once

#include "engine/ops/grad_out.h"
#include "engine/tensor.h"

namespace uniplane::ops {

void concat_columns(vk::Recorder& rec, const Tensor& a, const Tensor& b, const Tensor& y);
void concat_columns_backward(vk::Recorder& rec, const Tensor& dy, const GradOut& da, const GradOut& db);

void concat_rows(vk::Recorder& rec, const Tensor& a, const Tensor& b, const Tensor& y);
// da or db may be undefined (that part's gradient is not wanted).
void concat_rows_backward(vk::Recorder& rec, const Tensor& dy, const GradOut& da, const GradOut& db);

}  // namespace uniplane::ops
