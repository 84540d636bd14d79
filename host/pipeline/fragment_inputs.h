// What the network sees of one fragment: its keyframe images, resized to the backbone's input size and
// normalised, their cameras, and the fragment's voxel grid; built from a real scene (host/io Scene and a
// host/fragments Fragment) or from rendered synthetic views (synth_fragment.h).
//
// Image statistics: ImageNet's mean and std, as PlanarRecon (and torchvision's MnasNet) normalise before
// the backbone. This file is the one place that holds them (image_statistics()).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <array>
#include <vector>

#include "engine/ops/tsdf_occupancy.h"
#include "engine/ops/volume.h"
#include "engine/tensor.h"
#include "host/fragments/fragments.h"
#include "host/io/scene.h"

namespace uniplane::pipeline {

// Per-channel RGB statistics of images scaled to [0, 1]: x = (rgb / 255 − mean) / std.
struct ImageStatistics {
  std::array<float, 3> mean;
  std::array<float, 3> std;
};
// ImageNet's (PlanarRecon's normalisation before the backbone).
ImageStatistics image_statistics();

struct FragmentInputs {
  // (V, H, W, 3) f32 channels-last RGB at the backbone's input size, normalised with image_statistics().
  Tensor images;
  // Per image: camera-to-world pose (OpenCV camera, metres), K scaled to the W x H images, width = W,
  // height = H.
  std::vector<host::CameraView> views;
  // The fragment's finest voxel grid (origin = voxel (0,0,0), no half-voxel offset; engine/ops/volume.h).
  ops::FragmentGrid grid;
  // Optional occupancy ground truth at every level's stride (e.g. 4, 2, 1), for a keep rule decided by
  // the truth (RunOptions::keep_by_truth in pipeline.h); empty when unknown (real scenes without depth
  // fusion).
  std::vector<ops::OccupancyLevel> occupancy;
  // (Nt, hidden) f32: the tracker's queries, the previous fragment's decoder output embeddings of the planes
  // it follows (TrackFormer); undefined for the first fragment or without tracking.
  Tensor track_queries;
};

// K of an image resized from (from_w, from_h) to (to_w, to_h): fx, cx scaled by to_w / from_w and fy, cy
// by to_h / from_h (PlanarRecon's ResizeImage: a plain scale, no half-pixel shift).
Eigen::Matrix3d resized_intrinsics(const Eigen::Matrix3d& K, int from_w, int from_h, int to_w, int to_h);

// Appends the H x W x 3 normalised floats of an 8-bit RGB image (CV_8UC3, RGB order) resized to width x
// height (cv::INTER_AREA when shrinking, bilinear when growing) to `out`.
void append_normalised(const cv::Mat& rgb, int width, int height, std::vector<float>& out);

// The fragment's keyframes read from `scene` (host/io/image_files.h checks), resized to width x height,
// normalised and uploaded; views from their poses and K. Throws Error naming the frame on a bad image.
FragmentInputs scene_fragment_inputs(vk::Context& ctx, const host::Scene& scene,
                                     const host::Fragment& fragment, int width, int height);

}  // namespace uniplane::pipeline
