// How much a fragment's views say about depth, measured on the data rather than on a network: for the
// pixels of a fragment's middle view (generated rooms, rendered as the pipeline renders its training
// fragments), the point at the pixel's true depth moved along its ray by delta, projected into the other
// views, and the colour std across the views there. Where the views pin the depth down, the std is
// smallest at delta = 0 and grows with |delta|; where it stays flat, a network looking at those pixels
// cannot tell depth from the views and has to guess it from priors (room layout, the floor). Reported
// per plane kind (floor, wall, other), with the fragment's baseline and the parallax that a depth error
// causes.
//
// Colours: 8-bit RGB / 255, not gain-normalised (a fragment's exposure drifts by a few per cent; a
// per-view mean would mix the views' content into it). A view counts for a pixel only where it sees the
// pixel's own surface point (its rendered depth at the projection within 5 cm + 2 % of the point's), so
// occlusions do not read as mismatches; the same views are then used at every delta.
#pragma once

#include <cstdint>
#include <iosfwd>

#include "engine/vk/context.h"

namespace uniplane::bench {

struct MultiviewCueOptions {
  uint64_t first_seed = 900000;  // scene seeds first_seed .. first_seed + scenes - 1
  int scenes = 4;
  int views = 9;
  int frame_step = 10;  // camera-path frames (30 fps) between views
  int width = 128, height = 96;
  int pixel_step = 2;  // every pixel_step-th pixel of the middle view, along both axes
};

// Prints one table row per (scene, plane kind) and the means over the scenes.
void run_multiview_cue(vk::Context& ctx, const MultiviewCueOptions& o, std::ostream& out);

}  // namespace uniplane::bench
