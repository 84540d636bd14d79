#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// Weight gradient of the depthwise scheme, first pass: invocation (row of taps ky, channel block) of chunk
// r = gl_WorkGroupID.y, one output row (n, oy) = (r / Ho, r % Ho), sums over the row's pixels ox in order
//   dz[n, oy, ox, c] x[n, oy s - pad + ky, ox s - pad + kx, c]      for every kx at once
// for W consecutive channels c (W = 4: rgba32f fetches, when C % 4 == 0), and stores it at
// out[r * C k k + c k k + ky k + kx] (the weight's C x k x k order): partials summed in row order by
// linear/column_sum, or the weight gradient itself (overwrite or accumulate) when there is one row.
// The k input texels a pixel's taps read are a window that slides by s texels per pixel, so each dz and
// x texel of the row is fetched once per invocation (one per tap before).
#include "conv_push.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint W = 4;
layout(binding = 0) uniform samplerBuffer dz_t;  // rgba32f (W = 4) or r32f
layout(binding = 1) uniform samplerBuffer x_t;
layout(std430, binding = 2) buffer Out { float outv[]; };

vec4 x_at(uint xrow, int ix, uint cq, uint c) {
  return ix >= 0 && ix < int(CV_W) ? texelFetch(x_t, int((xrow + uint(ix)) * cq + c)) : vec4(0.0);
}

void main() {
  const uint j = gl_GlobalInvocationID.x;
  if (j >= p.total) return;  // total = k C / W
  const uint cq = CV_COUT / W, kk = CV_K * CV_K;
  const uint c = j % cq, ky = j / cq;
  const uint r = gl_WorkGroupID.y, n = r / CV_HO, oy = r % CV_HO;
  const int iy = int(oy * CV_STRIDE + ky) - int(CV_PAD);
  vec4 acc[CV_K];
  [[unroll]] for (uint kx = 0u; kx < CV_K; ++kx) acc[kx] = vec4(0.0);
  if (iy >= 0 && iy < int(CV_H)) {
    const uint xrow = (n * CV_H + uint(iy)) * CV_W, mrow = r * CV_WO;
    vec4 win[CV_K];  // x at columns ox s - pad + kx
    [[unroll]] for (uint kx = 0u; kx < CV_K; ++kx) win[kx] = x_at(xrow, int(kx) - int(CV_PAD), cq, c);
    for (uint ox = 0u; ox < CV_WO; ++ox) {
      const vec4 g = texelFetch(dz_t, int((mrow + ox) * cq + c));
      [[unroll]] for (uint kx = 0u; kx < CV_K; ++kx) acc[kx] += g * win[kx];
      const int next = int((ox + 1u) * CV_STRIDE) - int(CV_PAD);
      [[unroll]] for (uint kx = 0u; kx < CV_K; ++kx)
        win[kx] = kx + CV_STRIDE < CV_K ? win[kx + CV_STRIDE] : x_at(xrow, next + int(kx), cq, c);
    }
  }
  const bool add = p.accumulate != 0u;
  [[unroll]] for (uint kx = 0u; kx < CV_K; ++kx) {
    const uint o = r * CV_COUT * kk + c * W * kk + ky * CV_K + kx;
    outv[o] = add ? outv[o] + acc[kx].x : acc[kx].x;
    if (W == 4u) {
      outv[o + kk] = add ? outv[o + kk] + acc[kx].y : acc[kx].y;
      outv[o + 2u * kk] = add ? outv[o + 2u * kk] + acc[kx].z : acc[kx].z;
      outv[o + 3u * kk] = add ? outv[o + 3u * kk] + acc[kx].w : acc[kx].w;
    }
  }
}
