#version 450
#extension GL_GOOGLE_include_directive : require
// The camera response applied to a rendered frame: a slight blur (mix of the pixel and its [1 2 1]²/16
// neighbourhood), exposure and white-balance gains, sensor noise (Gaussian, σ growing with the signal,
// from a per-pixel hash so a frame's noise is a pure function of its seed) and sRGB encoding to RGBA8.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform samplerBuffer radiance;  // rgba32f, width * height
layout(std430, binding = 1) writeonly buffer Rgba {
  uint rgba[];
};
layout(push_constant) uniform Push {
  vec4 gain;  // exposure × white balance (rgb); w: blur in [0, 1]
  uint width, height, seed;
  float noise;  // σ at mid-grey (0.18), linear units
}
p;

uint pcg(uint v) {
  uint state = v * 747796405u + 2891336453u;
  uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
  return (word >> 22u) ^ word;
}

float unit(uint h) {
  return (float(h >> 8) + 0.5) * (1.0 / 16777216.0);
}  // (0, 1)

vec3 fetch(int x, int y) {
  x = clamp(x, 0, int(p.width) - 1);
  y = clamp(y, 0, int(p.height) - 1);
  return texelFetch(radiance, y * int(p.width) + x).rgb;
}

float srgb(float c) {
  c = clamp(c, 0.0, 1.0);
  return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}

void main() {
  uint idx = global_index();
  if (idx >= p.width * p.height) return;
  int x = int(idx % p.width), y = int(idx / p.width);
  vec3 c = fetch(x, y);
  vec3 blurred = (4.0 * c + 2.0 * (fetch(x - 1, y) + fetch(x + 1, y) + fetch(x, y - 1) + fetch(x, y + 1)) +
                  fetch(x - 1, y - 1) + fetch(x + 1, y - 1) + fetch(x - 1, y + 1) + fetch(x + 1, y + 1)) /
                 16.0;
  vec3 v = mix(c, blurred, p.gain.w) * p.gain.rgb;
  uint h = pcg(idx ^ pcg(p.seed));
  vec4 outc = vec4(1.0);
  for (int k = 0; k < 3; ++k) {
    uint h1 = pcg(h + uint(2 * k));
    uint h2 = pcg(h + uint(2 * k + 1));
    float g = sqrt(-2.0 * log(unit(h1))) * cos(6.28318530718 * unit(h2));
    float sigma = p.noise * sqrt(max(v[k], 0.0) / 0.18 + 0.1);
    outc[k] = srgb(v[k] + sigma * g);
  }
  rgba[idx] = packUnorm4x8(outc);
}
