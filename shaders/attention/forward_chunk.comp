#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
// Fused attention forward, one chunk of keys: one 8-lane group per (block of 8 queries, head, chunk);
// group lane l owns query 8·qb + l. Each step the lanes fetch
// keys j0 + l (k and v rows of the head, texel fetches) and rotate them around the group, so lane l scores
// key j0 + ((l + r) & 7) at rotation r. The lane keeps the online softmax of its query over the chunk:
// running max m, sum l of exp(s - m), acc = sum exp(s - m) v. Writes the partials (m, l) and acc per
// (chunk, head, query) for combine.comp. Lanes past Nq still fetch keys (their group needs them) but
// write nothing.
#include "groups.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint D4 = 4;  // head_dim / 4
layout(constant_id = 2) const bool MASKED = false;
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
  const uint i = qb * 8u + lane, qi = min(i, p.nq - 1u);
  const uint qrow = qi * p.c4 + h * D4;
  vec4 acc[D4];
  [[unroll]] for (uint d = 0u; d < D4; ++d) acc[d] = vec4(0.0);
  float m = M_START, l = 0.0;
  const uint j_begin = c * p.chunk_keys, j_end = min(j_begin + p.chunk_keys, p.nk);
  for (uint j0 = j_begin; j0 < j_end; j0 += 8u) {
    const uint jf = min(j0 + lane, p.nk - 1u);  // the key this lane fetches
    float s[8];
    [[unroll]] for (uint r = 0u; r < 8u; ++r) s[r] = 0.0;
    [[unroll]] for (uint d = 0u; d < D4; ++d) {
      // q is fetched again each step rather than held: fewer live registers (llvmpipe spills past ~32).
      const vec4 qq = texelFetch(q, int(qrow + d));
      const vec4 kk = texelFetch(k, int(jf * p.c4 + h * D4 + d));
      [[unroll]] for (uint r = 0u; r < 8u; ++r) s[r] += dot(qq, subgroupShuffle(kk, rotated(r)));
    }
    const uint bits = mask_bits(qi, j0);
    float mx = m;
    [[unroll]] for (uint r = 0u; r < 8u; ++r) {
      const uint b = (lane + r) & 7u;
      s[r] *= p.scale;
      if (j0 + b >= p.nk || ((bits >> b) & 1u) == 0u) s[r] = NEG_MASKED;
      mx = max(mx, s[r]);
    }
    const float alpha = exp(m - mx);
    m = mx;
    l *= alpha;
    [[unroll]] for (uint d = 0u; d < D4; ++d) acc[d] *= alpha;
    [[unroll]] for (uint r = 0u; r < 8u; ++r) {
      s[r] = exp(s[r] - m);
      l += s[r];
    }
    [[unroll]] for (uint d = 0u; d < D4; ++d) {
      const vec4 vv = texelFetch(v, int(jf * p.c4 + h * D4 + d));
      [[unroll]] for (uint r = 0u; r < 8u; ++r) acc[d] += s[r] * subgroupShuffle(vv, rotated(r));
    }
  }
  if (i >= p.nq) return;
  const uint row = (c * p.heads + h) * p.nq + i;
  part_ml[row] = vec2(m, l);
  [[unroll]] for (uint d = 0u; d < D4; ++d) part_acc[row * D4 + d] = acc[d];
}
