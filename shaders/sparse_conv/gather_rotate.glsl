// Output-stationary sparse convolution for CPU devices (lavapipe), the body of gather_rotate_vec4 and
// gather_rotate_vec2 and gather_rotate_scalar (FEATURES_VEC4 = 1: features read as rgba32f texels, Cin a
// multiple of 4; FEATURES_VEC2 = 1: rg32f texels, Cin even, half the fetches of r32f; else r32f texels,
// any Cin):
//   y[i, o] = act(sum_k sum_c x[nbr[k, i], c] * B[k, c, o] + bias[o])   (+ y[i, o] when accumulating)
// B comes packed by sparse_conv/pack_weights as rows of B^T: [Cout/8][K * Cp / 4][8][4], Cp = Cin padded
// to a multiple of KU. This is gemm/rotate (research/lavapipe-perf.md section 8) with the A rows
// gathered through the kernel map: lane l of a subgroup owns output rows 8i + l, B values reach the
// other lanes by constant rotations, accumulators stay in registers, no atomics, no shared memory.
// Offsets where no lane of the subgroup has a neighbour are skipped (most of them on surfaces).
#include "activation.glsl"
layout(local_size_x_id = 0) in;             // a multiple of 8
layout(constant_id = 1) const uint TM = 1;  // 8-row groups per subgroup
layout(constant_id = 2) const uint C8 = 4;  // 8-column groups per workgroup column
layout(constant_id = 3) const uint KU = 8;  // channel unroll, a multiple of 4
// The activation and accumulation into y are specialization constants, not the push constants act and
// accumulate (left in the block for its layout, shared with gather_simple): llvmpipe runs every side of a
// branch on a push constant, i.e. every activation and a y load per output.
layout(constant_id = 4) const uint ACT = 0u;
layout(constant_id = 5) const bool ACCUMULATE = false;
// The multiply-add order within one channel step: k-major, or accumulator-major for tiles of more than
// 32 accumulators, whose accumulators live on the stack (see gemm/rotate).
layout(constant_id = 6) const bool ACC_MAJOR = false;
layout(binding = 0) uniform isamplerBuffer nbr;  // (K, n_out) input rows or -1
layout(binding = 2, rgba32f) uniform readonly imageBuffer w_packed;
layout(binding = 3) uniform samplerBuffer bias;  // r32f, Cout values (any buffer when has_bias = 0)
layout(std430, binding = 4) buffer Out { float y[]; };
layout(push_constant) uniform Push {
  uint n_out;
  uint cin;
  uint cout;
  uint kvol;
  uint cp4;  // padded channels per offset / 4, a multiple of KU / 4
  uint act;
  uint has_bias;
  uint accumulate;
} p;

const uint Q = KU / 4;

#if FEATURES_VEC4
layout(binding = 1, rgba32f) uniform readonly imageBuffer x4;  // (n_in, Cin): Cin / 4 texels per row
#elif FEATURES_VEC2
layout(binding = 1) uniform samplerBuffer x2;  // (n_in, Cin) as rg32f: Cin / 2 texels per row
#else
layout(binding = 1) uniform samplerBuffer x1;  // (n_in, Cin) as r32f
#endif

// Channels 4 c4 .. 4 c4 + 3 of input row j, 0 where there is no neighbour (j < 0) or in the padding.
// The load address is always valid (clamped); the select drops what must not count.
vec4 load_features(int j, uint c4) {
#if FEATURES_VEC4
  const uint cin4 = p.cin / 4u;
  const vec4 v = imageLoad(x4, max(j, 0) * int(cin4) + int(min(c4, cin4 - 1u)));
  return j >= 0 && c4 < cin4 ? v : vec4(0.0);
#elif FEATURES_VEC2
  const uint cin2 = p.cin / 2u, t = 2u * c4;
  const int base = max(j, 0) * int(cin2);
  const vec2 lo = texelFetch(x2, base + int(min(t, cin2 - 1u))).xy;
  const vec2 hi = texelFetch(x2, base + int(min(t + 1u, cin2 - 1u))).xy;
  return vec4(j >= 0 && t < cin2 ? lo : vec2(0.0), j >= 0 && t + 1u < cin2 ? hi : vec2(0.0));
#else
  vec4 v;
  [[unroll]] for (uint e = 0; e < 4; ++e) {
    const uint c = 4u * c4 + e;
    const float s = texelFetch(x1, max(j, 0) * int(p.cin) + int(min(c, p.cin - 1u))).x;
    v[e] = j >= 0 && c < p.cin ? s : 0.0;
  }
  return v;
#endif
}

void main() {
  const uint l = gl_SubgroupInvocationID;
  const uint sb = gl_WorkGroupID.y * gl_NumSubgroups + gl_SubgroupID;  // block of 8*TM output rows
  if (sb * 8u * TM >= p.n_out) return;                                  // uniform per subgroup
  const uint cb = gl_WorkGroupID.x;                                     // block of 8*C8 columns
  const uint kc4 = p.kvol * p.cp4;

  float acc[TM][C8][8];
  [[unroll]] for (uint i = 0; i < TM; ++i)
    [[unroll]] for (uint c = 0; c < C8; ++c)
      [[unroll]] for (uint r = 0; r < 8; ++r) acc[i][c][r] = 0.0;

  const uint b_base = cb * C8 * kc4 * 8u + l;
  for (uint k = 0; k < p.kvol; ++k) {
    int j[TM];
    bool any_j = false;
    [[unroll]] for (uint i = 0; i < TM; ++i) {
      const uint row = sb * 8u * TM + 8u * i + l;
      j[i] = row < p.n_out ? texelFetch(nbr, int(k * p.n_out + row)).x : -1;
      any_j = any_j || j[i] >= 0;
    }
    if (!subgroupAny(any_j)) continue;
    for (uint c4 = 0; c4 < p.cp4; c4 += Q) {
      vec4 a[TM][Q];
      vec4 b[C8][Q];
      [[unroll]] for (uint i = 0; i < TM; ++i)
        [[unroll]] for (uint q = 0; q < Q; ++q) a[i][q] = load_features(j[i], c4 + q);
      [[unroll]] for (uint c = 0; c < C8; ++c)
        [[unroll]] for (uint q = 0; q < Q; ++q)
          b[c][q] = imageLoad(w_packed, int(b_base + (c * kc4 + k * p.cp4 + c4 + q) * 8u));
      if (ACC_MAJOR) {  // as in gemm/rotate
        [[unroll]] for (uint c = 0; c < C8; ++c)
          [[unroll]] for (uint r = 0; r < 8; ++r)
            [[unroll]] for (uint kk = 0; kk < KU; ++kk) {
              const float bb = subgroupShuffle(b[c][kk / 4][kk % 4], (l + r) & 7u);
              [[unroll]] for (uint i = 0; i < TM; ++i) acc[i][c][r] += a[i][kk / 4][kk % 4] * bb;
            }
      } else {
        [[unroll]] for (uint kk = 0; kk < KU; ++kk)
          [[unroll]] for (uint c = 0; c < C8; ++c)
            [[unroll]] for (uint r = 0; r < 8; ++r) {
              const float bb = subgroupShuffle(b[c][kk / 4][kk % 4], (l + r) & 7u);
              [[unroll]] for (uint i = 0; i < TM; ++i) acc[i][c][r] += a[i][kk / 4][kk % 4] * bb;
            }
      }
    }
  }

  // Bias for column 8c + l, rotated like B so each lane gets the columns it holds.
  float bias_l[C8];
  [[unroll]] for (uint c = 0; c < C8; ++c) {
    const uint col = (cb * C8 + c) * 8u + l;
    bias_l[c] = p.has_bias != 0u ? texelFetch(bias, int(min(col, p.cout - 1u))).x : 0.0;
  }
  [[unroll]] for (uint c = 0; c < C8; ++c)
    [[unroll]] for (uint r = 0; r < 8; ++r) {
      const uint col = (cb * C8 + c) * 8u + ((l + r) & 7u);
      const float bv = subgroupShuffle(bias_l[c], (l + r) & 7u);
      [[unroll]] for (uint i = 0; i < TM; ++i) {
        const uint row = sb * 8u * TM + 8u * i + l;
        if (row < p.n_out && col < p.cout) {
          const uint idx = row * p.cout + col;
          float v = acc[i][c][r] + bv;
          if (ACCUMULATE) v += y[idx];
          y[idx] = apply_activation(v, ACT);
        }
      }
    }
}
