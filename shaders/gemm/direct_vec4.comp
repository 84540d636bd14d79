#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// gemm/direct (see there) for operands that can be read four floats at a time, each in the direction
// its layout makes contiguous: VA = 1: 4 consecutive k of a row of op(A) (A stored M x K, K % 4 == 0);
// VA = 2: 4 consecutive rows at one k (A stored K x M, TM == 4, M % 4 == 0). VB = 1: 4 consecutive k of
// a column of op(B) (B stored N x K); VB = 2: 4 consecutive columns at one k (B stored K x N, TN == 4,
// N % 4 == 0). The host takes this kernel only when both operands qualify (and their views are 16-byte
// aligned). With either operand read along k, the loop steps k by 4 (K % 4 == 0 then). A quarter of the
// loads of the scalar kernel or fewer; the sum over k runs in the same order.
#include "activation.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint TM = 4;
layout(constant_id = 2) const uint TN = 4;
layout(constant_id = 3) const uint VA = 1;
layout(constant_id = 4) const uint VB = 1;
// The epilogue's activation and whether it reads C (beta != 0) are specialization constants: llvmpipe
// runs every side of a branch on a push constant, so a runtime switch costs every activation's exp,
// tanh and division, and a C load, per output.
layout(constant_id = 5) const uint ACT = 0u;
layout(constant_id = 6) const bool READ_C = false;
const uint KS = (VA == 1u || VB == 1u) ? 4u : 1u;
layout(binding = 0, rgba32f) uniform readonly imageBuffer a;
layout(binding = 1, rgba32f) uniform readonly imageBuffer b;
layout(binding = 2) uniform samplerBuffer bias;  // r32f, N values (any buffer when has_bias = 0)
layout(std430, binding = 3) buffer Out { float c_out[]; };
layout(push_constant) uniform Push {
  uint m, n, k;
  uint col_tiles;  // ceil(n / TN)
  uint tiles;      // col_tiles * ceil(m / TM)
  float alpha;
  float beta;
  uint has_bias;
} p;

void main() {
  const uint t = gl_GlobalInvocationID.x;
  if (t >= p.tiles) return;
  const uint row0 = (t / p.col_tiles) * TM;
  const uint col0 = (t % p.col_tiles) * TN;
  uint rows[TM];
  uint cols[TN];
  [[unroll]] for (uint i = 0; i < TM; ++i) rows[i] = min(row0 + i, p.m - 1u);
  [[unroll]] for (uint j = 0; j < TN; ++j) cols[j] = min(col0 + j, p.n - 1u);
  float acc[TM][TN];
  [[unroll]] for (uint i = 0; i < TM; ++i)
    [[unroll]] for (uint j = 0; j < TN; ++j) acc[i][j] = 0.0;
  for (uint kk = 0; kk < p.k; kk += KS) {
    float av[TM][KS];
    float bv[TN][KS];
    if (VA == 1u) {
      [[unroll]] for (uint i = 0; i < TM; ++i) {
        const vec4 v = imageLoad(a, int((rows[i] * p.k + kk) >> 2));
        [[unroll]] for (uint q = 0; q < KS; ++q) av[i][q] = v[q];
      }
    } else {
      [[unroll]] for (uint q = 0; q < KS; ++q) {
        const vec4 v = imageLoad(a, int(((kk + q) * p.m + row0) >> 2));
        [[unroll]] for (uint i = 0; i < TM; ++i) av[i][q] = v[i];
      }
    }
    if (VB == 1u) {
      [[unroll]] for (uint j = 0; j < TN; ++j) {
        const vec4 v = imageLoad(b, int((cols[j] * p.k + kk) >> 2));
        [[unroll]] for (uint q = 0; q < KS; ++q) bv[j][q] = v[q];
      }
    } else {
      [[unroll]] for (uint q = 0; q < KS; ++q) {
        const vec4 v = imageLoad(b, int(((kk + q) * p.n + col0) >> 2));
        [[unroll]] for (uint j = 0; j < TN; ++j) bv[j][q] = v[j];
      }
    }
    [[unroll]] for (uint q = 0; q < KS; ++q)
      [[unroll]] for (uint i = 0; i < TM; ++i)
        [[unroll]] for (uint j = 0; j < TN; ++j) acc[i][j] += av[i][q] * bv[j][q];
  }
  [[unroll]] for (uint j = 0; j < TN; ++j) {
    if (col0 + j >= p.n) break;
    const float bj = p.has_bias != 0u ? texelFetch(bias, int(cols[j])).x : 0.0;
    [[unroll]] for (uint i = 0; i < TM; ++i) {
      if (row0 + i >= p.m) break;
      const uint idx = (row0 + i) * p.n + col0 + j;
      float v = p.alpha * acc[i][j] + bj;
      if (READ_C) v += p.beta * c_out[idx];
      c_out[idx] = apply_activation(v, ACT);
    }
  }
}
