#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// Backward to the points: one invocation per sample e gathers, over the channel quads,
//   dL/dx = Σ_c g_c · ((1 - fy)(v10 - v00) + fy (v11 - v01)),
//   dL/dy = Σ_c g_c · ((1 - fx)(v01 - v00) + fx (v11 - v10))
// with g = dL/dout[e] and v the taps (0 outside the image under zeros padding): the derivative of the
// sample on the corner = floor(x, y) side. Border padding: 0 along an axis where the point was clamped.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const bool FEATURES_VEC4 = false;
layout(constant_id = 2) const bool ACCUMULATE = false;
layout(constant_id = 3) const uint QG = 1;  // quads per (unrolled) loop iteration
layout(binding = 0) uniform samplerBuffer image;     // (N, H, W, C)
layout(binding = 1) uniform samplerBuffer points;    // rg32f, (N, P)
layout(binding = 2) uniform samplerBuffer grad_out;  // (N, P, C)
layout(std430, binding = 3) buffer GradPoints { float grad_points[]; };
layout(push_constant) uniform Push {
  uint samples;
  uint points, height, width, channels, quads, border;
  uint groups;  // unused here
} p;
#include "taps.glsl"

void main() {
  const uint e = global_index();
  if (e >= p.samples) return;
  const uint n = e / p.points;
  const vec2 xy = texelFetch(points, int(e)).xy;
  ivec2 c;
  vec2 f;
  vec2 g = vec2(0.0);
  if (point_taps(xy, c, f)) {
    vec4 gx = vec4(0.0), gy = vec4(0.0);
    for (uint q0 = 0u; q0 < p.quads; q0 += QG) {
      [[unroll]] for (uint g = 0u; g < QG; ++g) {
        const uint q = q0 + g;
        if (q >= p.quads) continue;
        const vec4 go = quad_of(grad_out, e, q);
        const vec4 v00 = tap_quad(image, n, c, q), v10 = tap_quad(image, n, c + ivec2(1, 0), q);
        const vec4 v01 = tap_quad(image, n, c + ivec2(0, 1), q), v11 = tap_quad(image, n, c + ivec2(1, 1), q);
        gx += go * ((1.0 - f.y) * (v10 - v00) + f.y * (v11 - v01));
        gy += go * ((1.0 - f.x) * (v01 - v00) + f.x * (v11 - v10));
      }
    }
    g = vec2(gx.x + gx.y + gx.z + gx.w, gy.x + gy.y + gy.z + gy.w);
    if (p.border != 0u) {
      if (xy.x < 0.0 || xy.x > float(p.width - 1u)) g.x = 0.0;
      if (xy.y < 0.0 || xy.y > float(p.height - 1u)) g.y = 0.0;
    }
  }
  if (ACCUMULATE) g += vec2(grad_points[2u * e], grad_points[2u * e + 1u]);
  grad_points[2u * e] = g.x;
  grad_points[2u * e + 1u] = g.y;
}
