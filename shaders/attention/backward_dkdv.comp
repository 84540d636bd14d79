#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
// Fused attention backward to k and v: one 8-lane group per (block of 8 keys, head); lane l owns key
// 8·kb + l and loops over all queries in blocks of 8, the lanes fetching queries i0 + l (q, dout, lse,
// delta, mask word) and rotating them around the group. WANT_DK / WANT_DV pick the outputs.
// p = exp(scale q.k - lse) (0 where masked), ds = p (dout.v - delta); dv = sum_i p dout_i,
// dk = scale sum_i ds q_i. Every key's sums run in query order: deterministic without atomics.
#include "groups.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint D4 = 4;
layout(constant_id = 2) const bool MASKED = false;
layout(constant_id = 3) const bool WANT_DK = true;
layout(constant_id = 4) const bool WANT_DV = true;
layout(constant_id = 5) const bool ACCUMULATE_DK = false;
layout(constant_id = 6) const bool ACCUMULATE_DV = false;
layout(binding = 0) uniform samplerBuffer q;     // rgba32f (Nq, C/4)
layout(binding = 1) uniform samplerBuffer k;     // rgba32f (Nk, C/4)
layout(binding = 2) uniform samplerBuffer v;     // rgba32f (Nk, C/4)
layout(binding = 3) uniform usamplerBuffer mask;       // r32ui (Nq, words)
layout(binding = 4) uniform usamplerBuffer open_rows;  // r32ui (Nq)
layout(binding = 5) uniform samplerBuffer dout;  // rgba32f (Nq, C/4)
layout(binding = 6) uniform samplerBuffer lse;   // r32f (heads, Nq)
layout(binding = 7) uniform samplerBuffer delta; // r32f (heads, Nq)
layout(std430, binding = 8) buffer Dk { vec4 dk[]; };  // (Nk, C/4)
layout(std430, binding = 9) buffer Dv { vec4 dv[]; };  // (Nk, C/4)
#include "push.glsl"
#include "mask_bits.glsl"

void main() {
  const uint g = group_index();
  if (g >= p.groups) return;
  const uint lane = group_lane();
  const uint kb = g % p.kblocks, h = g / p.kblocks;
  const uint j = kb * 8u + lane, jf = min(j, p.nk - 1u), j0 = kb * 8u;
  const uint krow = jf * p.c4 + h * D4;
  // The lane's k and v rows are fetched again each step rather than held: fewer live registers (llvmpipe
  // spills past about 32 vectors).
  vec4 gk[D4], gv[D4];
  [[unroll]] for (uint d = 0u; d < D4; ++d) gk[d] = gv[d] = vec4(0.0);
  for (uint i0 = 0u; i0 < p.nq; i0 += 8u) {
    const uint iq = i0 + lane, qi = min(iq, p.nq - 1u);  // the query this lane fetches
    const uint qrow = qi * p.c4 + h * D4;
    const uint bits = iq < p.nq ? mask_bits(qi, j0) : 0u;
    const float lse_q = texelFetch(lse, int(h * p.nq + qi)).x, delta_q = texelFetch(delta, int(h * p.nq + qi)).x;
    float s[8], dp[8];
    [[unroll]] for (uint r = 0u; r < 8u; ++r) s[r] = dp[r] = 0.0;
    [[unroll]] for (uint d = 0u; d < D4; ++d) {
      const vec4 qq = texelFetch(q, int(qrow + d)), kk = texelFetch(k, int(krow + d));
      [[unroll]] for (uint r = 0u; r < 8u; ++r) s[r] += dot(kk, subgroupShuffle(qq, rotated(r)));
      if (WANT_DK) {
        const vec4 od = texelFetch(dout, int(qrow + d)), vv = texelFetch(v, int(krow + d));
        [[unroll]] for (uint r = 0u; r < 8u; ++r) dp[r] += dot(vv, subgroupShuffle(od, rotated(r)));
      }
    }
    [[unroll]] for (uint r = 0u; r < 8u; ++r) {
      const uint src = rotated(r);
      const bool ok = j < p.nk && ((subgroupShuffle(bits, src) >> lane) & 1u) != 0u;
      s[r] = ok ? exp(p.scale * s[r] - subgroupShuffle(lse_q, src)) : 0.0;  // p
      dp[r] = s[r] * (dp[r] - subgroupShuffle(delta_q, src));          // ds
    }
    [[unroll]] for (uint d = 0u; d < D4; ++d) {
      if (WANT_DV) {
        const vec4 od = texelFetch(dout, int(qrow + d));
        [[unroll]] for (uint r = 0u; r < 8u; ++r) gv[d] += s[r] * subgroupShuffle(od, rotated(r));
      }
      if (WANT_DK) {
        const vec4 qq = texelFetch(q, int(qrow + d));
        [[unroll]] for (uint r = 0u; r < 8u; ++r) gk[d] += dp[r] * subgroupShuffle(qq, rotated(r));
      }
    }
  }
  if (j >= p.nk) return;
  [[unroll]] for (uint d = 0u; d < D4; ++d) {
    const uint o = krow + d;
    if (WANT_DK) dk[o] = ACCUMULATE_DK ? dk[o] + p.scale * gk[d] : p.scale * gk[d];
    if (WANT_DV) dv[o] = ACCUMULATE_DV ? dv[o] + gv[d] : gv[d];
  }
}
