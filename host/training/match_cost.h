// The Mask2Former matching cost between the Nq plane predictions of one fragment and its Ngt ground-truth
// planes, on host arrays (the matcher runs on the host, as Mask2Former's runs on the CPU).
//
//   cost(q, g) = class_weight · (−p_q) + mask_weight · bce(q, g) + dice_weight · dice(q, g)
//
// p_q = softmax(class_logits[q])[0], the probability of "plane" (class index 0 = plane, 1 = no plane, the
// no-object class last as in Mask2Former). On a sample S of the fragment's finest voxels, with x = the
// query's mask logit and t = [gt_plane == g]:
//   bce(q, g)  = (1/|S|) Σ_S [t · softplus(−x) + (1 − t) · softplus(x)]   (sigmoid BCE with logits)
//   dice(q, g) = 1 − (2 Σ_S σ(x) t + 1) / (Σ_S σ(x) + Σ_S t + 1)
// Mask2Former draws 12544 uniform points per image shared by all pairs; here S is a seeded uniform sample
// of voxels without replacement (all voxels when num_samples >= Nv), the same for predictions and GT. The
// training loop passes a fresh seed per (step, fragment, decoder layer), as Mask2Former draws fresh points.
// Computed in double, one pass over S per query: O(Nq · |S| + Nq · Ngt).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace uniplane::host::training {

struct MatchCostOptions {
  double class_weight = 2.0;
  double mask_weight = 5.0;  // sigmoid BCE
  double dice_weight = 5.0;
  int num_samples = 12544;  // voxels sampled (>= 1); every voxel when >= Nv
  uint64_t seed = 0;
};

// One fragment's predictions and ground truth (views; the caller owns the arrays).
struct MatchInputs {
  int num_queries = 0;                  // Nq
  int num_voxels = 0;                   // Nv, the fragment's finest voxels
  int num_gt = 0;                       // Ngt, GT plane ids 0 .. Ngt−1
  std::span<const float> class_logits;  // Nq x 2 row-major: (plane, no plane)
  std::span<const float> mask_logits;   // Nq x Nv row-major
  std::span<const int32_t> gt_plane;    // Nv: GT plane id of each voxel, −1 = none
};

// count distinct voxel indices of 0 .. num_voxels−1, uniform without replacement, sorted increasing; all
// voxels when count >= num_voxels. Deterministic in (num_voxels, count, seed) on every platform.
std::vector<int32_t> sample_voxels(int num_voxels, int count, uint64_t seed);

// The Nq x Ngt cost matrix (row-major) on the voxels sample_voxels(Nv, num_samples, seed) picks. Throws
// uniplane::Error for inconsistent sizes, a GT id outside −1 .. Ngt−1, non-finite logits, no voxels (while
// Nq, Ngt > 0), or bad options.
std::vector<double> match_cost(const MatchInputs& in, const MatchCostOptions& options = {});

// The same on a given voxel sample (indices in 0 .. Nv−1, repeats allowed; non-empty).
std::vector<double> match_cost_on_samples(const MatchInputs& in, std::span<const int32_t> samples,
                                          const MatchCostOptions& options = {});

}  // namespace uniplane::host::training
