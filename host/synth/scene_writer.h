// `uniplane synth` for one scene: generates it from a seed, walks the camera, renders every frame on the
// GPU and writes the ScanNet (Python exporter) layout: color/<i>.jpg, depth/<i>.png (uint16 mm),
// pose/<i>.txt, intrinsic/intrinsic_{color,depth}.txt, plus plane_id/<i>.png, planes.json (the seen
// planes whole, as generated) and planes_mesh.ply (the evaluation GT: only the triangles the frames' depth
// observes, observed_mesh.h). The scene is written into "<dir>.partial" and renamed to <dir> when complete,
// every file through a temp file, so an interrupted run leaves no half-written scene under the real name.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "engine/vk/context.h"
#include "host/synth/camera_path.h"
#include "host/synth/gpu_renderer.h"
#include "host/synth/scene_generator.h"
#include "host/synth/synth_rng.h"

namespace uniplane::host::synth {

struct SynthWriteOptions {
  int frames = 300;  // 10 s at 30 fps
  int width = 640, height = 480;
  int jpeg_quality = 95;
  RenderSettings render;
  SceneOptions scene;
  CameraPathOptions camera;
  bool overwrite = false;         // replace an existing scene folder
  double mesh_max_edge_m = 0.05;  // planes_mesh.ply triangle edges (dense, like a scanned GT mesh)
};

struct SynthWriteResult {
  std::string dir;
  int frames = 0;
  int planes_generated = 0;
  int planes_listed = 0;           // in planes.json: the planes seen in at least one frame
  double render_ms_per_frame = 0;  // GPU render + download, mean over the frames
  double observed_fraction = 0;    // of the generated planes' mesh vertices, the share some frame saw
  double total_s = 0;
};

// done = frames rendered so far; called after every frame.
using SynthProgress = std::function<void(int done, int total, double ms_per_frame)>;

SynthWriteResult write_synth_scene(vk::Context& ctx, const std::string& dir, uint64_t seed,
                                   const SynthWriteOptions& options, const SynthProgress& progress = {});

// The seed of scene `index` of a run started with `seed` (scene 0 uses seed itself). Inline: the training
// config's reader needs it without the renderer.
inline uint64_t scene_seed(uint64_t seed, int index) {
  return index == 0 ? seed : derive_seed(seed, 1000 + uint64_t(index));
}

}  // namespace uniplane::host::synth
