#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// Input gradient of the depthwise scheme, as a gather (fixed tap order, no atomics):
//   dx[n, y, x, c] = sum over (ky, kx) with (oy, ox) = ((y + pad - ky) / s, (x + pad - kx) / s) exact and
//                    inside the output of dz[n, oy, ox, c] w[c, ky, kx].
// One invocation per W consecutive channels (W = 4: rgba32f texels, when C % 4 == 0) of OX consecutive
// input pixels of a row, OX a multiple of the stride and the first pixel x0 a multiple of OX: then which
// dz column (x0 / s + d) and tap kx feed pixel x0 + j is fixed at compile time ((j + pad - kx) = s d), so
// each dz texel is fetched once for all the OX pixels it feeds, and each weight texel (tap-major, k x k x
// C: depthwise_taps) once per row of taps. Taps are summed in (ky, kx) order for every pixel.
#include "conv_push.glsl"
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint W = 4;
layout(constant_id = 2) const uint OX = 4;  // input pixels along x per invocation, a multiple of the stride
const int S = int(CV_STRIDE);
// The dz column offsets d (column x0 / s + d) that can feed a pixel: s d = j + pad - kx <= OX - 1 + pad,
// and >= 1 - k (pad >= 0): the loop runs over DN of them from DMAX down; offsets that feed none leave no
// code once unrolled.
const int DMAX = (int(OX) - 1 + int(CV_PAD)) / S;
const uint DN = uint(DMAX) + (CV_K + CV_STRIDE - 1u) / CV_STRIDE + 1u;
layout(binding = 0) uniform samplerBuffer dz_t;  // rgba32f (W = 4) or r32f
layout(binding = 1) uniform samplerBuffer w_t;   // rgba32f (W = 4) or r32f, k x k x C
layout(std430, binding = 2) buffer DX4 { vec4 dx4[]; };
layout(std430, binding = 3) buffer DX1 { float dx1[]; };
void main() {
  const uint i = global_index();
  if (i >= p.total) return;
  const uint cq = CV_CIN / W, xq = (CV_W + OX - 1u) / OX;
  const uint c = i % cq, m = i / cq;
  const uint x0 = (m % xq) * OX, t = m / xq;  // t = n H + y
  const int y = int(t % CV_H);
  const uint n = t / CV_H;
  vec4 acc[OX];
  [[unroll]] for (uint j = 0u; j < OX; ++j) acc[j] = vec4(0.0);
  for (uint ky = 0u; ky < CV_K; ++ky) {
    const int ty = y + int(CV_PAD) - int(ky);
    if (ty < 0 || ty % S != 0 || ty / S >= int(CV_HO)) continue;
    vec4 wrow[CV_K];
    [[unroll]] for (uint kx = 0u; kx < CV_K; ++kx) wrow[kx] = texelFetch(w_t, int((ky * CV_K + kx) * cq + c));
    const uint row = (n * CV_HO + uint(ty / S)) * CV_WO;
    // d from high to low: for each pixel, kx = j + pad - s d rises, the tap order of the reference.
    [[unroll]] for (uint e = 0u; e < DN; ++e) {
      const int d = DMAX - int(e);
      const int ox = int(x0) / S + d;
      if (ox < 0 || ox >= int(CV_WO)) continue;
      const vec4 g = texelFetch(dz_t, int((row + uint(ox)) * cq + c));
      [[unroll]] for (uint j = 0u; j < OX; ++j) {
        const int kx = int(j) + int(CV_PAD) - S * d;  // constant once unrolled
        if (kx >= 0 && kx < int(CV_K)) acc[j] += g * wrow[kx];
      }
    }
  }
  const uint at0 = (t * CV_W + x0) * cq + c;
  [[unroll]] for (uint j = 0u; j < OX; ++j) {
    if (x0 + j >= CV_W) break;
    const uint at = at0 + j * cq;
    if (W == 4u) dx4[at] = p.accumulate != 0u ? dx4[at] + acc[j] : acc[j];
    else dx1[at] = p.accumulate != 0u ? dx1[at] + acc[j].x : acc[j].x;
  }
}
