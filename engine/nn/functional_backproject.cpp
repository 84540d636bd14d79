#include "engine/nn/functional_backproject.h"

#include "engine/nn/tape_grads.h"
#include "engine/ops/basic.h"
#include "engine/ops/elementwise.h"

namespace uniplane::nn {

namespace {

// The gradient that reached `y`, or zeros of its shape when nothing downstream used it.
Tensor upstream_or_zero(vk::Recorder& rec, const Tape& tape, const Tensor& y) {
  if (Tensor g = upstream_if_any(tape, y); g.defined()) return g;
  Tensor z = Tensor::empty(y.context(), y.shape(), DType::f32, y.name() + ".zero_grad");
  ops::fill(rec, z, 0.0f);
  return z;
}

}  // namespace

ops::BackprojectResult backproject(vk::Recorder& rec, Tape* tape, const ops::FragmentGrid& grid,
                                   const ops::VoxelLevel& level, const Tensor& features,
                                   const std::vector<ops::BackprojectView>& views,
                                   const ops::BackprojectOptions& options) {
  const ops::BackprojectResult y = ops::backproject(rec, grid, level, features, views, options);
  if (!tape || !tape->requires_grad(features) || level.size() == 0) return y;
  tape->record("backproject", {y.mean, y.std}, [=](vk::Recorder& r, Tape& t) {
    const Tensor gm = upstream_or_zero(r, t, y.mean), gs = upstream_or_zero(r, t, y.std);
    const ops::GradOut g = target_of(r, t, features);
    if (!g.accumulate) {
      ops::backproject_backward(r, grid, level, features, views, y, gm, gs, g.tensor, options);
      return;
    }
    const Tensor d = Tensor::empty(features.context(), features.shape(), DType::f32, "backproject.dfeatures");
    ops::backproject_backward(r, grid, level, features, views, y, gm, gs, d, options);
    ops::add(r, g.tensor, d, g.tensor);
  });
  return y;
}

}  // namespace uniplane::nn
