#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
// C = act(alpha * A B + beta * C + bias) for CPU devices (lavapipe): the subgroup-rotation kernel of
// research/lavapipe-perf.md section 8. Needs subgroups of exactly 8 lanes (the host requests that size).
// One subgroup owns 8*TM rows and one workgroup column of 8*C8 columns of C; lane l holds rows 8i + l.
// Operands come packed by gemm/pack ([blocks][k4][8][4], zero padded): A as rows of A, B as rows of B^T,
// or, where k is contiguous in storage and K needs no padding, unpacked (A_ROWS, B_ROWS below).
// B values reach the other lanes by constant rotations, so
//   acc[i][c][r] = C[row 8i + l][col 8c + ((l + r) & 7)].
// No shared memory, no barriers, no SSBO loads in the loop; the epilogue is fused into the store.
// Grid: x = column blocks, y = row blocks, so consecutive workgroups (x varies fastest) reuse the same
// rows of packed A from cache while streaming B (B is read M / (8*TM*subgroups) times, A about once).
#include "activation.glsl"
layout(local_size_x_id = 0) in;          // a multiple of 8
layout(constant_id = 1) const uint TM = 2;   // 8-row groups per subgroup
layout(constant_id = 2) const uint C8 = 2;   // 8-column groups per workgroup column (TN = 8*C8)
layout(constant_id = 3) const uint KU = 16;  // k unroll, a multiple of 4
// A_ROWS / B_ROWS: the operand is not packed but read as stored, k contiguous (rows of A; rows of B^T,
// i.e. B stored N x K), a_ld4 / b_ld4 texels per row, K = 4 * k4. Lane l reads its own row; rows past
// the chunk's end repeat the last valid one (their results are not stored).
layout(constant_id = 4) const bool A_ROWS = false;
layout(constant_id = 5) const bool B_ROWS = false;
// The order of the multiply-adds within one loop iteration: k outermost (every accumulator takes one
// step at a time), or accumulator-major (see below). llvmpipe measured at 1024^3: k-major is better for
// the 2x16 tile (32 accumulators, about all of the 32 vector registers), accumulator-major for 4x16
// and 4x32 (64 and 128 accumulators, most of them spilled to the stack).
layout(constant_id = 6) const bool ACC_MAJOR = false;
// The epilogue's activation and whether it reads C (beta != 0) are specialization constants: llvmpipe
// runs every side of a branch on a push constant, so a runtime switch costs every activation's exp,
// tanh and division, and a C load, per output (1.8x on a 4800x80x40 GEMM).
layout(constant_id = 7) const uint ACT = 0u;
layout(constant_id = 8) const bool READ_C = false;
// Read as image buffers: llvmpipe inlines imageLoad, while texelFetch is a call that makes LLVM spill
// the accumulators around it (research/lavapipe-perf.md: 90.5 vs 87.5 GFLOP/s).
layout(binding = 0, rgba32f) uniform readonly imageBuffer a_packed;
layout(binding = 1, rgba32f) uniform readonly imageBuffer b_packed;
layout(binding = 2) uniform samplerBuffer bias;      // r32f, N values (any buffer when has_bias = 0)
layout(std430, binding = 3) buffer Out { float c_out[]; };
layout(push_constant) uniform Push {
  uint rows;   // valid rows of this chunk of C
  uint cols;   // valid columns of this chunk of C
  uint n;      // columns of C (= its leading dimension)
  uint k4;     // packed K / 4, a multiple of KU / 4
  uint row0;   // first row of C of this chunk (packed A starts there)
  uint col0;   // first column of C of this chunk (packed B starts there)
  float alpha;
  float beta;
  uint has_bias;
  uint a_ld4;  // A_ROWS: texels per row of A
  uint b_ld4;  // B_ROWS: texels per row of B^T
} p;

const uint Q = KU / 4;

void main() {
  const uint l = gl_SubgroupInvocationID;
  const uint sb = gl_WorkGroupID.y * gl_NumSubgroups + gl_SubgroupID;  // block of 8*TM rows
  if (sb * 8u * TM >= p.rows) return;                                   // uniform per subgroup
  const uint cb = gl_WorkGroupID.x;                                     // block of 8*C8 columns

  float acc[TM][C8][8];
  [[unroll]] for (uint i = 0; i < TM; ++i)
    [[unroll]] for (uint c = 0; c < C8; ++c)
      [[unroll]] for (uint r = 0; r < 8; ++r) acc[i][c][r] = 0.0;

  // Texel of k = 0 for each of the lane's rows of A and of B^T, and the texel step per 4 k.
  uint a_row[TM];
  [[unroll]] for (uint i = 0; i < TM; ++i)
    a_row[i] = A_ROWS ? (p.row0 + min(sb * 8u * TM + 8u * i + l, p.rows - 1u)) * p.a_ld4
                      : (sb * TM + i) * p.k4 * 8u + l;
  uint b_row[C8];
  [[unroll]] for (uint c = 0; c < C8; ++c)
    b_row[c] = B_ROWS ? (p.col0 + min((cb * C8 + c) * 8u + l, p.cols - 1u)) * p.b_ld4
                      : (cb * C8 + c) * p.k4 * 8u + l;
  const uint a_step = A_ROWS ? 1u : 8u, b_step = B_ROWS ? 1u : 8u;
  for (uint k = 0; k < p.k4; k += Q) {
    vec4 a[TM][Q];
    vec4 b[C8][Q];
    [[unroll]] for (uint i = 0; i < TM; ++i)
      [[unroll]] for (uint q = 0; q < Q; ++q)
        a[i][q] = imageLoad(a_packed, int(a_row[i] + (k + q) * a_step));
    [[unroll]] for (uint c = 0; c < C8; ++c)
      [[unroll]] for (uint q = 0; q < Q; ++q)
        b[c][q] = imageLoad(b_packed, int(b_row[c] + (k + q) * b_step));
    if (ACC_MAJOR) {
      // All KU steps of one rotation before the next: each accumulator is loaded and stored once per
      // loop iteration where the tile's accumulators do not fit the registers.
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

  // Bias for column 8c + l, rotated like B so each lane gets the columns it holds.
  float bias_l[C8];
  [[unroll]] for (uint c = 0; c < C8; ++c) {
    const uint col = p.col0 + (cb * C8 + c) * 8u + l;
    bias_l[c] = p.has_bias != 0u ? texelFetch(bias, int(min(col, p.n - 1u))).x : 0.0;
  }
  [[unroll]] for (uint c = 0; c < C8; ++c)
    [[unroll]] for (uint r = 0; r < 8; ++r) {
      const uint col = (cb * C8 + c) * 8u + ((l + r) & 7u);  // within the chunk
      const float bv = subgroupShuffle(bias_l[c], (l + r) & 7u);
      [[unroll]] for (uint i = 0; i < TM; ++i) {
        const uint row = sb * 8u * TM + 8u * i + l;
        if (row < p.rows && col < p.cols) {
          const uint idx = (p.row0 + row) * p.n + p.col0 + col;
          float v = p.alpha * acc[i][c][r] + bv;
          if (READ_C) v += p.beta * c_out[idx];
          c_out[idx] = apply_activation(v, ACT);
        }
      }
    }
}
