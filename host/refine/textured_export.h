// Refined planes as textured meshes for glTF: each plane's polygon sampled from f_b (K points about its
// centre, a triangle fan from the centre), and a texture image baked from f_c over the polygon's extent
// in the plane's (u, v = n × u) frame, texel centres sampled bilinearly from the polar texture exactly as
// the rasterizer samples it.
#pragma once

#include "host/planes/plane_set.h"
#include "host/refine/plane_params.h"

namespace uniplane::host {

// `base` with every parameterised plane replaced by its textured fan mesh (texture_size texels along the
// polygon's longer side); other planes are copied unchanged.
PlaneSet textured_plane_set(const PlaneSet& base, const PlaneParams& p, int texture_size = 128);

// f_c of plane i at in-plane polar coordinates (theta in [0, 2π), r), RGB in [0, 1].
Eigen::Vector3d polar_texture_colour(const PlaneParams& p, int64_t i, double theta, double r);

}  // namespace uniplane::host
