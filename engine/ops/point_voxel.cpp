#include "engine/ops/point_voxel.h"

#include <string>

#include "engine/ops/basic.h"
#include "engine/ops/op_util.h"
#include "engine/ops/rows.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline_cache.h"

namespace uniplane::ops {

namespace {

constexpr const char* kOp = "point_voxel";
constexpr VkFormat kIvec4 = VK_FORMAT_R32G32B32A32_SINT;
constexpr VkFormat kInt = VK_FORMAT_R32_SINT;
constexpr VkFormat kFloat = VK_FORMAT_R32_SFLOAT;

const vk::Pipeline& pipeline(vk::Context& ctx, const char* shader) {
  return ctx.pipelines().get(shader, vk::SpecConstants().set(0, kLocal1D));
}

void check_set(const SparseVoxels& set, const char* what) {
  require(set.coords.defined() && set.coords.rank() == 2 && set.coords.dim(1) == 4, kOp,
          std::string(what) + ": coordinates must be an (N, 4) i32 tensor");
  require_dtype(set.coords, DType::i32, kOp);
  require(set.stride >= 1, kOp, std::string(what) + ": stride must be >= 1");
  require(set.size() < (int64_t(1) << 28), kOp,
          std::string(what) + ": 2^28 or more voxels are not supported");
}

// Feature operands are texel buffers: rgba32f when whole rows of vec4s line up, r32f otherwise.
bool vec4_features(const Tensor& t) {
  return t.dim(1) % 4 == 0 && t.offset() % 16 == 0;
}

// The shader for the feature layout: `shader` (r32f texels) or `shader`_vec4 (rgba32f in and out).
const vk::Pipeline& feature_pipeline(vk::Context& ctx, const std::string& shader, bool vec4) {
  return ctx.pipelines().get(vec4 ? shader + "_vec4" : shader,
                             vk::SpecConstants().set(0, kLocal1D).set_bool(1, vec4));
}

vk::Arg feature_arg(vk::Context& ctx, const Tensor& t, bool vec4, const std::string& op) {
  const uint64_t texels = vec4 ? uint64_t(t.numel()) / 4 : uint64_t(t.numel());
  require(texels <= ctx.caps().max_texel_buffer_elements, op,
          "'" + t.name() + "' (" + shape_string(t.shape()) + ") exceeds the device's texel buffer size (" +
              std::to_string(ctx.caps().max_texel_buffer_elements) + " elements)");
  return t.arg(vec4 ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_R32_SFLOAT);
}

// The per-point kernels loop over the channels in steps of 4.
void require_channel_loop(vk::Context& ctx, uint32_t channels, const std::string& op) {
  const uint64_t limit = loop_iteration_limit(ctx.caps());
  require(uint64_t(div_up(channels, 4)) + 64 <= limit, op,
          std::to_string(channels) + " channels need more loop iterations than device '" + ctx.caps().name +
              "' runs (" + std::to_string(limit) + ")");
}

int ratio_of(const PointVoxelMap& m) {
  return m.coarse_stride / m.point_stride;
}

// Features (rows, C) f32 matching `rows`; returns C.
uint32_t check_features(const Tensor& t, int64_t rows, const char* what, const std::string& op) {
  require(t.defined(), op, std::string(what) + " is undefined");
  require_dtype(t, DType::f32, op);
  require(t.rank() == 2 && t.dim(0) == rows, op,
          std::string(what) + " '" + t.name() + "' is " + shape_string(t.shape()) + ", expected (" +
              std::to_string(rows) + ", C)");
  require(uint64_t(rows) * uint64_t(t.dim(1)) < (uint64_t(1) << 31), op,
          "2^31 or more feature elements are not supported");
  return checked_u32(t.dim(1), op, "C");
}

void check_map(const PointVoxelMap& m, const std::string& op) {
  require(m.corner_rows.defined() && m.cell_counts.defined() && m.voxel_offsets.defined(), op,
          "the point-voxel map is not built (use point_voxel_map)");
}

void check_grad(const GradOut& g, int64_t rows, uint32_t channels, const std::string& op) {
  require(g.tensor.defined(), op, "the gradient output is undefined");
  require_dtype(g.tensor, DType::f32, op);
  require(g.tensor.shape() == Shape{rows, int64_t(channels)}, op,
          "the gradient output '" + g.tensor.name() + "' is " + shape_string(g.tensor.shape()) +
              ", expected (" + std::to_string(rows) + ", " + std::to_string(channels) + ")");
}

std::string shape_text(const PointVoxelMap& m, uint32_t channels) {
  return std::to_string(m.n_points) + "p s" + std::to_string(m.point_stride) + " " +
         std::to_string(m.n_voxels) + "v S" + std::to_string(m.coarse_stride) + " C" +
         std::to_string(channels);
}

}  // namespace

PointVoxelMap point_voxel_map(vk::Recorder& rec, const FragmentGrid& grid, const SparseVoxels& points,
                              const SparseVoxels& coarse) {
  check_set(points, "points");
  check_set(coarse, "coarse");
  require(coarse.stride % points.stride == 0, kOp,
          "the coarse stride " + std::to_string(coarse.stride) + " is not a multiple of the point stride " +
              std::to_string(points.stride));
  vk::Context& ctx = points.coords.context();
  PointVoxelMap m;
  m.point_stride = points.stride;
  m.coarse_stride = coarse.stride;
  m.n_points = points.size();
  m.n_voxels = coarse.size();
  // The list-building passes probe 8 cells of r³ positions per voxel: refuse ratios the loops cannot finish.
  const uint64_t r = uint64_t(ratio_of(m));
  const uint64_t limit = loop_iteration_limit(ctx.caps());
  require(r <= 64 && 8 * r * r * r + 8 + 64 <= limit, kOp,
          "a stride ratio of " + std::to_string(r) + " needs " + std::to_string(8 * r * r * r) +
              " loop iterations per voxel, more than device '" + ctx.caps().name + "' runs (" +
              std::to_string(limit) + ")");
  require(
      uint64_t(8 * m.n_points) <= ctx.caps().max_texel_buffer_elements, kOp,
      std::to_string(m.n_points) + " points: the 8 corners per point exceed the device's texel buffer size");
  m.point_coords = points.coords;
  m.coarse_coords = coarse.coords;
  m.point_grid = index_grid(rec, grid, VoxelLevel{points.stride, points.coords});
  m.point_dims = level_dims(grid, points.stride);
  const auto cd = level_dims(grid, coarse.stride);
  const Tensor coarse_grid = index_grid(rec, grid, VoxelLevel{coarse.stride, coarse.coords});
  require(uint64_t(m.point_grid.numel()) <= ctx.caps().max_texel_buffer_elements, kOp,
          "the points' index grid " + shape_string(m.point_grid.shape()) +
              " exceeds the device's texel buffer size");
  m.corner_rows = Tensor::empty(ctx, {8, m.n_points}, DType::i32, "pv_corner_rows");
  m.corner_weights = Tensor::empty(ctx, {8, m.n_points}, DType::f32, "pv_corner_weights");
  m.cell_rows = Tensor::empty(ctx, {m.n_points}, DType::i32, "pv_cell_rows");
  m.cell_counts = Tensor::empty(ctx, {m.n_voxels}, DType::i32, "pv_cell_counts");
  const auto& pd = m.point_dims;
  if (m.n_points > 0) {
    const struct {
      uint32_t n_points;
      int32_t point_stride, coarse_stride, pnx, pny, pnz, cnx, cny, cnz;
    } pp{uint32_t(m.n_points), points.stride, coarse.stride, pd[0], pd[1], pd[2], cd[0], cd[1], cd[2]};
    rec.dispatch(
        pipeline(ctx, "point_voxel/point_corners"),
        {points.coords.arg(kIvec4), coarse.coords.arg(kIvec4), m.point_grid.arg(kInt), coarse_grid.arg(kInt),
         m.corner_rows.arg(kInt), m.corner_weights.arg(kFloat), m.cell_rows.arg(kInt)},
        pp, grid_1d(uint64_t(m.n_points)),
        {"point_voxel_corners", std::to_string(m.n_points) + "->" + std::to_string(m.n_voxels),
         40.0 * double(m.n_points), (16.0 + 9 * 24.0 + 8 * 8.0 + 4.0) * double(m.n_points)});
  }
  // The transposed lists: counts (integer atomics from the points), a fixed-order scan, then each voxel
  // writes its own list in order (voxel_entries.glsl).
  m.voxel_offsets = Tensor::empty(ctx, {m.n_voxels + 1}, DType::u32, "pv_voxel_offsets");
  m.voxel_points = Tensor::empty(ctx, {8 * m.n_points}, DType::i32, "pv_voxel_points");
  m.voxel_weights = Tensor::empty(ctx, {8 * m.n_points}, DType::f32, "pv_voxel_weights");
  if (m.n_points == 0 || m.n_voxels == 0) {
    fill_bits(rec, m.voxel_offsets, 0);
    if (m.n_voxels > 0) fill_bits(rec, m.cell_counts, 0);
    return m;
  }
  const Tensor entry_counts = Tensor::empty(ctx, {m.n_voxels}, DType::u32, "pv_entry_counts");
  const struct {
    uint32_t n_voxels, n_points;
    int32_t point_stride, ratio, pnx, pny, pnz;
  } vp{uint32_t(m.n_voxels), uint32_t(m.n_points), points.stride, int32_t(r), pd[0], pd[1], pd[2]};
  const double probes = 8.0 * double(r * r * r) * double(m.n_voxels);
  const std::string shape = std::to_string(m.n_points) + "->" + std::to_string(m.n_voxels);
  fill_bits(rec, entry_counts, 0);
  fill_bits(rec, m.cell_counts, 0);
  const struct { uint32_t n_points; } ep{uint32_t(m.n_points)};
  rec.dispatch(
      pipeline(ctx, "point_voxel/entry_counts"),
      {m.corner_rows.arg(kInt), m.corner_weights.arg(kFloat), entry_counts.arg(), m.cell_counts.arg()}, ep,
      grid_1d(uint64_t(m.n_points)),
      {"point_voxel_entry_counts", shape, 8.0 * double(m.n_points), 80.0 * double(m.n_points)});
  const struct { uint32_t cells; } sp{uint32_t(m.n_voxels)};
  rec.dispatch(ctx.pipelines().get("volume/exclusive_scan"), {entry_counts.arg(), m.voxel_offsets.arg()}, sp,
               {1, 1, 1},
               {"point_voxel_scan", std::to_string(m.n_voxels), double(m.n_voxels), 8.0 * m.n_voxels});
  rec.dispatch(pipeline(ctx, "point_voxel/voxel_write"),
               {coarse.coords.arg(kIvec4), m.point_grid.arg(kInt), m.corner_rows.arg(kInt),
                m.corner_weights.arg(kFloat), m.voxel_offsets.arg(VK_FORMAT_R32_UINT),
                m.voxel_points.arg(kInt), m.voxel_weights.arg(kFloat)},
               vp, grid_1d(uint64_t(m.n_voxels)),
               {"point_voxel_write", shape, 10.0 * probes, 12.0 * probes + 64.0 * double(m.n_points)});
  return m;
}

Tensor devoxelize(vk::Recorder& rec, const PointVoxelMap& map, const Tensor& voxel_features) {
  const std::string op = "devoxelize";
  check_map(map, op);
  const uint32_t c = check_features(voxel_features, map.n_voxels, "voxel_features", op);
  vk::Context& ctx = voxel_features.context();
  Tensor out = Tensor::empty(ctx, {map.n_points, int64_t(c)}, DType::f32, "devoxelize.out");
  if (map.n_points == 0 || c == 0) return out;
  if (map.n_voxels == 0) {  // no corners anywhere: every weight is 0
    fill(rec, out, 0.0f);
    return out;
  }
  require_channel_loop(ctx, c, op);
  const struct { uint32_t n_points, channels; } push{uint32_t(map.n_points), c};
  const double pc = double(map.n_points) * c;
  const bool vec4 = vec4_features(voxel_features) && vec4_features(out);
  rec.dispatch(feature_pipeline(ctx, "point_voxel/devoxelize", vec4),
               {map.corner_rows.arg(VK_FORMAT_R32_SINT), map.corner_weights.arg(VK_FORMAT_R32_SFLOAT),
                feature_arg(ctx, voxel_features, vec4, op), feature_arg(ctx, out, vec4, op)},
               push, grid_1d(uint64_t(map.n_points)),
               {op, shape_text(map, c), 16.0 * pc, 4.0 * (8 * pc + pc + 16.0 * double(map.n_points))});
  return out;
}

void devoxelize_backward(vk::Recorder& rec, const PointVoxelMap& map, const Tensor& grad_points,
                         const GradOut& grad_voxels) {
  const std::string op = "devoxelize_backward";
  check_map(map, op);
  const uint32_t c = check_features(grad_points, map.n_points, "grad_points", op);
  check_grad(grad_voxels, map.n_voxels, c, op);
  if (map.n_voxels == 0 || c == 0) return;
  if (map.n_points == 0) {  // no point uses any voxel
    if (!grad_voxels.accumulate) fill(rec, grad_voxels.tensor, 0.0f);
    return;
  }
  vk::Context& ctx = grad_points.context();
  const uint32_t groups = div_up(c, 4);
  const uint64_t work = uint64_t(map.n_voxels) * groups;
  require(work < (uint64_t(1) << 32), op, "too many voxels x channels");
  const struct {
    uint32_t n_voxels, channels, groups, accumulate;
  } push{uint32_t(map.n_voxels), c, groups, grad_voxels.accumulate ? 1u : 0u};
  // Each point reaches at most 8 voxels: 2 · 8 · C flops and 8 (C + 2) reads per point at most.
  const double pc = double(map.n_points) * c;
  const bool vec4 = vec4_features(grad_points) && vec4_features(grad_voxels.tensor);
  rec.dispatch(feature_pipeline(ctx, "point_voxel/devoxelize_backward", vec4),
               {map.voxel_offsets.arg(VK_FORMAT_R32_UINT), map.voxel_points.arg(VK_FORMAT_R32_SINT),
                map.voxel_weights.arg(VK_FORMAT_R32_SFLOAT), feature_arg(ctx, grad_points, vec4, op),
                feature_arg(ctx, grad_voxels.tensor, vec4, op)},
               push, grid_1d(work),
               {op, shape_text(map, c), 16.0 * pc,
                4.0 * (8 * pc + 16.0 * double(map.n_points) +
                       double(map.n_voxels) * c * (grad_voxels.accumulate ? 2 : 1))});
}

Tensor devoxelize_backward(vk::Recorder& rec, const PointVoxelMap& map, const Tensor& grad_points) {
  const uint32_t c = check_features(grad_points, map.n_points, "grad_points", "devoxelize_backward");
  Tensor out =
      Tensor::empty(grad_points.context(), {map.n_voxels, int64_t(c)}, DType::f32, "devoxelize_backward.out");
  devoxelize_backward(rec, map, grad_points, GradOut{out, false});
  return out;
}

Tensor voxelize_mean(vk::Recorder& rec, const PointVoxelMap& map, const Tensor& point_features) {
  const std::string op = "voxelize_mean";
  check_map(map, op);
  const uint32_t c = check_features(point_features, map.n_points, "point_features", op);
  vk::Context& ctx = point_features.context();
  Tensor out = Tensor::empty(ctx, {map.n_voxels, int64_t(c)}, DType::f32, "voxelize_mean.out");
  if (map.n_voxels == 0 || c == 0) return out;
  if (map.n_points == 0) {  // every voxel is empty
    fill(rec, out, 0.0f);
    return out;
  }
  const uint32_t groups = div_up(c, 4);
  const uint64_t work = uint64_t(map.n_voxels) * groups;
  require(work < (uint64_t(1) << 32), op, "too many voxels x channels");
  const struct { uint32_t n_voxels, channels, groups; } push{uint32_t(map.n_voxels), c, groups};
  const double pc = double(map.n_points) * c;
  const bool vec4 = vec4_features(point_features) && vec4_features(out);
  rec.dispatch(feature_pipeline(ctx, "point_voxel/voxelize_mean", vec4),
               {map.voxel_offsets.arg(VK_FORMAT_R32_UINT), map.voxel_points.arg(VK_FORMAT_R32_SINT),
                map.cell_counts.arg(VK_FORMAT_R32_SINT), feature_arg(ctx, point_features, vec4, op),
                feature_arg(ctx, out, vec4, op)},
               push, grid_1d(work),
               {op, shape_text(map, c), pc + double(map.n_voxels) * c,
                4.0 * (pc + double(map.n_points) + double(map.n_voxels) * (c + 3))});
  return out;
}

void voxelize_mean_backward(vk::Recorder& rec, const PointVoxelMap& map, const Tensor& grad_voxels,
                            const GradOut& grad_points) {
  const std::string op = "voxelize_mean_backward";
  check_map(map, op);
  const uint32_t c = check_features(grad_voxels, map.n_voxels, "grad_voxels", op);
  check_grad(grad_points, map.n_points, c, op);
  if (map.n_points == 0 || c == 0) return;
  if (map.n_voxels == 0) {  // every point was dropped
    if (!grad_points.accumulate) fill(rec, grad_points.tensor, 0.0f);
    return;
  }
  vk::Context& ctx = grad_voxels.context();
  require_channel_loop(ctx, c, op);
  const struct {
    uint32_t n_points, channels, accumulate;
  } push{uint32_t(map.n_points), c, grad_points.accumulate ? 1u : 0u};
  const double pc = double(map.n_points) * c;
  const bool vec4 = vec4_features(grad_voxels) && vec4_features(grad_points.tensor);
  rec.dispatch(feature_pipeline(ctx, "point_voxel/voxelize_mean_backward", vec4),
               {map.cell_rows.arg(VK_FORMAT_R32_SINT), map.cell_counts.arg(VK_FORMAT_R32_SINT),
                feature_arg(ctx, grad_voxels, vec4, op), feature_arg(ctx, grad_points.tensor, vec4, op)},
               push, grid_1d(uint64_t(map.n_points)),
               {op, shape_text(map, c), pc,
                4.0 * (pc * (grad_points.accumulate ? 3 : 2) + 8.0 * double(map.n_points))});
}

Tensor voxelize_mean_backward(vk::Recorder& rec, const PointVoxelMap& map, const Tensor& grad_voxels) {
  const uint32_t c = check_features(grad_voxels, map.n_voxels, "grad_voxels", "voxelize_mean_backward");
  Tensor out = Tensor::empty(grad_voxels.context(), {map.n_points, int64_t(c)}, DType::f32,
                             "voxelize_mean_backward.out");
  voxelize_mean_backward(rec, map, grad_voxels, GradOut{out, false});
  return out;
}

}  // namespace uniplane::ops
