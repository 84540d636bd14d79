#include "engine/ops/sparse_voxels.h"

#include <algorithm>
#include <string>
#include <vector>

#include "engine/ops/basic.h"
#include "engine/ops/op_util.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline_cache.h"

namespace uniplane::ops {

namespace {

constexpr const char* kOp = "sparse_voxels";
constexpr VkFormat kIvec4 = VK_FORMAT_R32G32B32A32_SINT;
// Keys per radix block: one invocation counts and scatters a block serially (short loops, far under
// llvmpipe's loop limit), enough blocks to fill the device.
constexpr uint32_t kRadixBlock = 128;
constexpr uint32_t kDigits = 256;
// volume/exclusive_scan runs one workgroup of 256 serial chunks (2 loops over cells / 256 per
// invocation): stay well inside llvmpipe's 65535 loop iterations.
constexpr int64_t kMaxScanCells = int64_t(256) * 30000;

const vk::Pipeline& pipeline(vk::Context& ctx, const char* shader) {
  return ctx.pipelines().get(shader, vk::SpecConstants().set(0, kLocal1D));
}

void check_coords(const Tensor& coords, const char* what) {
  require(coords.defined() && coords.rank() == 2 && coords.dim(1) == 4, kOp,
          std::string(what) + " must be an (N, 4) i32 tensor");
  require_dtype(coords, DType::i32, kOp);
  require(coords.dim(0) < (int64_t(1) << 31), kOp, "2^31 or more voxels are not supported");
}

void scan(vk::Recorder& rec, const Tensor& counts, const Tensor& offsets, int64_t cells) {
  const struct { uint32_t cells; } sp{uint32_t(cells)};
  rec.dispatch(counts.context().pipelines().get("volume/exclusive_scan"), {counts.arg(), offsets.arg()}, sp,
               {1, 1, 1}, {"sparse_scan", std::to_string(cells), double(cells), 8.0 * double(cells)});
}

}  // namespace

uint64_t pack_voxel_key(int32_t x, int32_t y, int32_t z, int32_t b) {
  const uint64_t lo = uint64_t(uint32_t(x + 32768)) | (uint64_t(uint32_t(y + 32768)) << 16);
  const uint64_t hi = uint64_t(uint32_t(z + 32768)) | (uint64_t(uint32_t(b)) << 16);
  return lo | (hi << 32);
}

uint32_t voxel_slot_hash(uint64_t key) {
  const uint32_t lo = uint32_t(key), hi = uint32_t(key >> 32);
  uint32_t h = (lo * 0x9E3779B1u) ^ ((hi + 0x7F4A7C15u) * 0x85EBCA77u);
  h ^= h >> 15;
  h *= 0xC2B2AE3Du;
  h ^= h >> 13;
  return h;
}

SortedVoxels sort_unique(vk::Context& ctx, const Tensor& coords, int stride, int snap) {
  check_coords(coords, "sort_unique: coordinates");
  require(stride >= 1, kOp, "level stride must be >= 1");
  require(snap >= 1, kOp, "snap must be >= 1");
  const int64_t n = coords.dim(0);
  SortedVoxels out;
  out.set.stride = stride;
  if (n == 0) {
    out.set.coords = Tensor::empty(ctx, {0, 4}, DType::i32, "voxel_coords");
    out.inverse = Tensor::empty(ctx, {0}, DType::i32, "voxel_inverse");
    out.first = Tensor::empty(ctx, {0}, DType::i32, "voxel_first_row");
    return out;
  }
  const uint32_t blocks = div_up(uint64_t(n), kRadixBlock);
  const int64_t cells = int64_t(kDigits) * blocks;
  require(cells <= kMaxScanCells && n <= kMaxScanCells, kOp,
          "sort_unique: " + std::to_string(n) + " voxels exceed the single-workgroup scan (at most " +
              std::to_string(kMaxScanCells / kDigits * kRadixBlock) + ")");
  Tensor keys[2] = {Tensor::empty(ctx, {n, 2}, DType::u32, "sort_keys_a"),
                    Tensor::empty(ctx, {n, 2}, DType::u32, "sort_keys_b")};
  Tensor vals[2] = {Tensor::empty(ctx, {n}, DType::u32, "sort_vals_a"),
                    Tensor::empty(ctx, {n}, DType::u32, "sort_vals_b")};
  const Tensor status = Tensor::empty(ctx, {3}, DType::u32, "sort_status");
  const Tensor counts = Tensor::empty(ctx, {cells}, DType::u32, "radix_counts");
  const Tensor offsets = Tensor::empty(ctx, {cells + 1}, DType::u32, "radix_offsets");
  const Tensor flags = Tensor::empty(ctx, {n}, DType::u32, "unique_flags");
  const Tensor starts = Tensor::empty(ctx, {n + 1}, DType::u32, "unique_offsets");
  const std::string shape = std::to_string(n);
  // Pass 0 packs the keys and finds the bits in which they differ; the host then records only the radix
  // passes over digits that vary (3 of 8 for a fragment: the low bytes of x, y, z).
  {
    vk::Recorder rec(ctx);
    fill_bits(rec, status, 0);
    const struct {
      uint32_t count;
      int32_t snap, stride;
    } pp{uint32_t(n), snap, stride};
    rec.dispatch(pipeline(ctx, "sparse/pack_keys"),
                 {coords.arg(kIvec4), keys[0].arg(), vals[0].arg(), status.arg()}, pp, grid_1d(uint64_t(n)),
                 {"sparse_pack_keys", shape, 0, 28.0 * double(n)});
    rec.submit_and_wait();
  }
  const std::vector<uint32_t> st = status.download<uint32_t>();
  require((st[0] & 1u) == 0, kOp,
          "sort_unique: a coordinate lies outside the exact key range (x, y, z in [-32768, 32767], b in "
          "[0, 65535])");
  require((st[0] & 2u) == 0, kOp,
          "sort_unique: a coordinate" + std::string(snap > 1 ? " (snapped)" : "") +
              " is not a multiple of the level stride " + std::to_string(stride));
  const uint64_t varying = uint64_t(st[1]) | (uint64_t(st[2]) << 32);
  int cur = 0;  // the buffer holding the keys sorted so far
  {
    vk::Recorder rec(ctx);
    for (uint32_t shift = 0; shift < 64; shift += 8) {
      if (((varying >> shift) & 255u) == 0) continue;
      const Tensor &k_in = keys[cur], &k_out = keys[1 - cur];
      const Tensor &v_in = vals[cur], &v_out = vals[1 - cur];
      const struct { uint32_t count, blocks, block, shift; } rp{uint32_t(n), blocks, kRadixBlock, shift};
      fill_bits(rec, counts, 0);
      rec.dispatch(pipeline(ctx, "sparse/radix_count"), {k_in.arg(), counts.arg()}, rp, grid_1d(blocks),
                   {"sparse_radix_count", shape, double(n), 12.0 * double(n)});
      scan(rec, counts, offsets, cells);
      rec.dispatch(pipeline(ctx, "sparse/radix_scatter"),
                   {k_in.arg(), v_in.arg(), offsets.arg(), k_out.arg(), v_out.arg()}, rp, grid_1d(blocks),
                   {"sparse_radix_scatter", shape, double(n), 32.0 * double(n)});
      cur = 1 - cur;
    }
    const struct { uint32_t count; } up{uint32_t(n)};
    rec.dispatch(pipeline(ctx, "sparse/unique_flags"), {keys[cur].arg(), flags.arg()}, up,
                 grid_1d(uint64_t(n)), {"sparse_unique_flags", shape, double(n), 20.0 * double(n)});
    scan(rec, flags, starts, n);
    rec.submit_and_wait();
  }
  const int64_t m = int64_t(starts.download<uint32_t>().back());
  out.set.coords = Tensor::empty(ctx, {m, 4}, DType::i32, "voxel_coords");
  out.inverse = Tensor::empty(ctx, {n}, DType::i32, "voxel_inverse");
  out.first = Tensor::empty(ctx, {m}, DType::i32, "voxel_first_row");
  vk::Recorder rec(ctx);
  const struct { uint32_t count; } wp{uint32_t(n)};
  rec.dispatch(pipeline(ctx, "sparse/unique_write"),
               {keys[cur].arg(), vals[cur].arg(), flags.arg(), starts.arg(), out.set.coords.arg(),
                out.inverse.arg(), out.first.arg()},
               wp, grid_1d(uint64_t(n)),
               {"sparse_unique_write", shape, 0, 24.0 * double(n) + 16.0 * double(m)});
  rec.submit_and_wait();
  return out;
}

Tensor gather_rows(vk::Recorder& rec, const Tensor& src, const Tensor& rows) {
  require(src.defined() && src.rank() == 2, kOp, "gather_rows: the source must be an (N, C) tensor");
  require_dtype(src, DType::f32, kOp);
  require(rows.defined() && rows.rank() == 1, kOp, "gather_rows: rows must be an (M) tensor");
  require_dtype(rows, DType::i32, kOp);
  const int64_t m = rows.dim(0), c = src.dim(1);
  require(m * c < (int64_t(1) << 31), kOp, "gather_rows: 2^31 or more elements are not supported");
  require(m == 0 || src.dim(0) > 0, kOp, "gather_rows: rows into an empty source");
  Tensor out = Tensor::empty(src.context(), {m, c}, DType::f32, "gathered_rows");
  if (m * c == 0) return out;
  vk::Context& ctx = src.context();
  const std::string shape = std::to_string(m) + "x" + std::to_string(c);
  const double bytes = 8.0 * double(m * c) + 4.0 * double(m);
  // Texels of 4, 2 or 1 floats, the widest whole rows line up with; SSBO floats where a view is not
  // texel-aligned or a tensor exceeds the texel limit.
  const uint64_t align = std::max<uint64_t>(ctx.caps().min_texel_buffer_offset_alignment, 1);
  const uint64_t limit = ctx.caps().max_texel_buffer_elements;
  const bool texel = src.offset() % align == 0 && rows.offset() % align == 0 &&
                     uint64_t(src.numel()) <= limit && uint64_t(m * c) <= limit && uint64_t(m) <= limit;
  if (texel) {
    const int64_t w = c % 4 == 0 && src.offset() % 16 == 0 ? 4 : c % 2 == 0 && src.offset() % 8 == 0 ? 2 : 1;
    const struct { uint32_t count, cols; } tp{uint32_t(m * c / w), uint32_t(c / w)};
    const VkFormat in_fmt = w == 4   ? VK_FORMAT_R32G32B32A32_SFLOAT
                            : w == 2 ? VK_FORMAT_R32G32_SFLOAT
                                     : VK_FORMAT_R32_SFLOAT;
    rec.dispatch(pipeline(ctx, w == 4   ? "sparse/gather_rows_vec4"
                               : w == 2 ? "sparse/gather_rows_vec2"
                                        : "sparse/gather_rows_scalar"),
                 {src.arg(in_fmt), rows.arg(VK_FORMAT_R32_SINT),
                  out.arg(w == 4 ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_R32_SFLOAT)},
                 tp, grid_1d(uint64_t(m * c / w)), {"sparse_gather_rows", shape, 0, bytes});
    return out;
  }
  const struct { uint32_t count, channels; } gp{uint32_t(m * c), uint32_t(c)};
  rec.dispatch(pipeline(ctx, "sparse/gather_rows"), {src.arg(), rows.arg(), out.arg()}, gp,
               grid_1d(uint64_t(m * c)), {"sparse_gather_rows", shape, 0, bytes});
  return out;
}

SparseVoxels make_sparse_voxels(vk::Context& ctx, const Tensor& coords, const Tensor& features, int stride) {
  if (features.defined())
    require(
        features.rank() == 2 && coords.defined() && coords.rank() == 2 && features.dim(0) == coords.dim(0),
        kOp,
        "make_sparse_voxels: features " + shape_string(features.shape()) +
            " must have one row per coordinate " +
            (coords.defined() ? shape_string(coords.shape()) : std::string("(undefined)")));
  SortedVoxels s = sort_unique(ctx, coords, stride);
  if (features.defined()) {
    vk::Recorder rec(ctx);
    s.set.features = gather_rows(rec, features, s.first);
    rec.submit_and_wait();
  }
  return s.set;
}

uint32_t voxel_hash_capacity(int64_t n) {
  uint64_t cap = 16;
  while (cap < uint64_t(2 * n)) cap <<= 1;
  require(cap <= (uint64_t(1) << 31), kOp, "the voxel hash would need 2^32 or more slots");
  return uint32_t(cap);
}

VoxelHash build_voxel_hash(vk::Recorder& rec, const SparseVoxels& set, int64_t capacity) {
  check_coords(set.coords, "build_voxel_hash: set coordinates");
  const int64_t n = set.size();
  VoxelHash h;
  if (capacity == 0) {
    h.capacity = voxel_hash_capacity(n);
  } else {
    require(capacity > n && capacity <= (int64_t(1) << 31) && (capacity & (capacity - 1)) == 0, kOp,
            "build_voxel_hash: capacity " + std::to_string(capacity) +
                " must be a power of two > N = " + std::to_string(n));
    h.capacity = uint32_t(capacity);
  }
  vk::Context& ctx = set.coords.context();
  h.rows = Tensor::empty(ctx, {int64_t(h.capacity)}, DType::i32, "voxel_hash_rows");
  h.keys = Tensor::empty(ctx, {int64_t(h.capacity), 2}, DType::u32, "voxel_hash_keys");
  fill_bits(rec, h.rows, 0xFFFFFFFFu);
  if (n == 0) {
    fill_bits(rec, h.keys, 0xFFFFFFFFu);
    return h;
  }
  const std::string shape = std::to_string(n) + "@" + std::to_string(h.capacity);
  const struct { uint32_t count, mask; } ip{uint32_t(n), h.capacity - 1};
  rec.dispatch(pipeline(ctx, "sparse/hash_insert"), {set.coords.arg(kIvec4), h.rows.arg()}, ip,
               grid_1d(uint64_t(n)), {"sparse_hash_insert", shape, 0, 24.0 * double(n)});
  const struct { uint32_t capacity; } kp{h.capacity};
  rec.dispatch(pipeline(ctx, "sparse/hash_keys"), {set.coords.arg(kIvec4), h.rows.arg(), h.keys.arg()}, kp,
               grid_1d(h.capacity), {"sparse_hash_keys", shape, 0, 12.0 * h.capacity + 16.0 * double(n)});
  return h;
}

Tensor lookup_voxels(vk::Recorder& rec, const VoxelHash& hash, const Tensor& queries) {
  check_coords(queries, "lookup_voxels: queries");
  require(hash.capacity > 0 && hash.rows.defined(), kOp, "lookup_voxels: the hash is not built");
  const int64_t m = queries.dim(0);
  Tensor out = Tensor::empty(queries.context(), {m}, DType::i32, "voxel_lookup_rows");
  if (m == 0) return out;
  const struct { uint32_t count, mask; } qp{uint32_t(m), hash.capacity - 1};
  rec.dispatch(pipeline(queries.context(), "sparse/hash_query"),
               {queries.arg(kIvec4), hash.rows.arg(), hash.keys.arg(), out.arg()}, qp, grid_1d(uint64_t(m)),
               {"sparse_hash_query", std::to_string(m), 0, 32.0 * double(m)});
  return out;
}

}  // namespace uniplane::ops
