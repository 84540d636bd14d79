// Back-projection of 2D feature maps into the voxels of one fragment level (NeuralRecon/PlanarRecon
// back_project, plus UniPlane's view-consistency feature), forward and backward.
//
// For each voxel c of a level (engine/ops/volume.h: finest-resolution coordinates; the world point is
// origin + c · voxel_size, no half-voxel offset, whatever the level's stride) and each of V views:
// project with the view's K (already scaled to the feature map's resolution; PlanarRecon divides fx, fy,
// cx, cy by 4·2^scale) and world-to-camera; the view is valid when z > 0 and the projection (u, v) lies
// in the validity box, by default [0, W-1] x [0, H-1] (BackprojectOptions::valid_box). Pixel-centre
// convention (PlanarRecon's grid_sample with align_corners=True): texel (x, y) is centred on the integer
// image coordinates (x, y); the sample is bilinear between texels floor(u), floor(u)+1 (and in v), zero
// padding. Outputs per voxel:
//   mean  (N, C)  mean of the samples over the valid views,
//   std   (N, C)  sqrt(max(E[f²] - E[f]², 0) + ε) over the valid views (ε = std_epsilon, default 1e-6,
//                 so sqrt(ε) = 1e-3 for a voxel seen by one view),
//   count (N)     i32, number of valid views,
//   depth (N)     NeuralRecon/PlanarRecon's depth channel: z̄ = mean camera depth over the valid views,
//                 normalised over the level's voxels with z̄ > 0 as (z̄ - mean) / (‖z̄ - mean‖₂ + 1e-5)
//                 (the L2 norm, not the std, as their code does).
// Voxels seen by no view get 0 in every output.
//
// Backward: the gradient of a loss with respect to the feature maps given its gradients with respect to
// mean and std (the depth channel does not depend on the features). Deterministic: the samples are
// binned by the texel they start from (integer atomics for the counts, a fixed-order scan, a per-cell
// sort), and every feature-map texel gathers from its 4 neighbouring cells in a fixed order. No float
// atomics are used on any device.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "engine/ops/volume.h"
#include "engine/tensor.h"

namespace uniplane::ops {

struct BackprojectView {
  std::array<double, 9> K{};                 // row-major 3x3, last row 0 0 1, scaled to the feature map
  std::array<double, 16> world_to_camera{};  // row-major 4x4, OpenCV camera, bottom row 0 0 0 1
};

struct BackprojectOptions {
  double std_epsilon = 1e-6;  // ε of the std; must be > 0 (the backward divides by the std)
  // Where a view sees a voxel, {u_lo, v_lo, u_hi, v_hi} in feature-map pixel coordinates. Unset: the span
  // of the texel centres, [0, W-1] x [0, H-1] (PlanarRecon: grid_sample with align_corners=True, valid
  // where the normalised grid lies in [-1, 1]). A projection inside the box but outside that span is
  // sampled at its nearest point of the span, i.e. reads the border texels (grid_sample's
  // padding_mode="border"). The box must contain the span. image_frustum_box() gives the box of the
  // original image, which at a 1/16 map is about one map pixel wider and taller than the span.
  std::optional<std::array<double, 4>> valid_box;
};

// The validity box of the original image, [-0.5, image_width - 0.5] x [-0.5, image_height - 0.5] in
// image pixels (pixel centres at integers), in the frame of a width x height feature map whose K is the
// image's K scaled by width / image_width and height / image_height (PlanarRecon's division of fx, cx, fy,
// cy by the map's reduction factor). The image must be at least as large as the map.
std::array<double, 4> image_frustum_box(int width, int height, int image_width, int image_height);

struct BackprojectResult {
  Tensor mean, std, count, depth;
};

// features: (V, H, W, C) f32 channels-last, H, W >= 2; views.size() == V >= 1.
BackprojectResult backproject(vk::Recorder& rec, const FragmentGrid& grid, const VoxelLevel& level,
                              const Tensor& features, const std::vector<BackprojectView>& views,
                              const BackprojectOptions& options = {});

// grad_features (V, H, W, C) is overwritten with dL/dfeatures. The per-cell ordering that keeps it
// deterministic takes at most ops::max_entries_per_cell (cell_binning.h) samples in one feature-map
// cell on a device with a loop limit (361 on llvmpipe); the texels next to a fuller cell get NaN. V H W
// is at most ops::max_cells() there (refused). `forward`
// is the result of backproject() on the same inputs (and the same valid_box); grad_mean and grad_std are (N,
// C).
void backproject_backward(vk::Recorder& rec, const FragmentGrid& grid, const VoxelLevel& level,
                          const Tensor& features, const std::vector<BackprojectView>& views,
                          const BackprojectResult& forward, const Tensor& grad_mean, const Tensor& grad_std,
                          const Tensor& grad_features, const BackprojectOptions& options = {});

}  // namespace uniplane::ops
