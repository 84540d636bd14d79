#version 450
#extension GL_GOOGLE_include_directive : require
// Forward: one invocation per pixel of every view. The pixel's ray meets every plane it is not parallel
// to beyond near_t; the hits are sorted by depth and composited front to back,
//   colour = Σ_i T_i α_i c_i(θ_i, r_i) + T_N · background,  T_i = Π_{j<i} (1 - α_j),  α_i = σ((f_b(θ_i) - r_i) / τ);
// depth and front_id are the camera depth and index of the first hit with α > 0.5 (0 and -1 when none).
// With p.soft = γ > 0 the order is soft: T_i = Π_{j≠i} (1 - α_j σ((t_i - t_j) / γ)), background Π (1 - α_j).
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint MAX_PLANES = 1;
layout(constant_id = 2) const bool WRITE_DEPTH = false;
layout(constant_id = 3) const bool WRITE_ID = false;
#include "raster_common.glsl"
layout(std430, binding = 5) writeonly buffer Colour { float colour_out[]; };  // (V, H, W, 3)
layout(std430, binding = 6) writeonly buffer Depth { float depth_out[]; };    // (V, H, W)
layout(std430, binding = 7) writeonly buffer FrontId { int id_out[]; };      // (V, H, W)

float hit_alpha[MAX_PLANES];

void main() {
  const uint pix = global_index();
  if (pix >= p.pixel_count) return;
  vec3 o, dir;
  pixel_ray(pix, o, dir);
  const uint count = gather_hits(o, dir);
  vec3 c = vec3(0.0);
  float trans = 1.0, front_t = 0.0;
  int front = -1;
  for (uint k = 0u; k < count; ++k) {
    const uint i = hit_id[k];
    vec3 q;
    float a, b, r, theta, w, slope;
    uint k0;
    polar(i, o + hit_t[k] * dir, q, a, b, r, theta);
    const float alpha = coverage(sigmoid((boundary_radius(i, theta, k0, w, slope) - r) / p.tau));
    if (p.soft > 0.0) {
      hit_alpha[k] = alpha;
    } else {
      c += trans * alpha * plane_colour(i, theta, r);
    }
    trans *= 1.0 - alpha;
    if (front < 0 && alpha > 0.5) {
      front = int(i);
      front_t = hit_t[k];
    }
  }
  if (p.soft > 0.0) {
    for (uint k = 0u; k < count; ++k) {
      if (hit_alpha[k] <= 0.0) continue;
      float tk = 1.0;
      for (uint j = 0u; j < count; ++j)
        if (j != k) tk *= 1.0 - hit_alpha[j] * in_front(hit_t[k], hit_t[j]);
      const uint i = hit_id[k];
      vec3 q;
      float a, b, r, theta;
      polar(i, o + hit_t[k] * dir, q, a, b, r, theta);
      c += tk * hit_alpha[k] * plane_colour(i, theta, r);
    }
  }
  c += trans * background();
  colour_out[3u * pix] = c.x;
  colour_out[3u * pix + 1u] = c.y;
  colour_out[3u * pix + 2u] = c.z;
  if (WRITE_DEPTH) depth_out[pix] = front_t;
  if (WRITE_ID) id_out[pix] = front;
}
