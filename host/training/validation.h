// Validation through the real inference path: each validation scene folder (a `uniplane synth` scene:
// RGB, poses, and its exact planes_mesh.ply) is reconstructed by the plane detector from RGB + poses only,
// exactly as `uniplane detect` runs it (eval mode, tracking on), the planes written in the scene's own
// frame, and scored by PlanarRecon's protocol (host/eval: Acc, Comp, Prec, Recall, F at 5 cm; VOI, RI,
// SC). Scenes the camera path makes no fragment of are an Error naming the scene.
#pragma once

#include <string>
#include <vector>

#include "host/eval/scene_eval.h"
#include "host/pipeline/pipeline_model.h"

namespace uniplane::host::training {

struct ValidationScene {
  std::string name;
  int planes = 0;  // planes predicted
  double seconds = 0;
  SceneEval eval;
};

struct ValidationResult {
  std::vector<ValidationScene> scenes;
  // Means over the scenes (segmentation metrics over the scenes that have them).
  GeometryMetrics geometry;
  SegmentationMetrics segmentation;
};

// Writes OUT/<scene name>/planes*.{json,glb,ply} per scene and returns the metrics.
ValidationResult validate_model(vk::Context& ctx, pipeline::PipelineModel& model,
                                const std::vector<std::string>& scene_dirs, const std::string& out_dir,
                                uint64_t seed = 0);

}  // namespace uniplane::host::training
