#include "engine/ops/gemm.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <thread>

#include "engine/ops/op_util.h"
#include "engine/ops/rows.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline_cache.h"

namespace uniplane::ops {

namespace {

constexpr const char* kOp = "gemm";
constexpr uint32_t kLanes = 8;  // the rotation kernel's subgroup size and packing interleave
// 4 subgroups per workgroup: its 64 rows of packed A (256 KiB at K = 1024) stay in a core's L2 while
// the workgroups along x stream B; finer workgroups also balance better on a loaded machine.
constexpr uint32_t kRotateWG = 32;

struct Dims {
  uint32_t m, n, k;
};

using RotateTile = GemmTile;

// Tiles with more than 32 accumulators (8-lane vectors) run their multiply-adds accumulator-major
// (shaders/gemm/rotate ACC_MAJOR): their accumulators live on the stack, and that order loads and
// stores each once per loop iteration instead of once per multiply-add.
bool acc_major(const RotateTile& t) {
  return t.tm * t.c8 * 8 > 32;
}

struct RotatePush {
  uint32_t rows, cols, n, k4, row0, col0;
  float alpha, beta;
  uint32_t has_bias;
  uint32_t a_ld4, b_ld4;  // texels per row of A / B^T where the kernel reads them unpacked
};
struct PackPush {
  uint32_t k4, rows, k, row0, ld, blocks;
};
constexpr uint32_t kPackWG = 64;
constexpr uint32_t kPackSquares = 4;  // transposing pack: 4x4 squares per invocation
struct TiledPush {
  uint32_t m, n, k;
  float alpha, beta;
  uint32_t act, has_bias;
};

std::string shape_of(const Tensor& t) {
  return "'" + t.name() + "' (" + shape_string(t.shape()) + ")";
}

bool overlaps(const Tensor& x, const Tensor& y) {
  return x.buffer() == y.buffer() && x.offset() < y.offset() + y.bytes() &&
         y.offset() < x.offset() + x.bytes();
}

Dims check_shapes(const Tensor& a, const Tensor& b, const Tensor& c, const GemmOptions& o) {
  for (const Tensor* t : {&a, &b, &c}) {
    require(t->defined(), kOp, "an operand is undefined");
    require_dtype(*t, DType::f32, kOp);
    require(t->rank() == 2, kOp, "tensor " + shape_of(*t) + " must be rank 2 (row-major matrix)");
  }
  const int64_t m = o.trans_a ? a.dim(1) : a.dim(0), ka = o.trans_a ? a.dim(0) : a.dim(1);
  const int64_t kb = o.trans_b ? b.dim(1) : b.dim(0), n = o.trans_b ? b.dim(0) : b.dim(1);
  const std::string ops =
      std::string("op(A) = ") + (o.trans_a ? "A^T" : "A") + ", op(B) = " + (o.trans_b ? "B^T" : "B");
  require(ka == kb, kOp,
          "inner dimensions differ: A " + shape_of(a) + ", B " + shape_of(b) + " with " + ops +
              " give K = " + std::to_string(ka) + " vs " + std::to_string(kb));
  require(c.dim(0) == m && c.dim(1) == n, kOp,
          "C " + shape_of(c) + " must be " + std::to_string(m) + "x" + std::to_string(n) + " for A " +
              shape_of(a) + ", B " + shape_of(b) + " with " + ops);
  require(m >= 1 && n >= 1 && ka >= 1, kOp, "M, N and K must all be at least 1");
  if (o.bias.defined()) {
    require_dtype(o.bias, DType::f32, kOp);
    require(o.bias.numel() == n, kOp,
            "bias " + shape_of(o.bias) + " must have N = " + std::to_string(n) + " values");
  }
  require(!overlaps(c, a) && !overlaps(c, b) && !(o.bias.defined() && overlaps(c, o.bias)), kOp,
          "C " + shape_of(c) + " overlaps an input; the output must not alias A, B or the bias");
  return {checked_u32(m, kOp, "M"), checked_u32(n, kOp, "N"), checked_u32(ka, kOp, "K")};
}

vk::OpStats stats_of(const Dims& d, const GemmOptions& o) {
  const double mn = double(d.m) * d.n;
  double epilogue = mn;  // alpha
  if (o.beta != 0.0f) epilogue += 2 * mn;
  if (o.bias.defined()) epilogue += mn;
  if (o.activation != Activation::none) epilogue += mn;
  const double bytes = 4.0 * (double(d.m) * d.k + double(d.k) * d.n + mn * (o.beta != 0.0f ? 2 : 1) +
                              (o.bias.defined() ? d.n : 0));
  std::string shape = std::to_string(d.m) + "x" + std::to_string(d.n) + "x" + std::to_string(d.k) + " " +
                      (o.trans_a ? "t" : "n") + (o.trans_b ? "t" : "n");
  return {kOp, std::move(shape), 2.0 * mn * d.k + epilogue, bytes};
}

// The rotation kernel needs exactly 8-lane subgroups and subgroupShuffle: either the device's subgroups
// are 8 wide, or it lets a pipeline require 8.
bool rotate_supported(const vk::DeviceCaps& caps) {
  if (!caps.subgroup_basic || !caps.subgroup_shuffle || caps.max_workgroup_invocations < kRotateWG)
    return false;
  if (caps.subgroup_size_control) return caps.min_subgroup_size <= kLanes && kLanes <= caps.max_subgroup_size;
  return caps.subgroup_size == kLanes;
}

uint32_t round_up(uint32_t v, uint32_t m);

// The workers a CPU device runs workgroups on (lavapipe: one per core by default).
uint32_t cpu_workers() {
  return std::max(1u, std::thread::hardware_concurrency());
}

// Estimated time of one tile for a problem: its padded work at its measured speed, times the idle
// share of the last round of workgroups over the device's workers.
double tile_cost(const GemmTileSpeed& s, const Dims& d) {
  const RotateTile& t = s.tile;
  const double rows = round_up(d.m, kLanes * t.tm), cols = round_up(d.n, kLanes * t.c8);
  const double work = rows * cols * round_up(d.k, t.ku);
  const double groups = std::ceil(rows / (kLanes * t.tm * (kRotateWG / kLanes))) * (cols / (kLanes * t.c8));
  const double workers = cpu_workers();
  return work / s.gflops * (std::ceil(groups / workers) * workers / groups);
}

RotateTile choose_tile(const Dims& d, const GemmTile& forced) {
  if (!forced.automatic()) {
    require(forced.tm >= 1 && forced.c8 >= 1 && forced.ku >= 4 && forced.ku % 4 == 0, kOp,
            "a forced rotation tile needs tm, c8 >= 1 and ku a multiple of 4 (got " +
                std::to_string(forced.tm) + ", " + std::to_string(forced.c8) + ", " +
                std::to_string(forced.ku) + ")");
    return forced;
  }
  const auto& tiles = gemm_rotate_tiles();
  const GemmTileSpeed* best = &tiles.front();
  for (const GemmTileSpeed& s : tiles)
    if (tile_cost(s, d) < tile_cost(*best, d)) best = &s;
  return best->tile;
}

uint32_t round_up(uint32_t v, uint32_t m) {
  return (v + m - 1) / m * m;
}

// Packs rows [row0, row0 + rows) of an operand into `packed` ([rows/8][k4][8][4], zero padded). Reads
// whole rgba32f texels where the layout allows (ld, row0 and the view's offset 16-byte aligned).
// `operand` ("A" or "B") names the dispatch in profiles.
void pack(vk::Recorder& rec, const char* operand, const Tensor& src, bool k_contiguous, uint32_t row0,
          uint32_t rows, uint32_t k, uint32_t ld, uint32_t k4, const Tensor& packed) {
  vk::Context& ctx = src.context();
  const uint32_t blocks = uint32_t(packed.numel() / (4 * 8 * k4));
  const PackPush push{k4, rows, k, row0, ld, blocks};
  const bool vec4 = ld % 4 == 0 && row0 % 4 == 0 && src.offset() % 16 == 0;
  const uint32_t squares = kPackSquares;
  // Without padding anywhere the texel paths skip their selects and masks (a fifth of their time).
  const bool padded = !vec4 || rows != blocks * kLanes || k != k4 * 4 || k4 % squares != 0;
  // Scalar and k-contiguous paths: x over the texel rows q of an 8-row block, y over blocks. Transposing
  // vec4 path: x over texel columns (4 rows each), y over groups of `squares` 4x4 squares along k.
  using Grid = std::array<uint32_t, 3>;
  // Workgroups no wider along x than that needs, split evenly (llvmpipe runs their idle subgroups
  // anyway: a 40-row transposing pack is 10 texel columns).
  const uint32_t x_items = !vec4 ? k4 * 8 : k_contiguous ? k4 : blocks * 2;
  const uint32_t local = round_up(div_up(x_items, div_up(x_items, kPackWG)), 8);  // <= kPackWG, even split
  const Grid grid = !vec4 || k_contiguous ? Grid{div_up(x_items, local), blocks, 1}
                                          : Grid{div_up(x_items, local), div_up(k4, squares), 1};
  const vk::Pipeline& pl = ctx.pipelines().get("gemm/pack", vk::SpecConstants()
                                                                .set(0, local)
                                                                .set_bool(1, k_contiguous)
                                                                .set_bool(2, vec4)
                                                                .set(3, squares)
                                                                .set_bool(4, padded));
  rec.dispatch(
      pl,
      {src.arg(vec4 ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_R32_SFLOAT),
       packed.arg(VK_FORMAT_R32G32B32A32_SFLOAT)},
      push, grid,
      {"gemm_pack",
       std::string(operand) + " " + std::to_string(rows) + "x" + std::to_string(k) + (vec4 ? " vec4" : "") +
           (padded ? "" : " unpadded") + (k_contiguous ? "" : " transposing"),
       0, 4.0 * (double(rows) * k + double(packed.numel()))});
}

// Whether the rotation kernel reads a k-contiguous operand (rows of A, or rows of B^T stored N x K)
// straight from its storage instead of a packed copy: rgba32f texels of k = 4q..4q+3 per row, no K
// padding (K a multiple of the k-unroll). Each fetch then touches 8 cache lines instead of 2 (and rows
// 4 KiB apart share cache sets), so the kernel is slower: only where `reuse` (how many columns of C, or
// rows, re-read the operand) is small enough that packing costs more (kUnpackedMaxReuse).
bool reads_unpacked(const Tensor& x, bool k_contiguous, uint32_t reuse, const Dims& d, const RotateTile& t) {
  return k_contiguous && reuse <= kUnpackedMaxReuse && d.k % t.ku == 0 && x.offset() % 16 == 0 &&
         uint64_t(x.numel()) / 4 <= x.context().caps().max_texel_buffer_elements;
}

// `a_rows`: A itself (rows of op(A), k contiguous, reads_unpacked), read unpacked; else pack_a packs A.
void gemm_rotate(vk::Recorder& rec, const GemmPackA& pack_a, const Tensor& b, const Tensor& c,
                 const GemmOptions& o, const Dims& d, const RotateTile& t, const Tensor* a_rows = nullptr) {
  vk::Context& ctx = c.context();
  const vk::DeviceCaps& caps = ctx.caps();
  const uint32_t k4 = round_up(d.k, t.ku) / 4;
  const bool b_rows = reads_unpacked(b, o.trans_b, d.m, d, t);
  const uint32_t row_unit = kLanes * t.tm, col_unit = kLanes * t.c8;
  // Each packed chunk must fit one storage-buffer binding (written by the pack shader) and one texel view.
  uint64_t limit =
      std::min<uint64_t>(caps.max_storage_buffer_range, uint64_t(caps.max_texel_buffer_elements) * 16);
  if (o.max_packed_bytes) limit = std::min(limit, o.max_packed_bytes);
  const uint64_t unit_bytes_a = uint64_t(row_unit) * k4 * 16, unit_bytes_b = uint64_t(col_unit) * k4 * 16;
  const uint32_t rows_per_chunk =
      uint32_t(std::clamp<uint64_t>(limit / unit_bytes_a, 1, (d.m + row_unit - 1) / row_unit)) * row_unit;
  const uint32_t cols_per_chunk =
      uint32_t(std::clamp<uint64_t>(limit / unit_bytes_b, 1, (d.n + col_unit - 1) / col_unit)) * col_unit;

  vk::PipelineRequest req{"gemm/rotate", vk::SpecConstants()
                                             .set(0, kRotateWG)
                                             .set(1, t.tm)
                                             .set(2, t.c8)
                                             .set(3, t.ku)
                                             .set_bool(4, a_rows != nullptr)
                                             .set_bool(5, b_rows)
                                             .set_bool(6, acc_major(t))
                                             .set(7, uint32_t(o.activation))
                                             .set_bool(8, o.beta != 0.0f)};
  if (caps.subgroup_size_control) {
    req.required_subgroup_size = kLanes;
    req.full_subgroups = true;
  }
  const vk::Pipeline& pl = ctx.pipelines().get(req);
  const vk::OpStats total = stats_of(d, o);

  for (uint32_t col0 = 0; col0 < d.n; col0 += cols_per_chunk) {
    const uint32_t cols = std::min(cols_per_chunk, d.n - col0);
    const uint32_t col_blocks = (cols + col_unit - 1) / col_unit;
    // Rows of B^T are columns of op(B): contiguous in k when B is stored N x K.
    const Tensor bp =
        b_rows ? b
               : Tensor::empty(ctx, {int64_t(col_blocks) * col_unit * k4 * 4}, DType::f32, "gemm.b_packed");
    if (!b_rows) pack(rec, "B", b, o.trans_b, col0, cols, d.k, o.trans_b ? d.k : d.n, k4, bp);
    for (uint32_t row0 = 0; row0 < d.m; row0 += rows_per_chunk) {
      const uint32_t rows = std::min(rows_per_chunk, d.m - row0);
      const uint32_t row_blocks = (rows + row_unit - 1) / row_unit;
      const Tensor ap =
          a_rows ? *a_rows
                 : Tensor::empty(ctx, {int64_t(row_blocks) * row_unit * k4 * 4}, DType::f32, "gemm.a_packed");
      if (!a_rows) pack_a(rec, row0, rows, k4, ap);
      const RotatePush push{
          rows,    cols, d.n, k4, row0, col0, o.alpha, o.beta, o.bias.defined() ? 1u : 0u,
          d.k / 4,  // unpacked rows of A and B^T: K (a multiple of the k-unroll) floats each
          d.k / 4};
      const uint32_t subgroups = kRotateWG / kLanes;
      vk::OpStats s = total;
      const double share = double(rows) * cols / (double(d.m) * d.n);
      s.flops *= share;
      s.bytes *= share;
      const Tensor& bias = o.bias.defined() ? o.bias : ap;
      rec.dispatch(pl,
                   {ap.arg(VK_FORMAT_R32G32B32A32_SFLOAT), bp.arg(VK_FORMAT_R32G32B32A32_SFLOAT),
                    bias.arg(VK_FORMAT_R32_SFLOAT), c.arg()},
                   push, {col_blocks, (row_blocks + subgroups - 1) / subgroups, 1}, std::move(s));
    }
  }
}

struct DirectPush {
  uint32_t m, n, k, col_tiles, tiles;
  float alpha, beta;
  uint32_t has_bias;
};
constexpr uint32_t kDirectWG = 32;
constexpr uint32_t kDirectMinTiles = 64;  // 2 workgroups: both cores busy

struct DirectTile {
  uint32_t tm, tn;
};

// Up to 4x4 outputs per invocation (fewer fetches per FMA), halved while that leaves fewer than
// kDirectMinTiles invocations; columns no wider than N.
DirectTile direct_tile(uint32_t m, uint32_t n) {
  DirectTile t{4, n >= 4 ? 4u : n >= 2 ? 2u : 1u};
  auto tiles = [&] { return uint64_t(div_up(m, t.tm)) * div_up(n, t.tn); };
  while (tiles() < kDirectMinTiles && (t.tm > 1 || t.tn > 1)) {
    if (t.tm >= t.tn)
      t.tm /= 2;
    else
      t.tn /= 2;
  }
  return t;
}

// How gemm/direct_vec4 can read an operand: 0 (it cannot: the scalar kernel), 1 along k, 2 along the
// tile (4 rows of A or 4 columns of B). `k_major`: the operand is stored with k as its row index.
uint32_t vec4_mode(const Tensor& x, bool k_major, uint32_t k, uint32_t tile, uint32_t extent,
                   uint64_t max_texels) {
  if (x.offset() % 16 != 0 || uint64_t(x.numel()) / 4 > max_texels) return 0;
  if (!k_major) return k % 4 == 0 ? 1 : 0;
  return tile == 4 && extent % 4 == 0 ? 2 : 0;
}

struct DirectPlan {
  DirectTile tile;
  uint32_t va = 0, vb = 0;  // vec4_mode of A and B; both non-zero: gemm/direct_vec4
  bool vec4() const { return va != 0 && vb != 0; }
};

DirectPlan direct_plan(vk::Context& ctx, const Tensor& a, const Tensor& b, const GemmOptions& o,
                       const Dims& d) {
  DirectPlan p{direct_tile(d.m, d.n)};
  const uint64_t texels = ctx.caps().max_texel_buffer_elements;
  p.va = vec4_mode(a, o.trans_a, d.k, p.tile.tm, d.m, texels);
  p.vb = vec4_mode(b, !o.trans_b, d.k, p.tile.tn, d.n, texels);
  return p;
}

void gemm_direct(vk::Recorder& rec, const Tensor& a, const Tensor& b, const Tensor& c, const GemmOptions& o,
                 const Dims& d) {
  vk::Context& ctx = a.context();
  const DirectPlan plan = direct_plan(ctx, a, b, o, d);
  const DirectTile t = plan.tile;
  const uint32_t va = plan.va, vb = plan.vb;
  const bool vec4 = plan.vec4();
  vk::SpecConstants sc;
  sc.set(0, kDirectWG).set(1, t.tm).set(2, t.tn);
  if (vec4)
    sc.set(3, va).set(4, vb);
  else
    sc.set_bool(3, o.trans_a).set_bool(4, o.trans_b);
  sc.set(5, uint32_t(o.activation)).set_bool(6, o.beta != 0.0f);
  const vk::Pipeline& pl = ctx.pipelines().get(vec4 ? "gemm/direct_vec4" : "gemm/direct", sc);
  const uint32_t col_tiles = div_up(d.n, t.tn);
  const uint32_t tiles = checked_u32(int64_t(col_tiles) * div_up(d.m, t.tm), kOp, "direct tiles");
  const DirectPush push{d.m, d.n, d.k, col_tiles, tiles, o.alpha, o.beta, o.bias.defined() ? 1u : 0u};
  const Tensor& bias = o.bias.defined() ? o.bias : a;
  const VkFormat f = vec4 ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_R32_SFLOAT;
  vk::OpStats stats = stats_of(d, o);
  if (vec4) stats.shape += " vec4";
  rec.dispatch(pl, {a.arg(f), b.arg(f), bias.arg(VK_FORMAT_R32_SFLOAT), c.arg()}, push,
               {div_up(tiles, kDirectWG), 1, 1}, std::move(stats));
}

// The direct kernel reads A and B as r32f texel buffers and runs K loop iterations per invocation.
bool direct_possible(vk::Context& ctx, const Tensor& a, const Tensor& b, const Dims& d) {
  const uint64_t texels = ctx.caps().max_texel_buffer_elements;
  return uint64_t(a.numel()) <= texels && uint64_t(b.numel()) <= texels &&
         uint64_t(d.k) + 64 <= loop_iteration_limit(ctx.caps());
}

uint32_t tiled_tm(vk::Context& ctx) {
  return ctx.caps().max_workgroup_invocations >= 256 ? 4 : 8;  // 256 or 128 threads
}

void gemm_tiled(vk::Recorder& rec, const Tensor& a, const Tensor& b, const Tensor& c, const GemmOptions& o,
                const Dims& d) {
  vk::Context& ctx = a.context();
  constexpr uint32_t bm = 64, bn = 64, bk = 16, tn = 4;
  const uint32_t tm = tiled_tm(ctx);
  const vk::Pipeline& pl = ctx.pipelines().get("gemm/tiled", vk::SpecConstants()
                                                                 .set(0, (bm / tm) * (bn / tn))
                                                                 .set(1, bm)
                                                                 .set(2, bn)
                                                                 .set(3, bk)
                                                                 .set(4, tm)
                                                                 .set(5, tn)
                                                                 .set_bool(6, o.trans_a)
                                                                 .set_bool(7, o.trans_b));
  const TiledPush push{d.m, d.n, d.k, o.alpha, o.beta, uint32_t(o.activation), o.bias.defined() ? 1u : 0u};
  const Tensor& bias = o.bias.defined() ? o.bias : a;
  rec.dispatch(pl, {a.arg(), b.arg(), bias.arg(), c.arg()}, push, {div_up(d.m, bm), div_up(d.n, bn), 1},
               stats_of(d, o));
}

// llvmpipe silently ends a loop once an invocation ran 65535 iterations in all (engine/ops/rows.h).
void require_loop_iterations(vk::Context& ctx, uint64_t iterations, const Dims& d) {
  const uint64_t limit = loop_iteration_limit(ctx.caps());
  require(iterations + 64 <= limit, kOp,
          "K = " + std::to_string(d.k) + " needs " + std::to_string(iterations) +
              " loop iterations per invocation, more than device '" + ctx.caps().name + "' runs (" +
              std::to_string(limit) + "); split K into accumulating GEMMs (beta = 1)");
}

bool use_rotate(vk::Context& ctx) {
  return ctx.cpu_kernels() && rotate_supported(ctx.caps());
}

}  // namespace

std::string gemm_kernel_name(vk::Context& ctx) {
  return use_rotate(ctx) ? "rotate" : "tiled";
}

const std::vector<GemmTileSpeed>& gemm_rotate_tiles() {
  // Kernel-only speeds from `uniplane bench gemm --tile ...` on lavapipe (2 Zen 5 cores), quiet machine.
  static const std::vector<GemmTileSpeed> tiles{
      {{4, 4, 8}, 97}, {{4, 2, 8}, 91}, {{2, 2, 16}, 84}, {{4, 1, 8}, 76}, {{2, 1, 16}, 66}};
  return tiles;
}

std::string gemm_describe(vk::Context& ctx, int64_t m, int64_t n, int64_t k, GemmPath path,
                          const GemmTile& tile) {
  const double flops = 2.0 * double(m) * double(n) * double(k);
  auto direct = [&](const std::string& note) {
    const DirectTile t = direct_tile(uint32_t(m), uint32_t(n));
    return "direct " + std::to_string(t.tm) + "x" + std::to_string(t.tn) + " per invocation" + note;
  };
  if (path == GemmPath::direct) return direct("");
  if (!use_rotate(ctx)) return "tiled 64x64x16 " + std::string(tiled_tm(ctx) == 4 ? "4x4" : "8x4");
  if (path == GemmPath::automatic && flops <= kDirectVec4GemmMaxFlops)
    return direct(flops <= kDirectGemmMaxFlops ? "" : " (where both operands take vec4 loads, else rotate)");
  const RotateTile t = choose_tile({uint32_t(m), uint32_t(n), uint32_t(k)}, tile);
  return "rotate " + std::to_string(8 * t.tm) + "x" + std::to_string(8 * t.c8) + " rows x cols/subgroup, ku" +
         std::to_string(t.ku) + (acc_major(t) ? " accumulator-major" : "");
}

void gemm(vk::Recorder& rec, const Tensor& a, const Tensor& b, const Tensor& c, const GemmOptions& o) {
  const Dims d = check_shapes(a, b, c, o);
  vk::Context& ctx = c.context();
  if (o.path == GemmPath::direct) {
    require(direct_possible(ctx, a, b, d), kOp,
            "the direct kernel cannot take " + std::to_string(d.m) + "x" + std::to_string(d.n) + "x" +
                std::to_string(d.k) + " (texel-buffer or loop limits of device '" + ctx.caps().name + "')");
    return gemm_direct(rec, a, b, c, o, d);
  }
  if (use_rotate(ctx) && o.path == GemmPath::automatic && direct_possible(ctx, a, b, d)) {
    const double flops = 2.0 * double(d.m) * d.n * d.k;
    if (flops <= kDirectGemmMaxFlops ||
        (flops <= kDirectVec4GemmMaxFlops && direct_plan(ctx, a, b, o, d).vec4()))
      return gemm_direct(rec, a, b, c, o, d);
  }
  if (use_rotate(ctx)) {
    const RotateTile t = choose_tile(d, o.tile);
    // A single 8*tm-row block of packed A must fit one binding; absurd K falls back to the tiled kernel.
    const uint64_t block = uint64_t(kLanes) * std::max(t.tm, t.c8) * round_up(d.k, t.ku) * 4;
    if (block <= ctx.caps().max_storage_buffer_range) {
      require_loop_iterations(ctx, uint64_t(d.k) / t.ku + 1, d);  // one loop, over K
      const GemmPackA pack_a = [&](vk::Recorder& r, uint32_t row0, uint32_t rows, uint32_t k4,
                                   const Tensor& ap) {
        pack(r, "A", a, !o.trans_a, row0, rows, d.k, o.trans_a ? d.m : d.k, k4, ap);
      };
      return gemm_rotate(rec, pack_a, b, c, o, d, t, reads_unpacked(a, !o.trans_a, d.n, d, t) ? &a : nullptr);
    }
  }
  // Per k-step of 16: the step itself and the staging loops over the 64x16 tiles of A and B.
  const uint64_t wg = (64 / tiled_tm(ctx)) * (64 / 4);
  require_loop_iterations(ctx, (uint64_t(d.k) / 16 + 1) * (1 + 2 * (64 * 16) / wg), d);
  gemm_tiled(rec, a, b, c, o, d);
}

bool gemm_accepts_packed_a(vk::Context& ctx, int64_t k) {
  // The largest block any automatic tile packs: 8 * max(tm, c8) rows of K (padded to the tile's ku).
  uint64_t block = 0;
  for (const GemmTileSpeed& s : gemm_rotate_tiles())
    block =
        std::max<uint64_t>(block, uint64_t(kLanes) * std::max(s.tile.tm, s.tile.c8) *
                                      round_up(uint32_t(std::min<int64_t>(k, UINT32_MAX)), s.tile.ku) * 4);
  return use_rotate(ctx) && block <= ctx.caps().max_storage_buffer_range;
}

void gemm_packed_a(vk::Recorder& rec, int64_t m, int64_t k, const GemmPackA& pack_a, const Tensor& b,
                   const Tensor& c, const GemmOptions& o) {
  for (const Tensor* t : {&b, &c}) {
    require(t->defined(), kOp, "an operand is undefined");
    require_dtype(*t, DType::f32, kOp);
    require(t->rank() == 2, kOp, "tensor " + shape_of(*t) + " must be rank 2 (row-major matrix)");
  }
  require(!o.trans_a, kOp, "a packed A has no transpose");
  const int64_t kb = o.trans_b ? b.dim(1) : b.dim(0), n = o.trans_b ? b.dim(0) : b.dim(1);
  require(kb == k && c.dim(0) == m && c.dim(1) == n && m >= 1 && n >= 1 && k >= 1, kOp,
          "packed A (" + std::to_string(m) + "x" + std::to_string(k) + "), B " + shape_of(b) + " and C " +
              shape_of(c) + " do not fit C = A op(B)");
  if (o.bias.defined())
    require(o.bias.numel() == n && o.bias.dtype() == DType::f32, kOp,
            "bias " + shape_of(o.bias) + " must have N = " + std::to_string(n) + " f32 values");
  require(!overlaps(c, b) && !(o.bias.defined() && overlaps(c, o.bias)), kOp,
          "C " + shape_of(c) + " overlaps an input");
  vk::Context& ctx = c.context();
  require(gemm_accepts_packed_a(ctx, k), kOp, "this device does not use the packed (rotate) kernel");
  const Dims d{checked_u32(m, kOp, "M"), checked_u32(n, kOp, "N"), checked_u32(k, kOp, "K")};
  const RotateTile t = choose_tile(d, o.tile);
  require(uint64_t(kLanes) * std::max(t.tm, t.c8) * round_up(d.k, t.ku) * 4 <=
              ctx.caps().max_storage_buffer_range,
          kOp, "one 8*tm-row block of the forced tile's packed A exceeds the device's binding limit");
  require_loop_iterations(ctx, uint64_t(d.k) / t.ku + 1, d);
  gemm_rotate(rec, pack_a, b, c, o, d, t);
}

}  // namespace uniplane::ops
