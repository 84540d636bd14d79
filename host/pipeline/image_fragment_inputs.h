// A fragment's network inputs from keyframe images already in memory (the library API's frames), by the
// same resize, normalisation and intrinsics scaling as scene_fragment_inputs applies to image files.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "engine/vk/context.h"
#include "host/fragments/fragment_volume.h"
#include "host/fragments/fragments.h"
#include "host/pipeline/fragment_inputs.h"

namespace uniplane::pipeline {

// images[k]: 8-bit RGB (CV_8UC3) of views[k].width x views[k].height, whose K and camera-to-world pose (the
// engine's aligned world) views[k] holds. Resized to width x height, normalised and uploaded; the grid is
// the fragment's. Throws Error on a count or size mismatch.
FragmentInputs image_fragment_inputs(vk::Context& ctx, const host::Fragment& fragment,
                                     const std::vector<cv::Mat>& images,
                                     const std::vector<host::CameraView>& views, int width, int height);

}  // namespace uniplane::pipeline
