// Planes of one fragment from the plane decoder's outputs (UniPlane §3.2, Mask2Former's instance
// inference): which queries are planes, which voxels each one owns, and each plane's (n, d), centre and
// score from the per-voxel plane predictions of the sparse U-Net (host/volume_net/sparse_unet.h).
//
// Per-voxel predictions, as this code reads them (PlanarRecon's conventions, research/planarrecon.md §4):
//   position x  the finest voxel's world position (the engine's z-up aligned world frame, metres; voxel
//               (i, j, k) of a fragment volume is at origin + (i, j, k)·voxel_size, no half-voxel shift).
//   normal   a  the normal of the voxel's plane, unnormalised (any length, any sign per voxel).
//   offset   o  the signed distance from the voxel to its plane along â = a/|a|, in units of
//               offset_scale_m (PlanarRecon's 0.12 m): the voxel's surface point is q = x + s·o·â, its
//               plane n = â, d = −â·q, so the voxel's own signed distance â·x + d is −s·o. Flipping a
//               voxel's normal flips its offset too; q does not depend on the sign.
//   centre   c  the vector from the voxel to its plane's centre, metres (PlanarRecon's target: instance
//               voxel centroid − voxel); x + c is the voxel's vote for the centre.
//
// Rules, in order:
//   1. A query is a candidate when plane_probability > plane_probability_threshold.
//   2. Claims: voxel j goes to the candidate with the highest mask logit among those with
//      sigmoid(logit) > mask_probability_threshold (ties: the lower query index). This runs BEFORE the
//      size test, and a voxel whose winner is later dropped stays unassigned (not handed to the runner-up).
//   3. A candidate is a plane when it owns at least min_voxels voxels.
//   4. Its (n, d): the robust fit below; its centre: the per-axis weighted median of x + c projected onto
//      the plane; its score: plane probability × mean sigmoid(logit) over its voxels.
//
// The robust fit (PlaneFitMethod::robust). Weights w = occupancy probability. Both kinds of per-voxel
// evidence enter one least-squares objective (host/planes/plane_fit.h): point-to-plane residuals of the
// surface points q (not of the raw voxel positions: occupied voxels form a band a few voxels thick around
// the surface, often one-sided, so their centroid is biased; the offsets say where the surface lies in
// the band) and the angles between n and the per-voxel normals (which pin n down even where the points
// are nearly collinear). Start: n0 = principal axis of Σ w â âᵀ (sign-free) oriented with the weighted
// majority of â, d0 = −weighted median of n0·q. Then IRLS with Tukey's biweight (redescending, so
// outliers from mask leaks or bad predictions get zero weight, where Huber would keep a bounded pull):
// scales σ_r, σ_θ = 1.4826·weighted median |r|, |θ| (floored), λ = σ_r² / σ_θ² whitens the two terms, so
// there is no weight to tune. PlaneFitMethod::pca_positions is the plain occupancy-weighted PCA of the
// voxel positions, kept as the baseline the tests compare against.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

#include "host/planes/plane_fit.h"

namespace uniplane::host {

// One fragment's decoder outputs and per-voxel heads as plain host arrays (row-major). N voxels, Nq
// queries, C embedding channels. Every value must be finite.
struct MaskPlaneInput {
  double voxel_size_m = 0.04;              // finest voxel edge (> 0)
  std::vector<Eigen::Vector3d> positions;  // N world positions (metres)
  std::vector<float> occupancy;            // N occupancy probabilities in [0, 1]
  std::vector<float> normal;               // N·3 unnormalised normals
  std::vector<float> offset;               // N offsets (units of offset_scale_m, see above)
  std::vector<float> center;               // N·3 voxel → plane-centre vectors (metres)
  std::vector<float> plane_probability;    // Nq probabilities in [0, 1] (the plane / no-plane head)
  std::vector<float> mask_logits;          // Nq·N, row q = query q's logits over the voxels
  int64_t embedding_channels = 0;          // C
  std::vector<float> embeddings;           // Nq·C output query embeddings
  std::vector<int> track_ids;              // Nq (or empty = all −1): −1 learned query, else a global id
};

enum class PlaneFitMethod { robust, pca_positions };

struct PlanesFromMasksOptions {
  double plane_probability_threshold = 0.5;  // a query is a candidate when its probability is above
  double mask_probability_threshold = 0.5;   // a voxel is in a mask when sigmoid(logit) is above
  int64_t min_voxels = 10;                   // >= 3; counted after claims (PlanarRecon exports > 10)
  double offset_scale_m = 0.12;              // s in q = x + s·o·â (PlanarRecon's distance scale)
  PlaneFitMethod method = PlaneFitMethod::robust;
  int irls_iterations = 10;                 // >= 0; stops early once n and d settle
  double tukey_c = 4.685;                   // biweight cut-off in robust σ (95% efficiency)
  double min_residual_scale_voxels = 0.05;  // floor of σ_r in voxel sizes (exact predictions)
  double min_angle_scale_deg = 0.25;        // floor of σ_θ
};

struct MaskPlane {
  int query = -1;                                     // row in the input
  int track_id = -1;                                  // the query's track id (−1 = learned query)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, n·x + d = 0
  double offset = 0;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // on the plane
  double plane_probability = 0;
  double mean_mask_probability = 0;              // over its voxels
  double score = 0;                              // plane_probability · mean_mask_probability
  std::vector<int64_t> voxels;                   // ascending voxel indices it owns
  std::vector<Eigen::Vector3d> voxel_positions;  // their positions (same order)
  std::vector<float> embedding;                  // C, the query's output embedding
  PlaneFitStats fit;          // the statistics of the final fit (the plane map merges these)
  int64_t inliers = 0;        // voxels with non-zero final point weight
  double residual_rms_m = 0;  // weighted RMS of n·q + d over the inliers
};

struct FragmentPlanes {
  std::vector<MaskPlane> planes;  // in query order
  std::vector<int> voxel_plane;   // N: index into planes, or −1
};

// Throws uniplane::Error naming the field (and index) for a size mismatch, a non-finite value, a
// probability outside [0, 1], a track id below −1 or a bad option. No voxels or no queries: no planes.
FragmentPlanes planes_from_masks(const MaskPlaneInput& input, const PlanesFromMasksOptions& options = {});

}  // namespace uniplane::host
