#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// The operands of sparse_conv/weight_grad_gemm: for each segment (kernel offset k, chunk of ROWS output
// rows) of a batch, the pairs (i, j) of sparse_conv/compact_pairs gathered and transposed into the
// lane-interleaved layout of gemm/rotate, with the pair as the reduction index:
//   texel (s * SEG + (G * R4 + t4) * 8 + lane)[q] = X[4 t4 + q][8 G + lane]     R4 = ROWS / 4
// where X's columns are x[j] (Cin, padded with zeros to cin_p) followed by dz[i] (Cout, padded to
// cout_p): groups G < cin_p / 8 hold x^T, the rest dz^T. Pairs with j < 0 (the list's padding) are zero.
// One invocation per (segment, 4 channels of X), looping over the segment's pairs four at a time:
// neighbouring lanes read neighbouring channels of one row (contiguous gathers), the 4 x 4 transpose is
// free (vec4 components are separate registers), and no invocation starts without work. Workgroups
// (one subgroup each on CPU devices) hold only x or only dz channels, so the side is uniform.
// Only the pairs below the segment's count are written; the GEMM reads no further.
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint ROWS = 2048;
// Texel widths of x and dz (4: rgba32f, 2: rg32f, 1: r32f): the widest whole rows line up with.
layout(constant_id = 2) const uint XW = 4;
layout(constant_id = 3) const uint DW = 4;
layout(constant_id = 4) const uint UNROLL = 2;  // groups of 4 pairs per loop iteration
layout(binding = 0) uniform isamplerBuffer pairs;  // rgba32i: (i, j) pairs per segment (compact_pairs)
layout(std430, binding = 1) readonly buffer Counts { uint counts[]; };
layout(binding = 2) uniform samplerBuffer xs;
layout(binding = 3) uniform samplerBuffer dzs;
layout(std430, binding = 4) writeonly buffer Packed { vec4 packed[]; };
layout(push_constant) uniform Push {
  uint cin;
  uint cout;
  uint cin_p;     // Cin padded (a multiple of 16)
  uint cout_p;    // Cout padded (a multiple of 16)
  uint seg0;      // first segment of this batch
  uint nsegs;     // segments in this batch
  uint x_groups;  // workgroups on x's channels (the rest take dz's)
} p;

// Channels 4 c4 .. 4 c4 + 3 of a row of x (IS_X) or dz, zero past the row's n channels.
vec4 load4(bool is_x, uint row, uint c4) {
  const uint n = is_x ? p.cin : p.cout, w = is_x ? XW : DW, nt = n / w;
  vec4 v = vec4(0.0);
  if (w == 4u) {
    const int at = int(row * nt + min(c4, nt - 1u));
    const vec4 t = is_x ? texelFetch(xs, at) : texelFetch(dzs, at);
    v = c4 < nt ? t : vec4(0.0);
  } else if (w == 2u) {
    [[unroll]] for (uint h = 0; h < 2; ++h) {
      const uint c2 = 2u * c4 + h;
      const int at = int(row * nt + min(c2, nt - 1u));
      const vec2 t = is_x ? texelFetch(xs, at).xy : texelFetch(dzs, at).xy;
      if (c2 < nt) v[2 * h] = t.x, v[2 * h + 1] = t.y;
    }
  } else {
    [[unroll]] for (uint e = 0; e < 4; ++e) {
      const uint c = 4u * c4 + e;
      const int at = int(row * n + min(c, n - 1u));
      const float t = is_x ? texelFetch(xs, at).x : texelFetch(dzs, at).x;
      v[e] = c < n ? t : 0.0;
    }
  }
  return v;
}

// The invocation's loop over the segment's pairs; called with a constant side, so each copy fetches
// from one buffer only.
void pack(bool is_x, uint c4, uint sl) {
  const uint R4 = ROWS / 4u, seg = p.seg0 + sl, n4q = counts[seg] / 4u;
  // The 4 output texels of this invocation: channel ch = 4 u + e of X sits in group ch / 8, lane ch % 8.
  const uint u = is_x ? c4 : p.cin_p / 4u + c4;
  const uint out0 = sl * (p.cin_p + p.cout_p) * R4 + (u / 2u) * R4 * 8u + 4u * (u % 2u);
  // UNROLL groups of 4 pairs per iteration (the list is padded to a multiple of 4 UNROLL pairs): fewer
  // loop-carried updates, and the loads of several groups in flight.
  for (uint t0 = 0; t0 < n4q; t0 += UNROLL) {
    [[unroll]] for (uint du = 0; du < UNROLL; ++du) {
      const uint t4 = t0 + du, first = (seg * ROWS + 4u * t4) / 2u;
      const ivec4 q0 = texelFetch(pairs, int(first)), q1 = texelFetch(pairs, int(first + 1u));
      const ivec2 pr[4] = ivec2[4](q0.xy, q0.zw, q1.xy, q1.zw);
      vec4 v[4];
      [[unroll]] for (uint q = 0; q < 4; ++q) {
        const int j = pr[q].y;
        const vec4 t = load4(is_x, is_x ? uint(max(j, 0)) : uint(pr[q].x), c4);
        v[q] = j >= 0 ? t : vec4(0.0);
      }
      [[unroll]] for (uint e = 0; e < 4; ++e)
        packed[out0 + t4 * 8u + e] = vec4(v[0][e], v[1][e], v[2][e], v[3][e]);
    }
  }
}

void main() {
  const uint sl = gl_WorkGroupID.y;
  if (sl >= p.nsegs) return;
  if (gl_WorkGroupID.x < p.x_groups) {  // uniform per workgroup
    const uint c4 = gl_GlobalInvocationID.x;
    if (c4 < p.cin_p / 4u) pack(true, c4, sl);
  } else {
    const uint c4 = gl_GlobalInvocationID.x - p.x_groups * gl_WorkGroupSize.x;
    if (c4 < p.cout_p / 4u) pack(false, c4, sl);
  }
}
