#include "engine/nn/functional_point_voxel.h"

#include "engine/nn/tape_grads.h"

namespace uniplane::nn {

Tensor devoxelize(vk::Recorder& rec, Tape* tape, const ops::PointVoxelMap& map,
                  const Tensor& voxel_features) {
  Tensor y = ops::devoxelize(rec, map, voxel_features);
  if (!tape || !tape->requires_grad(voxel_features)) return y;
  tape->record("devoxelize", {y}, [=](vk::Recorder& r, Tape& t) {
    ops::devoxelize_backward(r, map, upstream(t, y, "devoxelize"), target_of(r, t, voxel_features));
  });
  return y;
}

Tensor voxelize_mean(vk::Recorder& rec, Tape* tape, const ops::PointVoxelMap& map,
                     const Tensor& point_features) {
  Tensor y = ops::voxelize_mean(rec, map, point_features);
  if (!tape || !tape->requires_grad(point_features)) return y;
  tape->record("voxelize_mean", {y}, [=](vk::Recorder& r, Tape& t) {
    ops::voxelize_mean_backward(r, map, upstream(t, y, "voxelize_mean"), target_of(r, t, point_features));
  });
  return y;
}

}  // namespace uniplane::nn
