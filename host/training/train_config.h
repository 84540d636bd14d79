// What `uniplane train` runs: the network, the schedule and the losses (TrainConfig, --config) and the
// data it trains and validates on (DataSpec, --data). Both are JSON objects whose fields all have defaults;
// an unknown field or a wrong type is an Error naming the file and the field. The run folder keeps both
// (RUN/train_config.json), which is what --resume reads.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "host/pipeline/pipeline_model.h"
#include "host/training/losses.h"
#include "host/training/synth_samples.h"

namespace uniplane::host::training {

struct TrainConfig {
  pipeline::PipelineConfig model = pipeline::PipelineConfig::preset("cpu");
  std::string model_name = "cpu";  // the preset name, or "custom" for an inline config
  int64_t steps = 900;
  double lr = 1e-3;                 // AdamW, PlanarRecon's rate
  int64_t warmup_steps = 50;        // linear from 0
  double final_lr_fraction = 0.05;  // cosine decay to lr · this at the last step
  double weight_decay = 1e-4;
  double clip_norm = 5.0;     // global gradient norm (PlanarRecon clips at 5)
  std::vector<int64_t> caps;  // kept voxels per level in training; empty: no cap beyond the GT's
  // Keep voxels by the occupancy ground truth (teacher forcing) instead of the predicted logits.
  bool keep_by_truth = true;
  // Decoder keys in training: finest voxels with occupancy probability >= this (the inference threshold
  // is the model's key_threshold); low, so the decoder trains before the occupancy head is sure.
  double train_key_threshold = 0.05;
  double pair_fraction = 0.0;  // share of steps that train tracking on a fragment pair
  int64_t log_every = 10, checkpoint_every = 100, validate_every = 400;
  AugmentOptions augment;
  LossOptions loss;
  FragmentTargetOptions targets;
  uint64_t seed = 0;

  nlohmann::json to_json() const;
  static TrainConfig from_json(const nlohmann::json& j, const std::string& source);
  // A preset ("cpu", "tiny": the model preset with its schedule) or a JSON file.
  static TrainConfig load(const std::string& name_or_path);
  void validate(const std::string& source) const;
};

// A real RGB-D scene to train on: its folder (any reader's layout, with depth) and its plane ground truth
// (a `uniplane gt` output folder: planes.json, planes_mesh.ply and run.json naming their frame).
struct RealScene {
  std::string scene, gt;
};

struct DataSpec {
  // Synthetic training scenes: seeds train_seed .. train_seed + train_scenes − 1 (generator seeds), each a
  // scene_frames camera path cut into fragments as inference cuts videos.
  uint64_t train_seed = 1000000;
  int64_t train_scenes = 1000000;
  int scene_frames = 240;
  // Validation scenes: the scenes `uniplane synth --seed val_seed --scenes val_scenes --frames val_frames
  // --width val_width --height val_height` writes (never trained on: their seeds must lie outside the
  // training range), reconstructed through the inference path and scored against their exact planes.
  uint64_t val_seed = 900000;
  int val_scenes = 5;
  int val_frames = 120;
  int val_width = 320, val_height = 240;
  bool photos = true;  // photograph textures when Debian's photo packages are installed
  // Real scenes, drawn for real_fraction of the steps (one trainable fragment each, chosen by the step's
  // seed; no augmentation); the rest are synthetic. Real scenes are never validation scenes here.
  std::vector<RealScene> real;
  double real_fraction = 0;

  std::vector<uint64_t> val_scene_seeds() const;
  nlohmann::json to_json() const;
  static DataSpec from_json(const nlohmann::json& j, const std::string& source);
  // "synth" (the defaults) or a JSON file.
  static DataSpec load(const std::string& name_or_path);
  void validate(const std::string& source) const;  // includes the train / val seed split
};

// What RUN/train_config.json holds: {"train": TrainConfig, "data": DataSpec, "command", "init"}.
struct RunConfig {
  TrainConfig train;
  DataSpec data;
  std::string command, init;
};
// Reads RUN/train_config.json; Error naming the file when it is missing, not JSON or not a run's.
RunConfig read_run_config(const std::string& run_dir);

// The learning rate at a 0-based step: linear warm-up, then cosine decay to final_lr_fraction · lr.
double learning_rate(const TrainConfig& c, int64_t step);

}  // namespace uniplane::host::training
