// Renders frames of a synthetic scene with the synth/render and synth/finish compute shaders: RGB
// (supersampled, shaded, with the per-frame camera response), depth (camera z, metres) and the plane id
// of every pixel. The scene's planes, pieces, textures and lights are uploaded once.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

#include "engine/tensor.h"
#include "host/synth/frame_look.h"
#include "host/synth/synth_scene.h"

namespace uniplane::host::synth {

struct RenderSettings {
  int color_samples = 4;  // 4: rotated-grid supersampling; 1: the pixel-centre ray only
  bool shadows = true;    // hard shadows from the point lights
};

struct RenderedFrame {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3, row-major, top row first
  std::vector<float> depth;  // camera z of the first hit through the pixel centre (m); 0 = no hit
  std::vector<int32_t> ids;  // plane id of that hit; -1 = none
};

// The packed records the shader reads (see host/shaders/synth/render.comp), exposed for tests.
struct PackedScene {
  std::vector<float> planes;    // 7 vec4 per plane
  std::vector<float> pieces;    // 8 vec4 per piece
  std::vector<float> texinfo;   // 2 vec4 per texture
  std::vector<float> lights;    // 2 vec4 per light (one zero light when there are none)
  std::vector<uint32_t> atlas;  // RGBA8 texels
};
PackedScene pack_scene(const SynthScene& scene);

class SynthRenderer {
 public:
  SynthRenderer(vk::Context& ctx, const SynthScene& scene, const RenderSettings& settings = {});

  // One frame from a camera-to-world pose (OpenCV camera) and pinhole K at width x height.
  RenderedFrame render(const Eigen::Matrix4d& pose, const Eigen::Matrix3d& K, int width, int height,
                       const FrameLook& look);

 private:
  void ensure_outputs(int width, int height);

  vk::Context& ctx_;
  RenderSettings settings_;
  uint32_t plane_count_ = 0, light_count_ = 0;
  float ambient_ = 0, softening_ = 0;
  Tensor planes_, pieces_, texinfo_, lights_, atlas_;
  int out_w_ = 0, out_h_ = 0;
  Tensor radiance_, depth_, ids_, rgba_;
};

}  // namespace uniplane::host::synth
