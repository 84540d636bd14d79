#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// Forward: one invocation per (sample e = n·P + p, group of QG quads of 4 channels sharing the
// footprint): out[e, 4q..4q+3] is the bilinear sample of image n at point e (taps.glsl); invocations of the
// first group also write the valid mask (1 where the point lies in [0, W-1] x [0, H-1], else 0) when
// WRITE_VALID is set.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const bool FEATURES_VEC4 = false;
layout(constant_id = 2) const bool WRITE_VALID = false;
layout(constant_id = 3) const uint QG = 1;  // quads per invocation
layout(binding = 0) uniform samplerBuffer image;   // (N, H, W, C)
layout(binding = 1) uniform samplerBuffer points;  // rg32f, (N, P)
layout(std430, binding = 2) writeonly buffer Out { float out_values[]; };
layout(std430, binding = 3) writeonly buffer Valid { float valid[]; };
layout(push_constant) uniform Push {
  uint samples;  // N · P
  uint points, height, width, channels, quads, border;
  uint groups;  // ceil(quads / QG)
} p;
#include "taps.glsl"

void main() {
  const uint i = global_index();
  if (i >= p.samples * p.groups) return;
  const uint e = i / p.groups, q0 = (i - e * p.groups) * QG, n = e / p.points;
  const vec2 xy = texelFetch(points, int(e)).xy;
  if (WRITE_VALID && q0 == 0u)
    valid[e] = (xy.x >= 0.0 && xy.y >= 0.0 && xy.x <= float(p.width - 1u) && xy.y <= float(p.height - 1u))
                   ? 1.0
                   : 0.0;
  ivec2 c;
  vec2 f;
  const bool any_tap = point_taps(xy, c, f);
  const vec4 w = vec4((1.0 - f.x) * (1.0 - f.y), f.x * (1.0 - f.y), (1.0 - f.x) * f.y, f.x * f.y);
  [[unroll]] for (uint g = 0u; g < QG; ++g) {
    const uint q = q0 + g;
    if (q >= p.quads) continue;
    vec4 s = vec4(0.0);
    if (any_tap)
      s = w.x * tap_quad(image, n, c, q) + w.y * tap_quad(image, n, c + ivec2(1, 0), q) +
          w.z * tap_quad(image, n, c + ivec2(0, 1), q) + w.w * tap_quad(image, n, c + ivec2(1, 1), q);
    [[unroll]] for (uint k = 0u; k < 4u; ++k)
      if (4u * q + k < p.channels) out_values[e * p.channels + 4u * q + k] = s[k];
  }
}
