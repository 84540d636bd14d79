// Projection of a voxel into a view, shared by the back-projection shaders. Before including, declare
// samplerBuffer cameras (rgba32f, 3 texels per view: the rows of P = K [R | t] · [voxel_size·I | origin],
// so P · (c, 1) = (u·z, v·z, z) for finest-resolution voxel coordinates c), p.width, p.height and the
// validity box p.box_u_lo, p.box_v_lo, p.box_u_hi, p.box_v_hi (feature-map pixels; it contains
// [0, W-1] x [0, H-1], and is exactly that span by default). The pixel-centre convention is sample.glsl's.
#ifndef UNIPLANE_BACKPROJECT_PROJECT_GLSL
#define UNIPLANE_BACKPROJECT_PROJECT_GLSL

// Projects finest-resolution voxel coordinates c into view `view`. Returns false when the voxel is
// behind the camera (z <= 0) or its centre falls outside the validity box; else the top-left texel
// (x0, y0), the fractions (fx, fy) and the depth z of the projection clamped to [0, W-1] x [0, H-1] (a
// no-op for the default box; in a wider box the border texels are read, grid_sample's "border" padding).
bool project_voxel(const ivec3 c, const uint view, out ivec2 corner, out vec2 frac, out float z) {
  const vec4 pc = vec4(vec3(c), 1.0);
  const float X = dot(texelFetch(cameras, int(3u * view)), pc);
  const float Y = dot(texelFetch(cameras, int(3u * view + 1u)), pc);
  z = dot(texelFetch(cameras, int(3u * view + 2u)), pc);
  if (!(z > 0.0)) return false;
  const float u = X / z, v = Y / z;
  // The comparisons also reject NaN and infinities.
  if (!(u >= p.box_u_lo && u <= p.box_u_hi && v >= p.box_v_lo && v <= p.box_v_hi)) return false;
  const vec2 uv = clamp(vec2(u, v), vec2(0.0), vec2(float(p.width - 1u), float(p.height - 1u)));
  const vec2 f = floor(uv);
  corner = ivec2(f);
  frac = uv - f;
  return true;
}

#endif
