#version 450
#extension GL_GOOGLE_include_directive : require
// One invocation per plane packs what every pixel's hit test reads into 3 texels (rgba32f), read
// through a texel buffer by the raster shaders (an SSBO load of a plane, whose index llvmpipe cannot prove
// uniform, becomes a loop over the lanes; a texel fetch does not):
//   packed[3i] = (n, d), packed[3i + 1] = (c, reach), packed[3i + 2] = (u, texture extent; 0 when none),
// reach = max_k radii[i, k], the farthest the interpolated boundary gets from the centre (linear
// interpolation never exceeds its samples).
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Normals { float normals[]; };  // (P, 3)
layout(std430, binding = 1) readonly buffer Offsets { float offsets[]; };  // (P)
layout(std430, binding = 2) readonly buffer Centres { float centres[]; };  // (P, 3)
layout(std430, binding = 3) readonly buffer Axes { float axes[]; };        // (P, 3)
layout(std430, binding = 4) readonly buffer Radii { float radii[]; };      // (P, K)
layout(std430, binding = 5) writeonly buffer Packed { vec4 packed[]; };    // (P, 3)
layout(std430, binding = 6) readonly buffer Extent { float extent[]; };    // (P), read when has_extent
layout(push_constant) uniform Push {
  uint planes, bins, has_extent;
} p;

void main() {
  const uint i = global_index();
  if (i >= p.planes) return;
  float m = radii[i * p.bins];
  for (uint k = 1u; k < p.bins; ++k) m = max(m, radii[i * p.bins + k]);
  packed[3u * i] = vec4(normals[3u * i], normals[3u * i + 1u], normals[3u * i + 2u], offsets[i]);
  packed[3u * i + 1u] = vec4(centres[3u * i], centres[3u * i + 1u], centres[3u * i + 2u], m);
  packed[3u * i + 2u] = vec4(axes[3u * i], axes[3u * i + 1u], axes[3u * i + 2u], p.has_extent != 0u ? extent[i] : 0.0);
}
