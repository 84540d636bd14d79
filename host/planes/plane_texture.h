// A plane's colour from a coloured mesh (the fused TSDF's vertex colours): the per-channel median of its
// vertices (robust to the rim of vertices near an edge that blend a neighbour's colour: on the painted
// box room the mean is up to 21 levels off on the small box faces, the median a few), and an
// orthographic texture over the plane. The texture lies in the plane's own 2D frame, texels of
// texel_size metres; each texel covered by a triangle is the barycentric blend of that triangle's vertex
// colours (which marching cubes interpolated from the colour volume, one vertex per voxel edge, so the
// texture holds what the volume holds), and uncovered texels take the nearest covered texel's colour so
// a bilinear lookup at the border does not bleed background in.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "host/planes/plane_set.h"

namespace uniplane::host {

struct PlaneTextureOptions {
  double texel_size = 0.01;  // metres per texel (grown when the plane would exceed max_size)
  int max_size = 1024;       // texels along the longer side
  int padding = 2;           // texels around the mesh's extent
};

// Per-channel median (the upper one for an even count). Throws Error for an empty list.
std::array<uint8_t, 3> median_color(const std::vector<std::array<uint8_t, 3>>& colors);

// `vertex_colors` holds one RGB per plane.vertices entry. Throws Error naming the plane when the counts
// differ, the plane has no triangles, or the options are not positive.
PlaneTexture plane_texture(const Plane& plane, const std::vector<std::array<uint8_t, 3>>& vertex_colors,
                           const PlaneTextureOptions& options = {});

}  // namespace uniplane::host
