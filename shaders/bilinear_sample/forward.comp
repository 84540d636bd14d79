#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// Forward: one invocation per (sample e = n·P + p, quad q of 4 channels): out[e, 4q..4q+3] is the
// bilinear sample of image n at point e (taps.glsl); invocations with q = 0 also write the valid mask
// (1 where the point lies in [0, W-1] x [0, H-1], else 0) when WRITE_VALID is set.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const bool FEATURES_VEC4 = false;
layout(constant_id = 2) const bool WRITE_VALID = false;
layout(binding = 0) uniform samplerBuffer image;   // (N, H, W, C)
layout(binding = 1) uniform samplerBuffer points;  // rg32f, (N, P)
layout(std430, binding = 2) writeonly buffer Out { float out_values[]; };
layout(std430, binding = 3) writeonly buffer Valid { float valid[]; };
layout(push_constant) uniform Push {
  uint samples;  // N · P
  uint points, height, width, channels, quads, border;
} p;
#include "taps.glsl"

void main() {
  const uint i = global_index();
  if (i >= p.samples * p.quads) return;
  const uint e = i / p.quads, q = i - e * p.quads, n = e / p.points;
  const vec2 xy = texelFetch(points, int(e)).xy;
  if (WRITE_VALID && q == 0u)
    valid[e] = (xy.x >= 0.0 && xy.y >= 0.0 && xy.x <= float(p.width - 1u) && xy.y <= float(p.height - 1u))
                   ? 1.0
                   : 0.0;
  ivec2 c;
  vec2 f;
  vec4 s = vec4(0.0);
  if (point_taps(xy, c, f)) {
    s = (1.0 - f.x) * (1.0 - f.y) * tap_quad(image, n, c, q) + f.x * (1.0 - f.y) * tap_quad(image, n, c + ivec2(1, 0), q) +
        (1.0 - f.x) * f.y * tap_quad(image, n, c + ivec2(0, 1), q) + f.x * f.y * tap_quad(image, n, c + ivec2(1, 1), q);
  }
  [[unroll]] for (uint k = 0u; k < 4u; ++k)
    if (4u * q + k < p.channels) out_values[e * p.channels + 4u * q + k] = s[k];
}
