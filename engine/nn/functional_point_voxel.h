// Tape-aware wrappers (see functional.h) for SPVCNN's point branch (engine/ops/point_voxel): trilinear
// devoxelisation of coarse voxel features onto the points and the mean voxelisation of point features.
// The map is built once per pair of sets (ops::point_voxel_map) and shared by both directions.
#pragma once

#include "engine/nn/tape.h"
#include "engine/ops/point_voxel.h"
#include "engine/tensor.h"

namespace uniplane::nn {

// (map.n_points, C) from voxel_features (map.n_voxels, C).
Tensor devoxelize(vk::Recorder& rec, Tape* tape, const ops::PointVoxelMap& map, const Tensor& voxel_features);

// (map.n_voxels, C) from point_features (map.n_points, C).
Tensor voxelize_mean(vk::Recorder& rec, Tape* tape, const ops::PointVoxelMap& map,
                     const Tensor& point_features);

}  // namespace uniplane::nn
