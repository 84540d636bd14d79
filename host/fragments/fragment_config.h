// Every parameter of keyframe selection and fragment volume placement, with PlanarRecon's values as
// defaults (tools/generate_gt.py and datasets/transforms.py; research/planarrecon.md §1). Loaded from and
// saved to JSON under the same field names.
#pragma once

#include <nlohmann/json_fwd.hpp>

#include <array>
#include <string>

namespace uniplane::host {

struct FragmentConfig {
  // A frame becomes a keyframe when the angle between its optical axis and the last keyframe's exceeds
  // this (degrees)...
  double keyframe_min_angle_deg = 15.0;
  // ...or its camera centre is farther than this from the last keyframe's (metres).
  double keyframe_min_distance_m = 0.10;
  // Keyframes per fragment (PlanarRecon --window_size / N_VIEWS). Fragments do not overlap.
  int views_per_fragment = 9;
  // PlanarRecon drops a trailing group of fewer than views_per_fragment keyframes. true keeps it as a
  // last, partial fragment (for inference, so that the end of a video is reconstructed too).
  bool keep_partial_tail = false;
  // PlanarRecon quirk: after a fragment is complete, the very next frame becomes the first keyframe of
  // the next fragment without the angle/distance test. false applies the test to it as to any frame.
  bool first_frame_after_fragment_is_keyframe = true;
  // Fragment volume: voxels per axis (x, y, z) and voxel edge (metres): 96³ at 0.04 m = a 3.84 m cube.
  std::array<int, 3> volume_voxels = {96, 96, 96};
  double voxel_size_m = 0.04;
  // The view frustums are cut at this depth (metres) when their union is taken.
  double frustum_depth_m = 3.0;
  // World height (metres) of the volume's reference z before snapping: the volume starts at
  // floor(volume_floor_z_m / voxel / snap) * snap voxels, just below a ScanNet floor at z = 0.
  double volume_floor_z_m = -0.2;
  // Volume origins are snapped to multiples of this many voxels (2^levels of the coarse-to-fine network,
  // so every level's grid lines up): x, y rounded (half to even), z floored.
  int snap_voxels = 8;
  // World position (metres) of the grid that origins are snapped on. PlanarRecon's test-time transform
  // resets it to (0, 0, 0).
  std::array<double, 3> grid_origin_m = {0.0, 0.0, 0.0};
};

// Throws Error naming the field when a value is out of range (angles and lengths > 0, counts >= 1,
// volume dimensions multiples of snap_voxels, all finite).
void validate(const FragmentConfig& config);

void to_json(nlohmann::json& j, const FragmentConfig& config);
// Missing fields keep their defaults; an unknown field or a wrong type throws Error naming it.
void from_json(const nlohmann::json& j, FragmentConfig& config);

// JSON files (the written file has every field). Both validate; errors name the file.
FragmentConfig load_fragment_config(const std::string& path);
void save_fragment_config(const std::string& path, const FragmentConfig& config);

}  // namespace uniplane::host
