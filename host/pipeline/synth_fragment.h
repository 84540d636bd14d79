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
  int frame_step = 10;  // frames of the 30 fps camera path between views
  // Views at path frames start_frame + v·frame_step of a camera path of path_frames frames (0: start_frame
  // + views·frame_step). The path depends on its length (host::synth::camera_path), so fragments of one
  // path must share path_frames: consecutive_fragments() sets both.
  int start_frame = 0;
  int path_frames = 0;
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

// Throws Error for fewer than one view or frame step, a negative start frame, images under 16x16, or a
// path_frames that ends before the last view.
SynthFragment synth_fragment(vk::Context& ctx, const SynthFragmentOptions& options = {});

// The occupancy ground truth of rendered views (depth in metres along the camera z, 0 = no hit, one map
// per view at the view's size): depth beyond max_depth_m dropped, TSDF-fused at every stride into grid.
std::vector<ops::OccupancyLevel> fuse_rendered_truth(vk::Context& ctx,
                                                     const std::vector<host::CameraView>& views,
                                                     std::vector<std::vector<float>> depths,
                                                     const ops::FragmentGrid& grid,
                                                     const std::vector<int>& strides, double max_depth_m);

// `count` fragments one after the other along one camera path (tracking pairs): fragment k starts at
// first.start_frame + k·views·frame_step, every one on the path of first.start_frame + count·views·
// frame_step frames (first.path_frames ignored). Throws Error for count < 1.
std::vector<SynthFragmentOptions> consecutive_fragments(const SynthFragmentOptions& first, int count);

}  // namespace uniplane::pipeline
