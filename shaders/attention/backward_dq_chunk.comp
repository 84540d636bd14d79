#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
// Fused attention backward to q, one chunk of keys, grouped like forward_chunk.comp (lane l owns query
// 8·qb + l, keys rotate around the group): p = exp(scale q.k - lse) (0 where masked),
// ds = p (dout.v - delta), partial dq = sum_j ds k_j over the chunk (scaled by `scale` in dq_combine).
#include "groups.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint D4 = 4;
layout(constant_id = 2) const bool MASKED = false;
layout(binding = 0) uniform samplerBuffer q;     // rgba32f (Nq, C/4)
layout(binding = 1) uniform samplerBuffer k;     // rgba32f (Nk, C/4)
layout(binding = 2) uniform samplerBuffer v;     // rgba32f (Nk, C/4)
layout(binding = 3) uniform usamplerBuffer mask;       // r32ui (Nq, words)
layout(binding = 4) uniform usamplerBuffer open_rows;  // r32ui (Nq)
layout(binding = 5) uniform samplerBuffer dout;  // rgba32f (Nq, C/4)
layout(binding = 6) uniform samplerBuffer lse;   // r32f (heads, Nq)
layout(binding = 7) uniform samplerBuffer delta; // r32f (heads, Nq)
layout(std430, binding = 8) writeonly buffer PartDq { vec4 part_dq[]; };  // (chunks, heads, Nq, D/4)
#include "push.glsl"
#include "mask_bits.glsl"

void main() {
  const uint g = group_index();
  if (g >= p.groups) return;
  const uint lane = group_lane();
  const uint qb = g % p.qblocks, t = g / p.qblocks, h = t % p.heads, c = t / p.heads;
  const uint i = qb * 8u + lane, qi = min(i, p.nq - 1u);
  const uint qrow = qi * p.c4 + h * D4;
  const float lse_i = texelFetch(lse, int(h * p.nq + qi)).x, delta_i = texelFetch(delta, int(h * p.nq + qi)).x;
  vec4 acc[D4];
  [[unroll]] for (uint d = 0u; d < D4; ++d) acc[d] = vec4(0.0);
  const uint j_begin = c * p.chunk_keys, j_end = min(j_begin + p.chunk_keys, p.nk);
  for (uint j0 = j_begin; j0 < j_end; j0 += 8u) {
    const uint jf = min(j0 + lane, p.nk - 1u);
    float s[8], dp[8];
    [[unroll]] for (uint r = 0u; r < 8u; ++r) s[r] = dp[r] = 0.0;
    [[unroll]] for (uint d = 0u; d < D4; ++d) {
      const vec4 kk = texelFetch(k, int(jf * p.c4 + h * D4 + d));
      const vec4 vv = texelFetch(v, int(jf * p.c4 + h * D4 + d));
      // q and dout are fetched again each step rather than held: fewer live registers.
      const vec4 qq = texelFetch(q, int(qrow + d)), od = texelFetch(dout, int(qrow + d));
      [[unroll]] for (uint r = 0u; r < 8u; ++r) {
        s[r] += dot(qq, subgroupShuffle(kk, rotated(r)));
        dp[r] += dot(od, subgroupShuffle(vv, rotated(r)));
      }
    }
    const uint bits = mask_bits(qi, j0);
    [[unroll]] for (uint r = 0u; r < 8u; ++r) {
      const uint b = (lane + r) & 7u;
      const bool ok = j0 + b < p.nk && ((bits >> b) & 1u) != 0u;
      s[r] = ok ? exp(p.scale * s[r] - lse_i) * (dp[r] - delta_i) : 0.0;  // ds
    }
    [[unroll]] for (uint d = 0u; d < D4; ++d) {
      const vec4 kk = texelFetch(k, int(jf * p.c4 + h * D4 + d));
      [[unroll]] for (uint r = 0u; r < 8u; ++r) acc[d] += s[r] * subgroupShuffle(kk, rotated(r));
    }
  }
  if (i >= p.nq) return;
  const uint row = (c * p.heads + h) * p.nq + i;
  [[unroll]] for (uint d = 0u; d < D4; ++d) part_dq[row * D4 + d] = acc[d];
}
