// General matrix multiply with a fused epilogue, f32:
//   C = act(alpha * op(A) * op(B) + beta * C + bias),   op(X) = X or X^T,
// op(A) is M x K, op(B) is K x N, C is M x N, bias (optional) has N values added to every row.
// All tensors are rank-2, row-major. With beta == 0, C is not read (it may hold anything).
//
// Two formulations, picked by ctx.cpu_kernels():
//  - CPU devices (lavapipe): the operands are packed by shaders/gemm/pack into a lane-interleaved layout
//    and multiplied by the subgroup-rotation kernel shaders/gemm/rotate (needs 8-lane subgroups; the
//    required subgroup size is requested where the device allows it, otherwise the GPU kernel is used).
//    Where K is a multiple of the tile's k-unroll, an operand stored with k contiguous (A, or B stored
//    N x K) is read as stored instead when few tiles re-read it (kUnpackedMaxReuse): the kernel runs
//    slower on unpacked rows, which pays where packing costs more than that.
//    The register tile is chosen per shape (GemmTile, gemm_rotate_tiles): 32x32 where N fills it.
//    Problems too small for packing to pay off take shaders/gemm/direct instead: one dispatch straight
//    from the unpacked operands (direct_vec4 where both operands can be read 4 floats at a time), up
//    to the crossovers measured on lavapipe (kDirectGemmMaxFlops, kDirectVec4GemmMaxFlops).
//  - GPUs: the shared-memory tiled kernel shaders/gemm/tiled, straight from A and B.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "engine/ops/activation.h"
#include "engine/tensor.h"

namespace uniplane::ops {

// Which CPU formulation gemm() takes; tests and benchmarks force one, everything else leaves `automatic`
// (on GPU contexts only `direct` changes anything).
enum class GemmPath { automatic, packed, direct };

// The rotation kernel's register tile (CPU devices): 8*tm rows x 8*c8 columns of C per subgroup, k unrolled
// by ku. All zero: chosen per problem from gemm_rotate_tiles() by a cost model (padding, measured speed,
// load balance). Tests and benchmarks force one; any tm, c8 >= 1 and ku a multiple of 4 is valid.
struct GemmTile {
  uint32_t tm = 0, c8 = 0, ku = 0;
  bool automatic() const { return tm == 0 && c8 == 0 && ku == 0; }
};
// The tiles the automatic choice takes from, with their kernel speed on lavapipe at 1024^3 (GFLOP/s).
struct GemmTileSpeed {
  GemmTile tile;
  double gflops;
};
const std::vector<GemmTileSpeed>& gemm_rotate_tiles();

struct GemmOptions {
  bool trans_a = false;  // A is stored K x M
  bool trans_b = false;  // B is stored N x K
  float alpha = 1.0f;
  float beta = 0.0f;
  Tensor bias;  // optional: N values
  Activation activation = Activation::none;
  // Largest packed operand chunk in bytes for the CPU kernel; 0: the device's binding limits. Operands
  // whose packed form is larger are processed in row/column chunks (smaller values exercise that).
  uint64_t max_packed_bytes = 0;
  GemmPath path = GemmPath::automatic;
  GemmTile tile;  // the rotation kernel's tile; automatic unless forced
};

// The largest problems (2*M*N*K) that `automatic` sends to the direct kernels on CPU devices: the
// scalar one (e.g. 96^3 = 1.8e6 is even with pack + rotate on lavapipe) and the vec4 one (160^3 =
// 8.2e6 is even; 128^3 = 4.2e6 takes 0.40 ms direct vs 0.7 ms packed).
inline constexpr double kDirectGemmMaxFlops = 1.5e6;
inline constexpr double kDirectVec4GemmMaxFlops = 6e6;
// The rotation kernel reads a k-contiguous A unpacked when N <= this (B stored N x K when M <= this).
// Measured on lavapipe with the 32x32 ku8 tile, M = K = 1024 (wall ms, unpacked vs packed): N = 256
// 7.1 vs 8.4, N = 512 13.6 vs 13.7, N = 768 25.3 vs 19.5 (the unpacked kernel slows down past 512).
inline constexpr int64_t kUnpackedMaxReuse = 512;

// Which kernel gemm() uses on this context ("rotate" or "tiled"), for benchmarks and reports.
std::string gemm_kernel_name(vk::Context& ctx);
// The kernel and its tile that gemm() runs for one problem size, e.g. "rotate 32x32 rows x cols/subgroup,
// ku8" or "tiled 64x64x16 4x4"; `path` and `tile` as in GemmOptions.
std::string gemm_describe(vk::Context& ctx, int64_t m, int64_t n, int64_t k,
                          GemmPath path = GemmPath::automatic, const GemmTile& tile = {});

void gemm(vk::Recorder& rec, const Tensor& a, const Tensor& b, const Tensor& c,
          const GemmOptions& options = {});

// The implicit-operand form (convolutions as implicit GEMM): op(A), m x k, is never stored; pack_a writes
// rows [row0, row0 + rows) of it straight into the rotation kernel's packed layout `packed` (rgba32f
// texels, whole 8-row blocks: texel (rb * k4 + q) * 8 + lane holds k = 4q..4q+3 of row rb * 8 + lane,
// zero at rows >= `rows` and k >= K; see shaders/gemm/pack.comp). Only where gemm_accepts_packed_a.
using GemmPackA =
    std::function<void(vk::Recorder& rec, uint32_t row0, uint32_t rows, uint32_t k4, const Tensor& packed)>;
bool gemm_accepts_packed_a(vk::Context& ctx, int64_t k);
void gemm_packed_a(vk::Recorder& rec, int64_t m, int64_t k, const GemmPackA& pack_a, const Tensor& b,
                   const Tensor& c, const GemmOptions& options = {});

}  // namespace uniplane::ops
