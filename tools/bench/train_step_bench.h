// `uniplane bench train-step --config small`: whole training steps of one synthetic fragment through the
// training path (host/training/train_step.h: forward, targets, losses, backward, AdamW), timed by stage.
//
// Two passes on the same sample and the same initial weights:
//   1. `steps` timed steps after `warmup` untimed ones (pipeline creation) on a device without the profiler:
//      the median wall time of each stage (backbone; per U-Net level its input (split, back-projection),
//      kernel maps, U-Net and heads; decoder; targets; losses + backward; optimizer) and of the step;
//   2. one step on a second device with the GPU profiler on: each stage's device time, dispatches and
//      FLOPs, with the backward split per forward stage by the tape's marks, and the per-op table.
// The share of idle device time is 1 − (pass 2's device time) / (pass 1's median step time). The profiler
// serialises dispatches, so pass 2's times are an upper bound of the device's share of pass 1's.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>

#include "engine/vk/context.h"

namespace uniplane::bench {

struct TrainStepBenchOptions {
  std::string config = "small";   // a training preset (cpu, small, tiny) or a train config JSON
  int warmup = 1;                 // untimed steps first (pipeline creation, first allocations)
  int steps = 3;                  // timed steps (median)
  bool profile = true;            // pass 2
  uint64_t seed = 1;              // weights and the sample's draws
  uint64_t scene_seed = 1000000;  // a training-range generator seed
  int top_ops = 15;               // rows of the per-op table (0: none)
};

struct TrainStepBenchResult {
  double step_ms = 0;       // median wall time of a step (pass 1)
  double device_ms = 0;     // summed device time of the profiled step (pass 2; 0 without it)
  uint64_t dispatches = 0;  // of the profiled step
  double idle_share = 0;    // 1 − device_ms / the profiled step's wall ms (pass 2 only)
  int64_t voxels = 0, keys = 0;
};

// `device` is the device both passes open (profiling is switched on for pass 2 only).
TrainStepBenchResult run_train_step_bench(const vk::ContextOptions& device,
                                          const TrainStepBenchOptions& options, std::ostream& out);

}  // namespace uniplane::bench
