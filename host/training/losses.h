// The training losses of one fragment, recorded on the tape (engine/nn/functional_losses.h: every term is a
// loss shader with its backward), from the pipeline's outputs and the fragment's targets
// (fragment_targets.h).
//
//   occupancy    per level l: BCE with logits of the level's occupancy logits against its GT occupancy,
//                pos_weight = occupancy_pos_factor · N_neg / N_pos (PlanarRecon's 1.5; 1 when a level has
//                no positive or no negative voxel); a level without voxels adds nothing.
//   plane params on the M finest voxels with a GT plane (rows gathered with nn::gather_rows),
//                means over the M voxels (and, for MSE, the components):
//                normal  1 − |cos(a, n)| of the raw prediction a and the GT unit normal n: sign-free, as
//                        planes_from_masks reads normals (any sign per voxel), and without the saddle a
//                        signed 1 − cos has at a = −n (a near-antiparallel start stalls there). The cosine
//                        ignores |a|. PlanarRecon classifies 7 normal anchors + a residual instead.
//                offset  MSE of o against σ · (−(n·x + d) / 0.12), σ = sign(a·n) of the current prediction
//                        (+1 at 0; detached, like the matching): the offset is measured along â, so it
//                        flips with â (PlanarRecon: L1 of sign·ln(|·| + 1)).
//                centre  MSE of c against centroid − x, metres (PlanarRecon: L1 + a cosine term).
//                The engine's loss shaders have no L1; MSE is the stated substitute for both.
//   set loss     per decoder prediction (deep supervision: every layer and the raw queries'), Mask2Former:
//                Hungarian matching on the host (matcher.h; cost class 2 · (−p) + 5 · BCE + 5 · dice on
//                match.num_samples sampled voxels, seed match.seed + prediction index, the matching held
//                fixed for the backward), then
//                class   softmax CE over all Nq queries, matched → class 0 (plane), others → 1 (no plane),
//                        class weights (1, no_object_weight) as torch's weighted mean;
//                mask    BCE with logits, mean over the M' matched (query, GT) pairs × all Nv voxels,
//                        target [gt plane of voxel = g] (= Mask2Former's Σ_masks mean / num_masks when every
//                        GT plane has a query; Mask2Former samples 12544 points, here every voxel counts);
//                dice    Mask2Former's dice (smooth 1) averaged over the M' pairs.
//   total = Σ_l occupancy · occ_l + normal · L_n + offset · L_o + centre · L_c
//           + Σ_p (class_weight · CE_p + mask_weight · BCE_p + dice_weight · dice_p).
#pragma once

#include <cstdint>
#include <vector>

#include "engine/nn/tape.h"
#include "engine/vk/recorder.h"
#include "host/decoder/plane_decoder.h"
#include "host/training/fragment_targets.h"
#include "host/training/matcher.h"

namespace uniplane::pipeline {
struct FragmentOutputs;
}

namespace uniplane::host::training {

struct LossOptions {
  float occupancy_weight = 1.0f;      // per level
  float occupancy_pos_factor = 1.5f;  // pos_weight = factor · N_neg / N_pos
  float normal_weight = 1.0f, offset_weight = 1.0f, center_weight = 1.0f;
  float class_weight = 2.0f, mask_weight = 5.0f, dice_weight = 5.0f;  // Mask2Former's
  float no_object_weight = 0.1f;
  MatchCostOptions match;  // the matcher's cost (2 / 5 / 5), sample count and base seed
};

// The network outputs the losses read (views of FragmentOutputs, or any tensors of these shapes).
struct LossInputs {
  std::vector<Tensor> occupancy_logits;                 // per level, (N_l) f32
  Tensor normal, offset, center;                        // (N, 3), (N, 1), (N, 3) f32 over the finest voxels
  std::vector<decoder::DecoderPrediction> predictions;  // class (Nq, 2), mask (Nq, N) logits; may be empty
};
LossInputs loss_inputs(const pipeline::FragmentOutputs& out);

// Every term's value (host floats, read after the recorder ran), unweighted, and the weighted total.
struct LossTerms {
  double total = 0;
  std::vector<double> occupancy;  // per level
  double normal = 0, offset = 0, center = 0;
  std::vector<double> class_ce, mask_bce, mask_dice;  // per prediction
};

struct FragmentLoss {
  Tensor total;                // one element, on the tape: tape->backward(rec, total)
  std::vector<Match> matches;  // per prediction
  // The one-element term tensors (undefined where a term is absent, e.g. no GT plane voxel).
  std::vector<Tensor> occupancy, class_ce, mask_bce, mask_dice;
  Tensor normal, offset, center;
  LossTerms read() const;  // downloads; the recorder must have been submitted and waited for
};

// Downloads the predictions' logits (their producer must have finished, as after run_fragment), matches
// on the host, uploads the targets and records every loss into rec (onto tape when not null). Throws
// uniplane::Error for shapes that disagree with the targets (voxel counts, levels) or bad options.
// `fixed_matches` (one per prediction) replaces the matcher, e.g. to hold the matching fixed in a gradient
// check, or for matchings made elsewhere (forced track queries).
FragmentLoss fragment_loss(vk::Context& ctx, vk::Recorder& rec, nn::Tape* tape, const LossInputs& in,
                           const FragmentTargets& targets, const LossOptions& options = {},
                           const std::vector<Match>* fixed_matches = nullptr);

}  // namespace uniplane::host::training
