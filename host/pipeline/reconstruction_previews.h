// Pictures of a reconstruction for people: a plan (top-down) view of the planes in the engine's z-up
// world, and the planes overlaid on a few keyframes of the fragments that ran (host/gt/plane_overlay.h),
// each projected with the keyframe's own K and pose.
#pragma once

#include <string>
#include <vector>

#include "host/pipeline/pipeline.h"
#include "host/pipeline/scene_reconstruction.h"

namespace uniplane::pipeline {

struct PreviewOptions {
  int keyframes = 3;  // overlays, spread evenly over the keyframes that were run
  int plan_width = 960, plan_height = 960;
};

struct PreviewFiles {
  std::string plan;                   // DIR/plan.png; empty when there is no plane
  std::vector<std::string> overlays;  // DIR/keyframe_<frame id>.png
};

// The keyframes (indices into plan.scene.frames) the overlays show: `count` of the keyframes of the
// fragments in r.fragments, evenly spread (first and last included), in order, without repeats.
std::vector<size_t> preview_keyframes(const ScenePlan& plan, const SceneReconstruction& r, int count);

// Creates `dir` if needed and writes the pictures atomically. `plan` must be the plan the
// reconstruction ran on (its scene's frames and poses). Throws Error naming a file that fails.
PreviewFiles write_reconstruction_previews(const std::string& dir, const ScenePlan& plan,
                                           const SceneReconstruction& r, const PreviewOptions& options = {});

}  // namespace uniplane::pipeline
