#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
// Fused attention forward, one chunk of keys: one 8-lane group per (block of 8 QPL queries, head,
// chunk); group lane l owns queries 8 (QPL qb + u) + l. Each step the lanes fetch keys j0 + l (k and v rows
// of the head, texel fetches) and rotate them around the group, so lane l scores key j0 + ((l + r) & 7) at
// rotation r against each of its queries. The lane keeps the online softmax of each query over the chunk:
// running max m, sum l of exp(s - m), acc = sum exp(s - m) v. Writes the partials (m, l) and acc per
// (chunk, head, query) for combine.comp. Lanes past Nq still fetch keys (their group needs them) but
// write nothing.
#include "groups.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint D4 = 4;  // head_dim / 4
layout(constant_id = 2) const bool MASKED = false;
// Query blocks of 8 per group: lane l owns queries 8 (QPL qb + u) + l, u < QPL, which share every rotated
// key and value (fewer fetches and shuffles per multiply-add, more live registers).
layout(constant_id = 3) const uint QPL = 1;
layout(binding = 0) uniform samplerBuffer q;  // rgba32f (Nq, C/4)
layout(binding = 1) uniform samplerBuffer k;  // rgba32f (Nk, C/4)
layout(binding = 2) uniform samplerBuffer v;  // rgba32f (Nk, C/4)
layout(binding = 3) uniform usamplerBuffer mask;       // r32ui (Nq, words)
layout(binding = 4) uniform usamplerBuffer open_rows;  // r32ui (Nq)
layout(std430, binding = 5) writeonly buffer PartMl { vec2 part_ml[]; };    // (chunks, heads, Nq)
layout(std430, binding = 6) writeonly buffer PartAcc { vec4 part_acc[]; };  // (chunks, heads, Nq, D/4)
#include "push.glsl"
#include "mask_bits.glsl"

void main() {
  const uint g = group_index();
  if (g >= p.groups) return;
  const uint lane = group_lane();
  const uint qb = g % p.qblocks, t = g / p.qblocks, h = t % p.heads, c = t / p.heads;
  uint qi[QPL], qrow[QPL];
  [[unroll]] for (uint u = 0u; u < QPL; ++u) {
    qi[u] = min((qb * QPL + u) * 8u + lane, p.nq - 1u);
    qrow[u] = qi[u] * p.c4 + h * D4;
  }
  vec4 acc[QPL][D4];
  float m[QPL], l[QPL];
  [[unroll]] for (uint u = 0u; u < QPL; ++u) {
    [[unroll]] for (uint d = 0u; d < D4; ++d) acc[u][d] = vec4(0.0);
    m[u] = M_START;
    l[u] = 0.0;
  }
  const uint j_begin = c * p.chunk_keys, j_end = min(j_begin + p.chunk_keys, p.nk);
  for (uint j0 = j_begin; j0 < j_end; j0 += 8u) {
    const uint jf = min(j0 + lane, p.nk - 1u);  // the key this lane fetches
    float s[QPL][8];
    [[unroll]] for (uint u = 0u; u < QPL; ++u)
      [[unroll]] for (uint r = 0u; r < 8u; ++r) s[u][r] = 0.0;
    [[unroll]] for (uint d = 0u; d < D4; ++d) {
      // q is fetched again each step rather than held: fewer live registers (llvmpipe spills past ~32).
      vec4 qq[QPL];
      [[unroll]] for (uint u = 0u; u < QPL; ++u) qq[u] = texelFetch(q, int(qrow[u] + d));
      const vec4 kk = texelFetch(k, int(jf * p.c4 + h * D4 + d));
      [[unroll]] for (uint r = 0u; r < 8u; ++r) {
        const vec4 kr = subgroupShuffle(kk, rotated(r));
        [[unroll]] for (uint u = 0u; u < QPL; ++u) s[u][r] += dot(qq[u], kr);
      }
    }
    [[unroll]] for (uint u = 0u; u < QPL; ++u) {
      const uint bits = mask_bits(qi[u], j0);
      float mx = m[u];
      [[unroll]] for (uint r = 0u; r < 8u; ++r) {
        const uint b = (lane + r) & 7u;
        s[u][r] *= p.scale;
        if (j0 + b >= p.nk || ((bits >> b) & 1u) == 0u) s[u][r] = NEG_MASKED;
        mx = max(mx, s[u][r]);
      }
      const float alpha = exp(m[u] - mx);
      m[u] = mx;
      l[u] *= alpha;
      [[unroll]] for (uint d = 0u; d < D4; ++d) acc[u][d] *= alpha;
      [[unroll]] for (uint r = 0u; r < 8u; ++r) {
        s[u][r] = exp(s[u][r] - mx);
        l[u] += s[u][r];
      }
    }
    [[unroll]] for (uint d = 0u; d < D4; ++d) {
      const vec4 vv = texelFetch(v, int(jf * p.c4 + h * D4 + d));
      [[unroll]] for (uint r = 0u; r < 8u; ++r) {
        const vec4 vr = subgroupShuffle(vv, rotated(r));
        [[unroll]] for (uint u = 0u; u < QPL; ++u) acc[u][d] += s[u][r] * vr;
      }
    }
  }
  [[unroll]] for (uint u = 0u; u < QPL; ++u) {
    const uint i = (qb * QPL + u) * 8u + lane;
    if (i >= p.nq) continue;
    const uint row = (c * p.heads + h) * p.nq + i;
    part_ml[row] = vec2(m[u], l[u]);
    [[unroll]] for (uint d = 0u; d < D4; ++d) part_acc[row * D4 + d] = acc[u][d];
  }
}
