#version 450
#extension GL_GOOGLE_include_directive : require
// out[n, a F + i] = sin(u / freq_i) (i even) or cos(u / freq_i) (i odd), u = (p[n, a] - origin_a) scale_a
// with scale_a = 2 pi / extent_a, freq_i = T^(2 floor(i / 2) / F), F = C / 3 channels per axis a = x, y, z.
// 1 / freq_i = exp2(-(2 floor(i / 2) / F) log2 T). One invocation per output element.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform samplerBuffer points;                // r32f, (N, 3)
layout(binding = 1, r32f) uniform writeonly imageBuffer out_enc;  // (N, C)
layout(push_constant) uniform Push {
  uint count;  // N · C
  uint channels;
  uint per_axis;  // F = C / 3
  float log2_temperature;
  float origin_x, origin_y, origin_z;
  float scale_x, scale_y, scale_z;
} p;
void main() {
  const uint idx = global_index();
  if (idx >= p.count) return;
  const uint n = idx / p.channels, ch = idx - n * p.channels;
  const uint axis = ch / p.per_axis, i = ch - axis * p.per_axis;
  const float origin = axis == 0u ? p.origin_x : axis == 1u ? p.origin_y : p.origin_z;
  const float scale = axis == 0u ? p.scale_x : axis == 1u ? p.scale_y : p.scale_z;
  const float u = (texelFetch(points, int(n * 3u + axis)).x - origin) * scale;
  const float inv_freq = exp2(-float(2u * (i / 2u)) / float(p.per_axis) * p.log2_temperature);
  const float arg = u * inv_freq;
  imageStore(out_enc, int(idx), vec4((i & 1u) == 0u ? sin(arg) : cos(arg)));
}
