// Training checkpoints as safetensors (safetensors.h): every parameter and every buffer (batch norm's
// running statistics; num_batches_tracked as an F32 scalar, exact to 2^24) under its dotted name, each
// optimizer state tensor per parameter as "optimizer.<state>.<parameter>", and __metadata__ with
//   "format": "uniplane-checkpoint", "step": the training step, "optimizer": its kind ("adamw", "sgd"),
//   "optimizer_step": the optimizer's step count, "config": the run's JSON config (a string).
// Restoring parameters, moments and step counts exactly makes a resumed run continue bit for bit.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/nn/optimizer.h"
#include "engine/nn/parameter.h"

namespace uniplane::nn {

struct CheckpointInfo {
  int64_t step = 0;
  nlohmann::json config;
};

// Downloads the parameters (and the optimizer's state, if given) and saves them atomically.
void save_checkpoint(const std::string& path, const ParameterArena& arena, const Optimizer* optimizer,
                     const CheckpointInfo& info);

// The metadata alone (step and config, e.g. to build the model before loading into it). Throws Error
// naming the file when it is not a UniPlane checkpoint or its config is not JSON.
CheckpointInfo read_checkpoint_info(const std::string& path);

// Loads into the materialised arena (and optimizer), then touch()es it. Every parameter and buffer must be
// present with its shape and a dtype that converts to F32 (safetensors_values.h: F32, F16, BF16, F64;
// buffers also integers held exactly, e.g. PyTorch's I64 num_batches_tracked); with an optimizer, the kind
// and every state tensor must match too.
// Throws Error naming the file, the tensor and the rule; nothing is uploaded unless the whole file checks
// out.
CheckpointInfo load_checkpoint(const std::string& path, ParameterArena& arena, Optimizer* optimizer);

// For starting a changed model from an older one (a training stage that widens a layer): loads every
// parameter and buffer the file holds under the same name and shape, and keeps the arena's current values
// for the rest, which `kept` lists with the reason. Throws Error naming the file when it is not a
// checkpoint or when nothing at all matches.
struct MatchingLoad {
  CheckpointInfo info;
  size_t loaded = 0;
  std::vector<std::string> kept;  // "name (absent)" or "name (file shape [..], model shape [..])"
};
MatchingLoad load_matching_checkpoint(const std::string& path, ParameterArena& arena);

}  // namespace uniplane::nn
