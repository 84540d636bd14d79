#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// C = act(alpha * op(A) op(B) + beta * C + bias) straight from the unpacked operands, for problems too
// small for packing to pay off on CPU devices (each dispatch costs lavapipe ~60-100 us, and the packed
// path needs three). Each invocation owns a TM x TN tile of C; rows and columns past the edge are
// clamped for the loads and skipped at the store. One loop over K (K iterations per invocation: the
// host keeps K under llvmpipe's loop limit). Transposes are specialization constants:
//   op(A)[row][kk] = TRANS_A ? a[kk * M + row] : a[row * K + kk]
//   op(B)[kk][col] = TRANS_B ? b[col * K + kk] : b[kk * N + col]
// Grid: 1D over the tiles, columns fastest (one integer division per invocation, outside the loop), so
// narrow outputs (N = 1) still fill the lanes; the host picks smaller tiles when there are few, so that
// a K-heavy problem (dW = X^T dY) spreads over several workgroups (one workgroup runs on one core).
#include "activation.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint TM = 4;
layout(constant_id = 2) const uint TN = 4;
layout(constant_id = 3) const bool TRANS_A = false;
layout(constant_id = 4) const bool TRANS_B = false;
// The epilogue's activation and whether it reads C (beta != 0) are specialization constants: llvmpipe
// runs every side of a branch on a push constant, so a runtime switch costs every activation's exp,
// tanh and division, and a C load, per output.
layout(constant_id = 5) const uint ACT = 0u;
layout(constant_id = 6) const bool READ_C = false;
// Image loads: llvmpipe inlines imageLoad, while texelFetch is a call (research/lavapipe-perf.md).
layout(binding = 0, r32f) uniform readonly imageBuffer a;
layout(binding = 1, r32f) uniform readonly imageBuffer b;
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
  for (uint kk = 0; kk < p.k; ++kk) {
    float av[TM];
    float bv[TN];
    [[unroll]] for (uint i = 0; i < TM; ++i)
      av[i] = imageLoad(a, int(TRANS_A ? kk * p.m + rows[i] : rows[i] * p.k + kk)).x;
    [[unroll]] for (uint j = 0; j < TN; ++j)
      bv[j] = imageLoad(b, int(TRANS_B ? cols[j] * p.k + kk : kk * p.n + cols[j])).x;
    [[unroll]] for (uint i = 0; i < TM; ++i)
      [[unroll]] for (uint j = 0; j < TN; ++j) acc[i][j] += av[i] * bv[j];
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
