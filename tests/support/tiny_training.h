// Run options shared by the tests that train or differentiate the tiny preset on a synthetic fragment.
#pragma once

#include <cstdint>

#include "host/pipeline/pipeline.h"

namespace uniplane::test {

// Training mode under small voxel caps, with the voxel sets kept by the fragment's true occupancy, so
// they do not depend on the parameters (finite differences and loss curves stay smooth).
inline pipeline::RunOptions teacher_forced_tiny_run(uint64_t seed = 5) {
  pipeline::RunOptions ro;
  ro.mode = pipeline::PipelineMode::train;
  ro.caps = {40, 96, 160};
  ro.seed = seed;
  ro.keep_by_truth = true;
  return ro;
}

}  // namespace uniplane::test
