// Training samples rendered from the procedural generator (host/synth), cut the way inference cuts a
// video: a scene's camera path, keyframes and fragment volumes by host::plan_fragments with the model's
// FragmentConfig, so a training fragment has the views, spacing and volume placement `uniplane detect`
// gives a recorded video. Only the chosen fragments' keyframes are rendered.
//
// Augmentation (one rigid transform per sample, applied to the poses, the volume placement, the
// occupancy ground truth and the plane targets alike; the rendered pixels do not change): a rotation
// about the up axis (z) and a horizontal translation, so the room's walls meet the voxel grid at any
// angle and offset; then a colour jitter of brightness, contrast and saturation shared by the sample's
// views (a camera's response drifts slowly). No vertical shift: the volume's floor reference
// (FragmentConfig::volume_floor_z_m) assumes the floor at z = 0, as the readers' alignment puts it.
//
// Everything is a pure function of (scene seed, sample seed, options), so a resumed run sees the same
// samples. Host arrays only (FragmentSample); upload_fragment puts one on a device, so samples can be made
// on another thread with its own vk::Context (sample_loader.h).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/ops/tsdf_occupancy.h"
#include "engine/ops/volume.h"
#include "host/fragments/fragment_config.h"
#include "host/pipeline/fragment_inputs.h"
#include "host/synth/gpu_renderer.h"
#include "host/synth/scene_generator.h"
#include "host/synth/synth_scene.h"
#include "host/training/mesh_targets.h"
#include "host/training/scene_samples.h"

namespace uniplane::host::training {

struct AugmentOptions {
  double max_yaw_deg = 180;  // rotation about z, uniform in [−max, max]
  double max_shift_m = 1.0;  // x and y translation, each uniform in [−max, max]
  double brightness = 0.2;   // colour gain uniform in [1 − b, 1 + b]
  double contrast = 0.2;     // about the image mean, factor in [1 − c, 1 + c]
  double saturation = 0.2;   // towards / away from grey, factor in [1 − s, 1 + s]
  bool enabled = true;       // false: identity transform, no jitter
};

struct SynthSampleOptions {
  FragmentConfig fragments;      // keyframes and volumes (the model's)
  int width = 128, height = 96;  // rendered size = the backbone's input size
  int scene_frames = 240;        // camera path (30 fps) the fragments are cut from
  synth::SceneOptions scene;     // photographs for textures, plane counts
  synth::RenderSettings render;  // as `uniplane synth` renders by default
  std::vector<int> occupancy_strides{4, 2, 1};
  double max_truth_depth_m = 3.0;  // depth beyond is dropped before fusing (PlanarRecon)
  AugmentOptions augment;
};

// One fragment on the host: the normalised images (V·H·W·3, as FragmentInputs::images), the views in the
// augmented frame, the placed grid and the occupancy ground truth at every stride.
struct HostFragment {
  int fragment_index = 0;  // in the scene's fragment plan
  std::vector<float> pixels;
  std::vector<CameraView> views;
  ops::FragmentGrid grid;
  std::vector<ops::OccupancyLevel> occupancy;
};

struct FragmentSample {
  uint64_t scene_seed = 0, sample_seed = 0;
  // The ground truth the targets come from: a real scene's plane mesh (mesh_targets.h) when set, else the
  // generator's scene.
  std::shared_ptr<const PlaneMeshGT> mesh_gt;
  std::string real_scene;                                 // the real scene's folder, for messages
  synth::SynthScene scene;                                // in the augmented frame (for fragment_targets)
  Eigen::Matrix4d augment = Eigen::Matrix4d::Identity();  // augmented-from-generator rigid transform
  std::vector<HostFragment> fragments;                    // `count` consecutive fragments of the plan
};

// The scene of scene_seed, `count` (>= 1) consecutive fragments drawn with sample_seed, or as many as its
// camera path gives when that is fewer but at least min_count (a tracking pair falls back to one
// fragment on a short path). Throws Error naming the scene seed when the path gives fewer than min_count
// (default: count).
FragmentSample make_synth_sample(vk::Context& ctx, const SynthSampleOptions& options, uint64_t scene_seed,
                                 uint64_t sample_seed, int count = 1, int min_count = 0);

// One trainable fragment of a real scene (scene_samples.h), chosen with sample_seed, made into host arrays
// at the options' image size and occupancy strides; no augmentation.
FragmentSample make_real_sample(vk::Context& ctx, const SynthSampleOptions& options,
                                const TrainableScene& scene, uint64_t sample_seed);

pipeline::FragmentInputs upload_fragment(vk::Context& ctx, const HostFragment& fragment);

// The scene with every plane, light and obstacle moved by the rigid transform T (rotation about z and a
// translation; obstacles keep their footprint rotation about z).
synth::SynthScene transform_scene(const synth::SynthScene& scene, const Eigen::Matrix4d& T);

// Jitters an 8-bit RGB image in place by gain, contrast and saturation factors (each 1 = unchanged).
void jitter_colours(std::vector<uint8_t>& rgb, double gain, double contrast, double saturation);

}  // namespace uniplane::host::training
