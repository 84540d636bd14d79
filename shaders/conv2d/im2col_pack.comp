#version 450
#extension GL_GOOGLE_include_directive : require
// The implicit-GEMM scheme's A operand: the im2col patch matrix (row = output pixel m0 + row, columns
// (ky, kx, c)), written straight into the GEMM rotation kernel's packed layout (shaders/gemm/pack.comp):
// texel (block * k4 + q) * 8 + lane holds columns 4q..4q+3 of row block * 8 + lane, zero for rows at or
// past p.total and columns at or past k k Cin. QPI texels q = QPI qq .. QPI qq + QPI - 1 per invocation
// (each subgroup costs llvmpipe ~100 cycles before it does anything; the host takes 4 where K4, padded
// to the kernel's k-unroll, allows). Grid: x = qq * 8 + lane over one 8-row block, y = blocks.
// W = 4 (Cin % 4 == 0): the four columns are four channels of one tap, one rgba32f fetch of x;
// W = 1: four r32f fetches, each with its own tap.
#include "conv_push.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint W = 4;
layout(constant_id = 2) const uint K4 = 1;
layout(constant_id = 3) const uint QPI = 4;  // texels per invocation, a divisor of K4
layout(binding = 0) uniform samplerBuffer x_t;  // rgba32f (W = 4) or r32f
layout(binding = 1, rgba32f) uniform writeonly imageBuffer packed;

// The output pixel's top-left input position and image; x at tap `tap`, channel texel c (of width W),
// 0 outside the image. The pixel is decoded once per invocation: all its texels share it.
struct Pixel {
  int iy0, ix0;
  uint n;
};
Pixel pixel_of(uint m) {
  const uint ox = m % CV_WO, t = m / CV_WO, oy = t % CV_HO;
  return Pixel(int(oy * CV_STRIDE) - int(CV_PAD), int(ox * CV_STRIDE) - int(CV_PAD), t / CV_HO);
}
vec4 fetch(Pixel px, uint tap, uint c) {
  const int iy = px.iy0 + int(tap / CV_K), ix = px.ix0 + int(tap % CV_K);
  if (iy < 0 || iy >= int(CV_H) || ix < 0 || ix >= int(CV_W)) return vec4(0.0);
  return texelFetch(x_t, int(((px.n * CV_H + uint(iy)) * CV_W + uint(ix)) * (CV_CIN / W) + c));
}

void main() {
  const uint x = gl_GlobalInvocationID.x;
  if (x >= K4 * 8u / QPI) return;
  const uint block = gl_WorkGroupID.y, lane = x & 7u, row = block * 8u + lane;
  const uint kdim = CV_K * CV_K * CV_CIN;
  const Pixel px = pixel_of(p.m0 + row);
  for (uint i = 0u; i < QPI; ++i) {
    const uint q = (x >> 3) * QPI + i;
    vec4 v = vec4(0.0);
    if (row < p.total && q * 4u < kdim) {
      if (W == 4u) {
        v = fetch(px, q / (CV_CIN / 4u), q % (CV_CIN / 4u));
      } else {
        for (uint j = 0u; j < 4u; ++j) {
          const uint col = q * 4u + j;
          if (col < kdim) v[j] = fetch(px, col / CV_CIN, col % CV_CIN).x;
        }
      }
    }
    imageStore(packed, int((block * K4 + q) * 8u + lane), v);
  }
}
