#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// Packs `rows` rows of a GEMM operand into the lane-interleaved layout of the subgroup-rotation kernel
// (gemm/rotate): texel t = (rb * k4 + q) * 8 + lane holds elements k = 4q..4q+3 of row rb * 8 + lane,
// i.e. [row_blocks][k4][8 lanes][4]. Rows at or past `rows` and k at or past `k` are zero, so the kernel
// needs no bounds checks. Transposes are absorbed here:
//   K_CONTIGUOUS = true:  element (row, k) is src[(row0 + row) * ld + k]   (A, or B^T stored N x K)
//   K_CONTIGUOUS = false: element (row, k) is src[k * ld + row0 + row]     (A^T stored K x M, or B)
// VEC4 (ld and row0 multiples of 4, src bound as rgba32f) reads whole texels:
//  - k contiguous: one whole 128-byte texel row q of a block per invocation (one texel of each of its
//    8 rows); consecutive invocations take consecutive q, so a subgroup reads 128 contiguous bytes of
//    each row and writes 1 KiB in a row.
//  - otherwise (transposing): T squares of 4 k x 4 rows per invocation (one texel per k), stored
//    transposed as the texels of 4 lanes. Invocation x takes rows 4x..4x+3, so the 8 lanes of a
//    subgroup fetch 128 contiguous bytes of a k row (the former layout, 2 texels of 4 k rows per
//    subgroup, used half of every cache line and fetched each line twice).
// Without VEC4, src is r32f, one element per fetch.
// The output is an rgba32f image buffer: image stores are cheap scatters on llvmpipe, SSBO vec4 stores
// with per-lane addresses are not (research/lavapipe-perf.md).
// Padding is branch-free: selects, not masked fetches and stores under an `if` (slower on llvmpipe).
// Grid: scalar and k-contiguous paths: x covers one 8-row block (k4 * 8 invocations, or k4), y the
// row blocks (no integer division per lane, which llvmpipe scalarises). Transposing path: x covers
// the 2 * blocks texel columns, y the k4 / T groups of T squares.
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const bool K_CONTIGUOUS = true;
layout(constant_id = 2) const bool VEC4 = false;
layout(constant_id = 3) const uint T = 4;  // transposing VEC4 path: 4x4 squares (along k) per invocation
// false: no padding anywhere (rows = 8 * blocks, k = 4 * k4, k4 a multiple of T), so the VEC4 paths run
// without the selects and masks that cost llvmpipe a fifth of the pack's time.
layout(constant_id = 4) const bool PADDED = true;
layout(binding = 0) uniform samplerBuffer src;  // r32f, or rgba32f with VEC4
layout(binding = 1, rgba32f) uniform writeonly imageBuffer packed;
layout(push_constant) uniform Push {
  uint k4;      // packed K / 4 (K padded up to the kernel's k-unroll)
  uint rows;    // valid rows
  uint k;       // valid K
  uint row0;    // first source row of this chunk
  uint ld;      // source leading dimension (elements)
  uint blocks;  // 8-row blocks of `packed` (rows past `rows` are zero)
} p;

float element(uint row, uint k) {
  if (row >= p.rows || k >= p.k) return 0.0;
  const uint i = K_CONTIGUOUS ? (p.row0 + row) * p.ld + k : k * p.ld + p.row0 + row;
  return texelFetch(src, int(i)).x;
}

// Components c of texel v where k + c >= p.k (K padding) set to zero.
vec4 mask_k(vec4 v, uint k) {
  return mix(vec4(0.0), v, lessThan(uvec4(k) + uvec4(0u, 1u, 2u, 3u), uvec4(p.k)));
}

void main() {
  const uint x = gl_GlobalInvocationID.x;
  const uint block = gl_WorkGroupID.y;
  if (!VEC4) {
    if (x >= p.k4 * 8u) return;  // x = q * 8 + lane
    const uint row = block * 8u + (x & 7u);
    const uint k = (x >> 3) * 4u;
    imageStore(packed, int(block * p.k4 * 8u + x),
               vec4(element(row, k), element(row, k + 1u), element(row, k + 2u), element(row, k + 3u)));
  } else if (K_CONTIGUOUS) {
    // x = q: the whole 128-byte texel row q of the block (its 8 rows' k = 4q..4q+3), one texel fetch per
    // row; the 8 lanes of a subgroup read 128 contiguous bytes of each row and write 1 KiB in a row.
    const uint q = x;
    if (q >= p.k4) return;
    const uint k = q * 4u, base = (block * p.k4 + q) * 8u, at = (p.row0 + block * 8u) * (p.ld / 4u) + q;
    // Branch-free padding: invalid texels fetch texel 0 and are zeroed by selects (masked fetches
    // and stores under an `if` cost llvmpipe more than the copy itself).
    const uvec4 kk = uvec4(k) + uvec4(0u, 1u, 2u, 3u);
    [[unroll]] for (uint lane = 0u; lane < 8u; ++lane) {
      if (!PADDED) {
        imageStore(packed, int(base + lane), texelFetch(src, int(at + lane * (p.ld / 4u))));
      } else {
        const bool valid = block * 8u + lane < p.rows && k < p.k;
        const vec4 v = texelFetch(src, int(valid ? at + lane * (p.ld / 4u) : 0u));
        imageStore(packed, int(base + lane), mix(vec4(0.0), v, lessThan(kk, uvec4(valid ? p.k : 0u))));
      }
    }
  } else {
    const uint c4 = x;  // texel column: rows 4 * c4 .. 4 * c4 + 3
    if (c4 >= p.blocks * 2u) return;
    const uint r = c4 * 4u;
    const uint col = (p.row0 + r) / 4u, ld4 = p.ld / 4u;
    // Lanes 4h..4h+3 of block c4 / 2 hold rows r..r+3.
    const uint lane0 = (c4 >> 1) * p.k4 * 8u + (c4 & 1u) * 4u;
    [[unroll]] for (uint s = 0u; s < T; ++s) {
      const uint q = gl_GlobalInvocationID.y * T + s;
      if (!PADDED || q < p.k4) {
        const uint k = q * 4u;
        vec4 t[4];
        // Branch-free padding, as above.
        [[unroll]] for (uint i = 0u; i < 4u; ++i) {
          // The square's first row is valid and row0 + r, ld are multiples of 4: the texel stays in
          // row k + i.
          const bool valid = !PADDED || (r < p.rows && k + i < p.k);
          t[i] = texelFetch(src, int(valid ? (k + i) * ld4 + col : 0u));
          if (PADDED) t[i] = valid ? t[i] : vec4(0.0);
        }
        [[unroll]] for (uint j = 0u; j < 4u; ++j) {
          // Rows past `rows` inside a partly valid square read the next elements of their k row: zero them.
          const vec4 v = vec4(t[0][j], t[1][j], t[2][j], t[3][j]);
          imageStore(packed, int(lane0 + q * 8u + j), !PADDED || r + j < p.rows ? v : vec4(0.0));
        }
      }
    }
  }
}
