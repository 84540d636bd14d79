// One optimisation step on one training sample: the fragment through the pipeline in train mode with a
// tape, its targets, every loss of losses.h, the backward (for a sample of two fragments, a tracking step:
// track_training.h's train_pair_step, the loss on the second fragment), then (only when the loss is finite)
// one AdamW update. The loss is read back before the update is recorded, so a non-finite loss leaves the
// parameters untouched instead of spreading NaN into them.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "engine/nn/optimizer.h"
#include "host/pipeline/pipeline_model.h"
#include "host/training/losses.h"
#include "host/training/synth_samples.h"
#include "host/training/train_config.h"

namespace uniplane::host::training {

struct StepResult {
  LossTerms terms;
  bool updated = false;       // false: the loss was not finite and no update was made
  int64_t voxels = 0;         // finest-level voxels
  int64_t keys = 0;           // decoder keys
  int gt_planes = 0;          // GT planes in the (second) fragment
  int64_t track_queries = 0;  // a pair's track queries (0 for a single fragment)
  double grad_norm = 0;       // global gradient norm before clipping
  double ms = 0;              // wall clock of the whole step, of which:
  double forward_ms = 0;      //   the pipeline's forward (backbone, levels, decoder; recording the tape)
  double backbone_ms = 0, decoder_ms = 0;  // of the forward
  double targets_ms = 0;                   //   the targets on the host
  double backward_ms = 0;                  //   matching, the losses and the whole backward
  double update_ms = 0;                    //   the optimizer step
  pipeline::StageTimings stages;           // the forward's stages (of the second fragment of a pair)
};

// Hooks for benchmarks and profilers (bench train-step); a step without them runs unchanged.
struct StepObserver {
  // After each stage's device work has completed: the forward's "backbone", "coarse_to_fine" and
  // "decoder", then "targets", "backward" (the recorder with the losses and the whole backward),
  // "update".
  std::function<void(const char* stage)> on_stage_end;
  // Single-fragment steps: while the losses and the backward are recorded into the step's one recorder,
  // the number of dispatches recorded into it so far at the start of "losses", of "loss backward", and
  // of the backward of each forward stage ("decoder backward", "coarse_to_fine backward", "backbone
  // backward"); that recorder's dispatch total comes with "end".
  std::function<void(const std::string& span, uint32_t recorded)> on_recorded;
};

// The per-step seeds (caps' random keep, decoder keys, matcher samples) derive from (config.seed, step).
StepResult train_step(vk::Context& ctx, pipeline::PipelineModel& model, nn::Optimizer& optimizer,
                      const TrainConfig& config, const FragmentSample& sample, int64_t step, double lr,
                      const StepObserver* observer = nullptr);

}  // namespace uniplane::host::training
