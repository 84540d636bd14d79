// `uniplane train`: the training loop over synthetic fragments (synth_samples.h, made ahead on a
// background thread by sample_loader.h), one AdamW step per sample (train_step.h), with
//   a progress line every log_every steps (step, losses, s/step, data wait, ETA),
//   RUN/loss.csv and RUN/loss.png (the loss curves), rewritten at every log line,
//   RUN/checkpoints/step_<n>.safetensors every checkpoint_every steps and at the end (parameters, buffers,
//   AdamW moments and step count: engine/nn/checkpoint.h),
//   validation every validate_every steps and at the end through the inference path (validation.h) on
//   the data spec's validation scenes (written once into RUN/val_scenes by the synth writer), logged to
//   RUN/val.csv and RUN/val.png,
//   RUN/model.safetensors at the end: the weights alone, with the network config, the training config,
//   the data spec and the command in the metadata, which `uniplane detect` builds the model from.
// --resume continues from the newest checkpoint: parameters, moments, step count, the curves up to that
// step, and the samples and seeds of every later step are those the uninterrupted run would have used,
// so the resumed run computes the same numbers.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>

#include "engine/vk/context.h"
#include "host/training/train_config.h"

namespace uniplane::host::training {

struct TrainRunOptions {
  std::string out;              // the run folder
  bool resume = false;          // continue RUN from its newest checkpoint (its own train_config.json)
  std::string init;             // a new run starts from these weights (a later stage), not random ones
  bool init_matching = false;   // load only init's tensors of matching name and shape (a changed model)
  vk::ContextOptions device;    // the training device (the sample thread opens the same device)
  std::string command;          // the command line, recorded in the model's metadata
  double max_minutes = 0;       // > 0: checkpoint and stop after this long (resume later)
  int64_t stop_after_step = 0;  // > 0: checkpoint and stop after this many steps in total
  std::ostream* log = nullptr;  // progress lines; nullptr: std::cout
};

struct TrainSummary {
  int64_t first_step = 0, last_step = 0;  // steps run: [first_step, last_step)
  bool finished = false;                  // reached config.steps (model.safetensors written)
  double seconds = 0, data_wait_ms = 0;
  std::string checkpoint;  // the newest checkpoint written
};

TrainSummary train(const TrainConfig& config, const DataSpec& data, const TrainRunOptions& options);

// The synthetic samples' options of a run: the network's fragments, image size and occupancy strides,
// the run's augmentation, the data spec's frames and photos.
SynthSampleOptions synth_sample_options(const TrainConfig& config, const DataSpec& data);

// The newest RUN/checkpoints/step_<n>.safetensors, or "" when there is none.
std::string newest_checkpoint(const std::string& run_dir);

}  // namespace uniplane::host::training
