// Synthetic decoder outputs for the plane-extraction and plane-map tests: the occupied voxels of a few
// known rectangular planes on a voxel grid (a band a few voxels thick and one-sided, as a TSDF gives),
// per-voxel predictions with noise and a fraction of outliers, and one query per plane whose mask is its
// own voxels.
#pragma once

#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

#include "host/planes/planes_from_masks.h"

namespace uniplane::test {

struct SyntheticPlane {
  Eigen::Vector3d normal;             // unit
  double offset = 0;                  // n·x + d = 0
  Eigen::Vector3d centre;             // patch centre (on the plane)
  Eigen::Vector3d u_axis;             // in-plane axis (orthogonalised against the normal)
  double half_u = 0.5, half_v = 0.5;  // patch half extents (m)
};

struct SyntheticMaskOptions {
  double voxel_size_m = 0.04;
  Eigen::Vector3d grid_origin_m = Eigen::Vector3d::Zero();
  double band_below_voxels = 0.5;  // voxels with −below·v <= n·x + d < above·v are occupied
  double band_above_voxels = 2.5;
  double outlier_fraction = 0.15;  // voxels whose normal, offset and centre predictions are random
  double normal_noise = 0.03;      // per component of the unit normal
  double offset_noise_m = 0.005;   // of the surface point along the normal
  double centre_noise_m = 0.03;
  double flip_fraction = 0.3;     // voxels predicting (−a, −o): the same plane
  double clutter_fraction = 0.0;  // extra off-plane voxels put in each plane's mask (mask leaks)
  int64_t embedding_channels = 4;
  uint64_t seed = 1;
};

struct SyntheticMaskFragment {
  host::MaskPlaneInput input;
  std::vector<int> voxel_label;            // GT plane per voxel, −1 for clutter
  std::vector<Eigen::Vector3d> centroids;  // per plane: its voxels' centroid projected onto it
};

// Query k is plane k: probability 0.9, logit +4 (± noise) on its voxels, −4 elsewhere.
SyntheticMaskFragment make_synthetic_mask_fragment(const std::vector<SyntheticPlane>& planes,
                                                   const SyntheticMaskOptions& options);

// Appends one query (its logits over the current voxels, its embedding and track id).
void add_query(host::MaskPlaneInput& input, float plane_probability, const std::vector<float>& logits,
               const std::vector<float>& embedding, int track_id = -1);

// Angle between two normals in degrees (sign-sensitive: n and −n are 180° apart).
double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace uniplane::test
