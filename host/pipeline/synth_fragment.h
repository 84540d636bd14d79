// One fragment of a generated room (host/synth), rendered on the GPU: the pipeline's inputs for benches
// and tests, with the occupancy ground truth fused from the rendered depth (so a keep rule can use it).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "host/pipeline/fragment_inputs.h"
#include "host/synth/gpu_renderer.h"

namespace uniplane::pipeline {

struct SynthFragmentOptions {
  uint64_t scene_seed = 3;  // the room (host::synth::generate_scene) and its camera path
  int views = 9;
  int frame_step = 10;            // frames of the 30 fps camera path between views
  int width = 320, height = 240;  // the rendered (= backbone input) size
  // The fragment volume (host::FragmentConfig): voxels per axis and finest voxel edge; placed over the
  // views' frustum union as PlanarRecon places it.
  std::array<int, 3> volume_voxels{96, 96, 96};
  double voxel_size_m = 0.04;
  // Strides of the occupancy ground truth; empty: none is fused.
  std::vector<int> occupancy_strides{4, 2, 1};

  // The `tiny` pipeline preset's fragment (tests): 3 views at 64x48, a 24³ volume at 16 cm.
  static SynthFragmentOptions tiny() {
    SynthFragmentOptions o;
    o.views = 3;
    o.width = 64;
    o.height = 48;
    o.volume_voxels = {24, 24, 24};
    o.voxel_size_m = 0.16;
    return o;
  }
};

struct SynthFragment {
  FragmentInputs inputs;
  std::vector<host::synth::RenderedFrame> frames;  // RGB, depth and plane ids per view
};

SynthFragment synth_fragment(vk::Context& ctx, const SynthFragmentOptions& options = {});

}  // namespace uniplane::pipeline
