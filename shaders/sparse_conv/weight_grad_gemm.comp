#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
// Partial weight gradients of a sparse convolution for CPU devices (8-lane subgroups), same result layout
// and chunking as weight_grad.glsl:
//   part[chunk, k, c, o] = sum over the pairs (i, j) of segment (k, chunk) of x[j, c] dz[i, o]
// as the GEMM x_seg^T dz_seg with the pairs as the reduction index, over the operands that
// sparse_conv/weight_grad_pack gathered and transposed (x^T and dz^T of each segment, four pairs per
// texel). This is gemm/rotate's kernel (research/lavapipe-perf.md section 8): a subgroup owns a 16 x 16
// tile of dW[k], lane l the channels 16 tc + 8 i + l, and dz^T values reach the other lanes by constant
// rotations, acc[i][c][r] = dW[k, 16 tc + 8 i + l, 16 to + 8 c + ((l + r) & 7)]. Four fetches of 4 pairs
// feed 128 multiply-adds per lane, twice what a row-per-fetch layout reaches at the same 32 accumulators.
// The pairs are summed in list order, so the result is deterministic.
layout(local_size_x_id = 0) in;              // a multiple of 8
layout(constant_id = 1) const uint ROWS = 2048;  // rows per chunk (pair capacity of a segment)
layout(constant_id = 2) const uint KU = 16;     // pair unroll, a multiple of 4 dividing the list padding
const uint TM = 2, C8 = 2;                      // 16 x 16 tiles: 32 accumulators
layout(binding = 0, rgba32f) uniform readonly imageBuffer packed;
layout(std430, binding = 1) readonly buffer Counts { uint counts[]; };
layout(std430, binding = 2) writeonly buffer Part { float part[]; };
layout(push_constant) uniform Push {
  uint cin;
  uint cout;
  uint cin_p;   // Cin padded (a multiple of 16)
  uint cout_p;  // Cout padded (a multiple of 16)
  uint kvol;
  uint chunks;
  uint seg0;    // first segment of this batch
  uint nsegs;   // segments in this batch
} p;

const uint Q = KU / 4;

void main() {
  const uint l = gl_SubgroupInvocationID;
  const uint ctiles = p.cin_p / 16u, tile = gl_WorkGroupID.x * gl_NumSubgroups + gl_SubgroupID;
  if (tile >= ctiles * (p.cout_p / 16u)) return;  // uniform per subgroup
  const uint tc = tile % ctiles, to = tile / ctiles;
  const uint sl = gl_WorkGroupID.y, seg = p.seg0 + sl;
  const uint k = seg / p.chunks, chunk = seg - k * p.chunks;
  const uint R4 = ROWS / 4u, seg_texels = (p.cin_p + p.cout_p) * R4;

  float acc[TM][C8][8];
  [[unroll]] for (uint i = 0; i < TM; ++i)
    [[unroll]] for (uint c = 0; c < C8; ++c)
      [[unroll]] for (uint r = 0; r < 8; ++r) acc[i][c][r] = 0.0;

  uint a_row[TM], b_row[C8];
  [[unroll]] for (uint i = 0; i < TM; ++i) a_row[i] = sl * seg_texels + (2u * tc + i) * R4 * 8u + l;
  [[unroll]] for (uint c = 0; c < C8; ++c)
    b_row[c] = sl * seg_texels + (p.cin_p / 8u + 2u * to + c) * R4 * 8u + l;
  const uint n4 = counts[seg] / 4u;  // a multiple of Q (compact_pairs pads the list)
  for (uint t = 0; t < n4; t += Q) {
    vec4 a[TM][Q];
    vec4 b[C8][Q];
    [[unroll]] for (uint i = 0; i < TM; ++i)
      [[unroll]] for (uint q = 0; q < Q; ++q) a[i][q] = imageLoad(packed, int(a_row[i] + (t + q) * 8u));
    [[unroll]] for (uint c = 0; c < C8; ++c)
      [[unroll]] for (uint q = 0; q < Q; ++q) b[c][q] = imageLoad(packed, int(b_row[c] + (t + q) * 8u));
    [[unroll]] for (uint kk = 0; kk < KU; ++kk)
      [[unroll]] for (uint c = 0; c < C8; ++c)
        [[unroll]] for (uint r = 0; r < 8; ++r) {
          const float bb = subgroupShuffle(b[c][kk / 4][kk % 4], (l + r) & 7u);
          [[unroll]] for (uint i = 0; i < TM; ++i) acc[i][c][r] += a[i][kk / 4][kk % 4] * bb;
        }
  }

  const uint base = (chunk * p.kvol + k) * p.cin * p.cout;
  [[unroll]] for (uint i = 0; i < TM; ++i) {
    const uint ch = 16u * tc + 8u * i + l;
    [[unroll]] for (uint c = 0; c < C8; ++c)
      [[unroll]] for (uint r = 0; r < 8; ++r) {
        const uint o = 16u * to + 8u * c + ((l + r) & 7u);
        if (ch < p.cin && o < p.cout) part[base + ch * p.cout + o] = acc[i][c][r];
      }
  }
}
