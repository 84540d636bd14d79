// The fragment pipeline: posed video in, per-voxel plane predictions of each fragment out. pipeline.cpp
// reads top to bottom as the data flow, one call per stage:
//
//   scene folder ─ host::read_scene ─> Scene ─ host::plan_fragments ─> keyframes, fragments   (plan_scene)
//   per fragment:
//     keyframes ─ read, resize to the backbone's size, normalise ─> FragmentInputs  (fragment_inputs.h)
//     images ─ MnasFpn ─> feature maps at 1/16, 1/8, 1/4                          (backbone_level_images)
//     per level, coarsest first (volume_net::run_coarse_to_fine):
//       voxels ─ back-project the level's maps ─> [parent | mean | std | count | depth]
//              ─ sparse U-Net + occupancy head ─> keep rule (+ caps in training) ─> children
//     finest level ─ plane heads (normal, offset, centre) and embedding ξ
//     occupied finest voxels (keys) + learned and track queries ─ plane decoder ─> class and mask logits
//                                                                                  ─> FragmentOutputs
//
// With a tape (train mode) every stage records its backward, so a loss of the outputs reaches every
// parameter: backbone, U-Net levels, heads, embedding, decoder (through the back-projection, the level
// inputs, the features the children inherit and the decoder's keys).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "engine/nn/tape.h"
#include "host/decoder/plane_decoder.h"
#include "host/fragments/fragments.h"
#include "host/io/scene_reader.h"
#include "host/pipeline/fragment_inputs.h"
#include "host/pipeline/pipeline_model.h"
#include "host/volume_net/coarse_to_fine.h"

namespace uniplane::pipeline {

// A scene read by whichever reader its layout needs, and its keyframes and fragments.
struct ScenePlan {
  host::Scene scene;
  host::FragmentPlan plan;
};
ScenePlan plan_scene(const std::string& dir, const host::SceneReadOptions& read = {},
                     const host::FragmentConfig& fragments = {});

enum class PipelineMode {
  // Batch norms on batch statistics; the kept voxels per level capped (RunOptions::caps, default
  // PlanarRecon's volume_net::training_caps()) by a seeded random subset. PlanarRecon / NeuralRecon keep by
  // the predicted logits in training as well; keep_by_truth swaps in the occupancy ground truth.
  train,
  // Folded batch norms, no caps, no backward (a tape is refused).
  eval,
};

// Wall-clock ms per stage of one run_fragment (each stage submitted and waited for on its own, so the
// figures add up; set RunOptions::timings to get them).
struct StageTimings {
  double backbone_ms = 0;
  std::vector<double> level_input_ms;                 // per level: split, back-projection, level input
  std::vector<volume_net::LevelNetworkStage> levels;  // per level: maps, U-Net, heads (+ FLOPs)
  double decoder_ms = 0;                              // key selection and the plane decoder
  double total_ms = 0;                                // backbone + coarse to fine + decoder
};

struct RunOptions {
  PipelineMode mode = PipelineMode::eval;
  std::vector<int64_t> caps;  // train only: kept voxels per level; empty = volume_net::training_caps()
  uint64_t seed = 0;          // train only: the random keep under the caps
  // Keep by FragmentInputs::occupancy (+1 occupied / −1 not, with the view-count rule) instead of the
  // predicted logits: the voxel sets no longer depend on the parameters (gradient checks, teacher-forced
  // training, the bench's --oracle). Needs the occupancy at every level's stride.
  bool keep_by_truth = false;
  // >= 0: the decoder's keys are the finest voxels with occupancy probability >= this instead of the
  // config's key_threshold (training: keys from the first step on, before the occupancy head has learned).
  double key_threshold = -1;
  StageTimings* timings = nullptr;  // filled when set
  bool count_flops = false;         // with timings: the U-Net and head FLOPs per level (downloads maps)
  // Called when a stage's work has finished on the device: "backbone", "coarse_to_fine", "decoder"
  // (profiling: per-stage dispatches and peak memory).
  std::function<void(const char* stage)> on_stage_end;
};

struct FragmentOutputs {
  // Every level, coarsest first: its voxels, back-projection, network input, features and occupancy
  // logits in the level's voxel order, the rule's count and the kept selection
  // (volume_net::CoarseToFineLevel).
  std::vector<volume_net::CoarseToFineLevel> levels;
  // The finest level, in the order of levels.back().voxels (N voxels; N may be 0):
  Tensor coords;     // (N, 4) i32 finest-resolution voxel coordinates (x, y, z, 0)
  Tensor features;   // (N, c4) f32 U-Net output
  Tensor occupancy;  // (N) f32 occupancy logits
  Tensor normal;     // (N, 3) f32 plane normal, unnormalised
  Tensor offset;     // (N, 1) f32 plane offset
  Tensor center;     // (N, 3) f32 offset from the voxel to its plane's centre
  Tensor embedding;  // (N, C_ξ) f32 voxel embedding ξ (the plane decoder's keys)
  Tensor positions;  // (N, 3) f32 the finest voxels' positions in metres: grid origin + coords · voxel size
  // The decoder's keys: rows of the finest level with occupancy probability >= the decoder's key
  // threshold, capped (host/decoder/key_selection.h); empty when no voxel qualifies.
  std::vector<int32_t> key_rows;
  // The plane decoder's predictions over the N finest voxels (deep supervision: one per layer, plus the
  // raw queries') and its output query embeddings; no predictions when key_rows is empty.
  decoder::DecoderOutputs decoder;
};

// The backbone's three maps of in.images turned into the coarse-to-fine pass's level images (coarsest
// first, K of each view scaled to the map). Records into rec; in train mode with a tape, records the
// backbone's backward.
std::vector<volume_net::LevelImages> backbone_level_images(vk::Recorder& rec, const PipelineModel& model,
                                                           const FragmentInputs& in, nn::Tape* tape);
// The same from ready-made maps (coarse 1/16, mid 1/8, fine 1/4; e.g. random maps in a bench).
std::vector<volume_net::LevelImages> level_images(const FragmentInputs& in, const Tensor& coarse,
                                                  const Tensor& mid, const Tensor& fine);

// Coarse to fine with the model's sparse U-Net and heads on the given level images (submits and waits).
FragmentOutputs run_volume(vk::Context& ctx, const PipelineModel& model, const FragmentInputs& in,
                           const std::vector<volume_net::LevelImages>& images, const RunOptions& options,
                           nn::Tape* tape = nullptr);

// The plane decoder on the finest level of `out` (fills positions, key_rows and decoder; submits and
// waits). Keys are drawn with `seed` (probability >= key_threshold when that is >= 0, else the config's);
// in.track_queries join the learned queries.
void run_decoder(vk::Context& ctx, const PipelineModel& model, const FragmentInputs& in, uint64_t seed,
                 FragmentOutputs& out, nn::Tape* tape = nullptr, double key_threshold = -1);

// The whole fragment: sets the model's mode (train / eval), runs the backbone, the coarse-to-fine volume
// and the plane decoder, and returns the finest level's predictions. With a tape (train mode only; the tape
// should track model.arena()), the backward of every stage is recorded; call tape->backward on a loss of the
// outputs. Throws Error on inputs that do not fit the model (image size, views, grid).
FragmentOutputs run_fragment(vk::Context& ctx, PipelineModel& model, const FragmentInputs& in,
                             const RunOptions& options = {}, nn::Tape* tape = nullptr);

}  // namespace uniplane::pipeline
