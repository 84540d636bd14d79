#version 450
#extension GL_GOOGLE_include_directive : require
// Per channel, chunks in fixed order: dgamma_c (+)= sum a, dbeta_c (+)= sum b of the partials.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(push_constant) uniform Push {
  uint rows;
  uint cols;
  uint channels;
  uint chunks;
  float eps;
  uint accumulate;  // bit 0: add to dgamma, bit 1: add to dbeta
} p;
layout(std430, binding = 0) readonly buffer Part { vec2 part[]; };
layout(std430, binding = 1) buffer DGamma { float dgamma[]; };
layout(std430, binding = 2) buffer DBeta { float dbeta[]; };
void main() {
  const uint c = global_index();
  if (c >= p.channels) return;
  vec2 t = vec2(0.0);
  for (uint k = 0; k < p.chunks; ++k) t += part[k * p.channels + c];
  dgamma[c] = (p.accumulate & 1u) != 0u ? dgamma[c] + t.x : t.x;
  dbeta[c] = (p.accumulate & 2u) != 0u ? dbeta[c] + t.y : t.y;
}
