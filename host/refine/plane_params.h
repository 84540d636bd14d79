// The refinable plane model (UniPlane §3.4) as the rasterizer's parameters (engine/ops/plane_raster.h):
// per plane its unit normal n and offset d, a centre c on the plane, a primary in-plane axis u (the
// principal axis of its boundary points), the boundary f_b as K radii at θ_k = 2πk / K about c (from the
// plane's polygons: the farthest boundary crossing along each direction), and the colour function f_c as a
// T x R polar texture (texel (t, j) at θ_t = 2πt / T, r_j = j · extent / (R - 1), extent = the largest
// radius). Host vectors, uploaded per step; converted back to a PlaneSet whose polygons are sampled from f_b.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/ops/plane_raster.h"
#include "host/planes/plane_set.h"

namespace uniplane::host {

struct PlaneModelShape {
  int64_t bins = 64;        // K boundary samples
  int64_t tex_angles = 32;  // T
  int64_t tex_rings = 8;    // R
};

struct PlaneParams {
  PlaneModelShape shape;
  std::vector<int> ids;  // the source planes' ids, in order
  std::vector<float> normals, offsets, centres, axes, radii, texture, texture_radius;
  int64_t planes() const { return int64_t(ids.size()); }
};

// Every plane of `set` with a polygon (or a mesh: its vertices) of non-zero extent; the texture starts as
// the plane's colour. Throws Error naming `what` when no plane qualifies or a shape is out of range.
PlaneParams plane_params_from_set(const PlaneSet& set, const PlaneModelShape& shape, const std::string& what);

// Keeps normals unit (d scaled with them, so the planes stay), axes unit and in-plane, centres on their
// planes, radii >= min_radius and texels in [0, 1] (the projection after each optimizer step).
void project_plane_params(PlaneParams& p, float min_radius = 0.01f);

// The parameters on the device, colours as (P, T, R, 3).
ops::RasterPlanes upload_plane_params(vk::Context& ctx, const PlaneParams& p);

// `base` with each parameterised plane's normal, offset and polygon (K points of f_b) replaced, its mesh
// rebuilt from the polygon and its colour the texture's mean; other planes are copied unchanged.
PlaneSet plane_set_from_params(const PlaneSet& base, const PlaneParams& p);

// The polygon of plane i sampled from f_b at its K angles (world coordinates, counter-clockwise about n).
std::vector<Eigen::Vector3d> boundary_polygon(const PlaneParams& p, int64_t i);

}  // namespace uniplane::host
