#include "engine/ops/volume.h"

#include <string>

#include "engine/ops/basic.h"
#include "engine/ops/op_util.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline_cache.h"

namespace uniplane::ops {

namespace {

constexpr const char* kOp = "volume";
constexpr VkFormat kIvec4 = VK_FORMAT_R32G32B32A32_SINT;

const vk::Pipeline& pipeline(vk::Context& ctx, const char* shader) {
  return ctx.pipelines().get(shader, vk::SpecConstants().set(0, kLocal1D));
}

void check_grid(const FragmentGrid& grid) {
  for (int a = 0; a < 3; ++a) require(grid.dims[size_t(a)] > 0, kOp, "fragment dimensions must be positive");
  require(grid.voxel_size > 0, kOp, "voxel size must be positive");
}

void check_coords(const VoxelLevel& level) {
  require(level.coords.defined() && level.coords.rank() == 2 && level.coords.dim(1) == 4, kOp,
          "voxel coordinates must be an (N, 4) tensor");
  require_dtype(level.coords, DType::i32, kOp);
  require(level.stride >= 1, kOp, "level stride must be >= 1");
  require(level.coords.dim(0) < (int64_t(1) << 31), kOp, "2^31 or more voxels are not supported");
}

}  // namespace

std::array<int32_t, 3> level_dims(const FragmentGrid& grid, int stride) {
  require(stride >= 1, kOp, "level stride must be >= 1");
  std::array<int32_t, 3> d{};
  for (size_t a = 0; a < 3; ++a) d[a] = (grid.dims[a] + stride - 1) / stride;
  return d;
}

VoxelLevel dense_level(vk::Context& ctx, vk::Recorder& rec, const FragmentGrid& grid, int stride) {
  check_grid(grid);
  const auto d = level_dims(grid, stride);
  const int64_t n = int64_t(d[0]) * d[1] * d[2];
  require(n < (int64_t(1) << 31), kOp, "the dense level has 2^31 or more voxels");
  VoxelLevel level{stride, Tensor::empty(ctx, {n, 4}, DType::i32, "dense_level_coords")};
  struct {
    uint32_t nx, ny, count;
    int32_t stride;
  } push{uint32_t(d[0]), uint32_t(d[1]), uint32_t(n), stride};
  rec.dispatch(
      pipeline(ctx, "volume/dense_grid"), {level.coords.arg()}, push, grid_1d(push.count),
      {"volume_dense_grid", std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]),
       8.0 * n, 16.0 * n});
  return level;
}

VoxelLevel split_children(vk::Recorder& rec, const VoxelLevel& kept) {
  check_coords(kept);
  require(kept.stride >= 2 && kept.stride % 2 == 0, kOp,
          "only a level with an even stride can be split (stride " + std::to_string(kept.stride) + ")");
  const int64_t m = kept.size();
  require(8 * m < (int64_t(1) << 31), kOp, "the children would number 2^31 or more");
  vk::Context& ctx = kept.coords.context();
  VoxelLevel out{kept.stride / 2, Tensor::empty(ctx, {8 * m, 4}, DType::i32, "child_coords")};
  if (m == 0) return out;
  struct {
    uint32_t count;
    int32_t half_stride;
  } push{uint32_t(8 * m), kept.stride / 2};
  rec.dispatch(pipeline(ctx, "volume/split_children"), {kept.coords.arg(kIvec4), out.coords.arg()}, push,
               grid_1d(push.count),
               {"volume_split_children", std::to_string(m) + "->" + std::to_string(8 * m), 4.0 * 8 * m,
                16.0 * (m + 8 * m)});
  return out;
}

void repeat_children(vk::Recorder& rec, const Tensor& parent, const Tensor& child) {
  require_dtype(parent, DType::f32, kOp);
  require_dtype(child, DType::f32, kOp);
  require(parent.rank() == 2 && child.rank() == 2 && child.dim(0) == 8 * parent.dim(0) &&
              child.dim(1) == parent.dim(1),
          kOp,
          "repeat_children: child " + shape_string(child.shape()) + " must be (8·M, C) for parent " +
              shape_string(parent.shape()));
  const int64_t n = child.numel();
  require(n < (int64_t(1) << 31), kOp, "repeat_children: 2^31 or more elements are not supported");
  if (n == 0) return;
  struct {
    uint32_t count, channels;
  } push{uint32_t(n), uint32_t(parent.dim(1))};
  rec.dispatch(pipeline(parent.context(), "volume/repeat_children"), {parent.arg(), child.arg()}, push,
               grid_1d(push.count),
               {"volume_repeat_children", shape_string(parent.shape()) + "->" + shape_string(child.shape()),
                0, 4.0 * double(parent.numel() + n)});
}

void repeat_children_backward(vk::Recorder& rec, const Tensor& d_child, const GradOut& d_parent) {
  require_dtype(d_child, DType::f32, kOp);
  require_dtype(d_parent.tensor, DType::f32, kOp);
  const Tensor& dp = d_parent.tensor;
  require(
      dp.rank() == 2 && d_child.rank() == 2 && d_child.dim(0) == 8 * dp.dim(0) && d_child.dim(1) == dp.dim(1),
      kOp,
      "repeat_children_backward: d_child " + shape_string(d_child.shape()) +
          " must be (8·M, C) for d_parent " + shape_string(dp.shape()));
  require(d_child.numel() < (int64_t(1) << 31), kOp,
          "repeat_children_backward: 2^31 or more elements are not supported");
  if (dp.numel() == 0) return;
  struct {
    uint32_t count, channels, accumulate;
  } push{uint32_t(dp.numel()), uint32_t(dp.dim(1)), uint32_t(d_parent.accumulate)};
  rec.dispatch(
      pipeline(dp.context(), "volume/repeat_children_backward"), {d_child.arg(), dp.arg()}, push,
      grid_1d(push.count),
      {"volume_repeat_children_backward", shape_string(d_child.shape()) + "->" + shape_string(dp.shape()), 0,
       4.0 * double(d_child.numel() + dp.numel())});
}

VoxelSelection select_voxels(vk::Context& ctx, const VoxelLevel& level, const Tensor& mask) {
  check_coords(level);
  const int64_t n = level.size();
  require(mask.defined() && mask.shape() == Shape{n}, kOp,
          "select_voxels: the mask must be (" + std::to_string(n) + "), one entry per voxel");
  require(mask.dtype() == DType::i32 || mask.dtype() == DType::u32, kOp,
          "select_voxels: the mask must be i32 or u32, got " + std::string(dtype_name(mask.dtype())));
  VoxelSelection out;
  out.level.stride = level.stride;
  if (n == 0) {
    out.level.coords = Tensor::empty(ctx, {0, 4}, DType::i32, "kept_coords");
    out.rows = Tensor::empty(ctx, {0}, DType::i32, "kept_rows");
    return out;
  }
  // Blocks of 64 voxels: enough invocations to fill the device, short serial loops.
  constexpr uint32_t kBlock = 64;
  const uint32_t blocks = div_up(uint64_t(n), kBlock);
  const Tensor counts = Tensor::empty(ctx, {int64_t(blocks)}, DType::u32, "kept_block_counts");
  const Tensor offsets = Tensor::empty(ctx, {int64_t(blocks) + 1}, DType::u32, "kept_block_offsets");
  struct {
    uint32_t voxels, blocks, block;
  } push{uint32_t(n), blocks, kBlock};
  const vk::Arg mask_bits = mask.arg(VK_FORMAT_R32_UINT);
  {
    vk::Recorder rec(ctx);
    rec.dispatch(pipeline(ctx, "volume/count_kept"), {mask_bits, counts.arg()}, push, grid_1d(blocks),
                 {"volume_count_kept", std::to_string(n), double(n), 4.0 * n});
    const struct { uint32_t cells; } sp{blocks};
    rec.dispatch(ctx.pipelines().get("volume/exclusive_scan"), {counts.arg(), offsets.arg()}, sp, {1, 1, 1},
                 {"volume_scan", std::to_string(blocks), double(blocks), 8.0 * blocks});
    rec.submit_and_wait();
  }
  const int64_t m = int64_t(offsets.download<uint32_t>().back());
  out.level.coords = Tensor::empty(ctx, {m, 4}, DType::i32, "kept_coords");
  out.rows = Tensor::empty(ctx, {m}, DType::i32, "kept_rows");
  if (m == 0) return out;
  vk::Recorder rec(ctx);
  rec.dispatch(pipeline(ctx, "volume/write_kept"),
               {mask_bits, level.coords.arg(kIvec4), offsets.arg(), out.rows.arg(), out.level.coords.arg()},
               push, grid_1d(blocks),
               {"volume_write_kept", std::to_string(n) + "->" + std::to_string(m), 0, 4.0 * n + 20.0 * m});
  rec.submit_and_wait();
  return out;
}

Tensor index_grid(vk::Recorder& rec, const FragmentGrid& grid, const VoxelLevel& level) {
  check_grid(grid);
  check_coords(level);
  const auto d = level_dims(grid, level.stride);
  const int64_t cells = int64_t(d[0]) * d[1] * d[2];
  require(cells < (int64_t(1) << 31), kOp, "the index grid has 2^31 or more cells");
  vk::Context& ctx = level.coords.context();
  Tensor out = Tensor::empty(ctx, {d[2], d[1], d[0]}, DType::i32, "index_grid");
  fill_bits(rec, out, 0xFFFFFFFFu);  // -1
  const int64_t n = level.size();
  if (n == 0) return out;
  struct {
    uint32_t count;
    int32_t nx, ny, nz, stride;
  } push{uint32_t(n), d[0], d[1], d[2], level.stride};
  rec.dispatch(
      pipeline(ctx, "volume/index_grid"), {level.coords.arg(kIvec4), out.arg()}, push, grid_1d(push.count),
      {"volume_index_grid", std::to_string(n) + "->" + shape_string(out.shape()), 10.0 * n, 20.0 * n});
  return out;
}

}  // namespace uniplane::ops
