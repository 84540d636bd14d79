#include "engine/ops/backproject.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/ops/basic.h"
#include "engine/ops/cell_binning.h"
#include "engine/ops/op_util.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline_cache.h"

namespace uniplane::ops {

namespace {

constexpr const char* kOp = "backproject";
constexpr VkFormat kVec4 = VK_FORMAT_R32G32B32A32_SFLOAT;
constexpr VkFormat kIvec4 = VK_FORMAT_R32G32B32A32_SINT;

struct Shape4 {
  uint32_t views, height, width, channels, quads;
};

// The validity box {u_lo, v_lo, u_hi, v_hi} (project.glsl), 4 scalars so it needs no vec4 alignment.
struct Box {
  float u_lo, v_lo, u_hi, v_hi;
};
struct ForwardPush {
  uint32_t voxels;
  Shape4 s;
  float eps;
  uint32_t groups;
  Box box;
};
struct BinPush {
  uint32_t voxels;
  Shape4 s;
  Box box;
};
struct GatherPush {
  uint32_t texels;
  Shape4 s;
  uint32_t groups;
};

// Quads of 4 channels per invocation in the forward and the gather (spec constant 2): the projection, or
// the entry lookups, are shared by the group.
constexpr uint32_t kQuadGroup = 4;
uint32_t quad_group(const Shape4& s) {
  return std::min(kQuadGroup, s.quads);
}

const vk::Pipeline& pipeline(vk::Context& ctx, const char* shader) {
  return ctx.pipelines().get(shader, vk::SpecConstants().set(0, kLocal1D));
}
// Shaders with a vec4 path (spec constant 1) for C % 4 == 0 and, where they have one, a quad group
// (spec constant 2).
const vk::Pipeline& sampling_pipeline(vk::Context& ctx, const char* shader, bool vec4, uint32_t group = 0,
                                      uint32_t max_cell = 0) {
  vk::SpecConstants spec = vk::SpecConstants().set(0, kLocal1D).set_bool(1, vec4);
  if (group > 0) spec.set(2, group);
  if (max_cell > 0) spec.set(3, max_cell);
  return ctx.pipelines().get(shader, spec);
}

Shape4 check_inputs(const FragmentGrid& grid, const VoxelLevel& level, const Tensor& features,
                    const std::vector<BackprojectView>& views) {
  require(level.coords.defined() && level.coords.rank() == 2 && level.coords.dim(1) == 4, kOp,
          "voxel coordinates must be an (N, 4) tensor");
  require_dtype(level.coords, DType::i32, kOp);
  require(level.stride >= 1, kOp, "level stride must be >= 1");
  for (double o : grid.origin) require(std::isfinite(o), kOp, "fragment origin must be finite");
  require(std::isfinite(grid.voxel_size) && grid.voxel_size > 0, kOp, "voxel size must be positive");
  require(features.defined() && features.rank() == 4, kOp,
          "features must be a (V, H, W, C) tensor, got " +
              (features.defined() ? shape_string(features.shape()) : std::string("none")));
  require_dtype(features, DType::f32, kOp);
  const int64_t V = features.dim(0), H = features.dim(1), W = features.dim(2), C = features.dim(3);
  require(V >= 1 && C >= 1, kOp, "features need at least one view and one channel");
  require(H >= 2 && W >= 2, kOp, "feature maps must be at least 2x2 (the sampling grid spans W-1 x H-1)");
  require(int64_t(views.size()) == V, kOp,
          std::to_string(views.size()) + " cameras for " + std::to_string(V) + " feature maps");
  const auto& caps = features.context().caps();
  require(
      features.numel() <= int64_t(caps.max_texel_buffer_elements) && features.numel() < (int64_t(1) << 31),
      kOp, "features " + shape_string(features.shape()) + " exceed one texel buffer");
  require(level.size() * V < (int64_t(1) << 31) && level.size() * C < (int64_t(1) << 31), kOp,
          "too many voxels for 32-bit indexing");
  for (size_t v = 0; v < views.size(); ++v) {
    const auto& K = views[v].K;
    const auto& T = views[v].world_to_camera;
    const std::string which = "view " + std::to_string(v) + ": ";
    for (double x : K) require(std::isfinite(x), kOp, which + "intrinsics contain a non-finite value");
    for (double x : T) require(std::isfinite(x), kOp, which + "world-to-camera contains a non-finite value");
    require(K[6] == 0 && K[7] == 0 && K[8] == 1, kOp, which + "intrinsics' last row must be 0 0 1");
    require(T[12] == 0 && T[13] == 0 && T[14] == 0 && T[15] == 1, kOp,
            which + "world-to-camera bottom row must be 0 0 0 1");
  }
  return {uint32_t(V), uint32_t(H), uint32_t(W), uint32_t(C), uint32_t((C + 3) / 4)};
}

// (V, 12) rows of P = K [R | t] · [voxel_size·I | origin], so P · (c, 1) = (u·z, v·z, z) for voxel
// coordinates c; folded in double, rounded once.
Tensor camera_tensor(vk::Context& ctx, const FragmentGrid& grid, const std::vector<BackprojectView>& views) {
  std::vector<float> cams;
  for (const BackprojectView& view : views) {
    double KT[3][4];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) {
        double s = 0;
        for (int k = 0; k < 3; ++k) s += view.K[size_t(r * 3 + k)] * view.world_to_camera[size_t(k * 4 + c)];
        KT[r][c] = s;
      }
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) cams.push_back(float(KT[r][c] * grid.voxel_size));
      cams.push_back(float(KT[r][0] * grid.origin[0] + KT[r][1] * grid.origin[1] + KT[r][2] * grid.origin[2] +
                           KT[r][3]));
    }
  }
  return Tensor::from(ctx, {int64_t(views.size()), 12}, cams, "backproject_cameras");
}

Box validity_box(const Shape4& s, const BackprojectOptions& o) {
  const double W1 = s.width - 1.0, H1 = s.height - 1.0;
  if (!o.valid_box) return {0.0f, 0.0f, float(W1), float(H1)};
  const auto& b = *o.valid_box;
  for (double x : b) require(std::isfinite(x), kOp, "valid_box must be finite");
  require(b[0] <= 0 && b[1] <= 0 && b[2] >= W1 && b[3] >= H1, kOp,
          "valid_box must contain the texel-centre span [0, W-1] x [0, H-1]");
  return {float(b[0]), float(b[1]), float(b[2]), float(b[3])};
}

void require_nc(const Tensor& t, int64_t n, int64_t c, const char* what) {
  require(t.defined() && t.shape() == Shape{n, c}, kOp,
          std::string(what) + " must be " + shape_string({n, c}) +
              (t.defined() ? ", got " + shape_string(t.shape()) : std::string(", got none")));
  require_dtype(t, DType::f32, kOp);
}

}  // namespace

std::array<double, 4> image_frustum_box(int width, int height, int image_width, int image_height) {
  require(width >= 1 && height >= 1 && image_width >= width && image_height >= height, kOp,
          "image_frustum_box: the image (" + std::to_string(image_width) + "x" +
              std::to_string(image_height) + ") must be at least as large as the feature map (" +
              std::to_string(width) + "x" + std::to_string(height) + ")");
  const double sx = double(width) / image_width, sy = double(height) / image_height;
  return {-0.5 * sx, -0.5 * sy, (image_width - 0.5) * sx, (image_height - 0.5) * sy};
}

BackprojectResult backproject(vk::Recorder& rec, const FragmentGrid& grid, const VoxelLevel& level,
                              const Tensor& features, const std::vector<BackprojectView>& views,
                              const BackprojectOptions& options) {
  const Shape4 s = check_inputs(grid, level, features, views);
  const Box box = validity_box(s, options);
  require(std::isfinite(options.std_epsilon) && options.std_epsilon > 0, kOp, "std_epsilon must be > 0");
  vk::Context& ctx = features.context();
  const int64_t N = level.size(), C = s.channels;
  BackprojectResult out{Tensor::empty(ctx, {N, C}, DType::f32, "backproject_mean"),
                        Tensor::empty(ctx, {N, C}, DType::f32, "backproject_std"),
                        Tensor::empty(ctx, {N}, DType::i32, "backproject_count"),
                        Tensor::empty(ctx, {N}, DType::f32, "backproject_depth")};
  if (N == 0) return out;
  const Tensor cams = camera_tensor(ctx, grid, views);
  const Tensor depth_raw = Tensor::empty(ctx, {N}, DType::f32, "backproject_depth_raw");
  const Tensor stats = Tensor::empty(ctx, {2}, DType::f32, "backproject_depth_stats");
  const bool vec4 = C % 4 == 0;
  const std::string shape = std::to_string(N) + " voxels x " + shape_string(features.shape());
  const double nv = double(N) * s.views;
  // Per voxel and view: projection (~20 flops per quad group) and, per channel, a bilinear sample (7)
  // and the Welford update (6). Bytes: the feature maps once, coordinates, the outputs.
  const uint32_t qg = quad_group(s);
  const ForwardPush fp{uint32_t(N), s, float(options.std_epsilon), div_up(s.quads, qg), box};
  rec.dispatch(sampling_pipeline(ctx, "backproject/forward", vec4, qg),
               {features.arg(vec4 ? kVec4 : VK_FORMAT_UNDEFINED), cams.arg(kVec4), level.coords.arg(kIvec4),
                out.mean.arg(), out.std.arg(), out.count.arg(), depth_raw.arg()},
               fp, grid_1d(uint64_t(N) * fp.groups),
               {"backproject_forward", shape, nv * (20.0 * fp.groups + 13.0 * C),
                double(features.bytes()) + 16.0 * N + 4.0 * N * (2 * C + 2)});
  const struct { uint32_t voxels; } np{uint32_t(N)};
  rec.dispatch(ctx.pipelines().get("backproject/depth_stats"), {depth_raw.arg(), stats.arg()}, np, {1, 1, 1},
               {"backproject_depth_stats", std::to_string(N), 5.0 * N, 8.0 * N});
  rec.dispatch(pipeline(ctx, "backproject/depth_normalise"), {depth_raw.arg(), stats.arg(), out.depth.arg()},
               np, grid_1d(np.voxels), {"backproject_depth_normalise", std::to_string(N), 2.0 * N, 8.0 * N});
  return out;
}

void backproject_backward(vk::Recorder& rec, const FragmentGrid& grid, const VoxelLevel& level,
                          const Tensor& features, const std::vector<BackprojectView>& views,
                          const BackprojectResult& forward, const Tensor& grad_mean, const Tensor& grad_std,
                          const Tensor& grad_features, const BackprojectOptions& options) {
  const Shape4 s = check_inputs(grid, level, features, views);
  const Box box = validity_box(s, options);
  vk::Context& ctx = features.context();
  const int64_t N = level.size(), C = s.channels;
  require_nc(forward.mean, N, C, "forward mean");
  require_nc(forward.std, N, C, "forward std");
  require_nc(grad_mean, N, C, "grad_mean");
  require_nc(grad_std, N, C, "grad_std");
  require(forward.count.defined() && forward.count.shape() == Shape{N}, kOp, "forward count must be (N)");
  require_dtype(forward.count, DType::i32, kOp);
  require(grad_features.defined() && grad_features.shape() == features.shape(), kOp,
          "grad_features must have the shape of features " + shape_string(features.shape()));
  require_dtype(grad_features, DType::f32, kOp);
  const int64_t texels = int64_t(s.views) * s.height * s.width;
  if (N == 0) {
    fill(rec, grad_features, 0.0f);
    return;
  }
  const int64_t entries = N * s.views;
  const Tensor cams = camera_tensor(ctx, grid, views);
  const Tensor entry_cell = Tensor::empty(ctx, {entries}, DType::i32, "backproject_entry_cell");
  const Tensor entry_frac = Tensor::empty(ctx, {entries, 2}, DType::f32, "backproject_entry_frac");
  const Tensor cell_count = Tensor::empty(ctx, {texels}, DType::u32, "backproject_cell_count");
  const std::string shape = std::to_string(N) + " voxels x " + shape_string(features.shape());

  fill_bits(rec, cell_count, 0u);
  const BinPush bp{uint32_t(N), s, box};
  rec.dispatch(
      pipeline(ctx, "backproject/bin_samples"),
      {cams.arg(kVec4), level.coords.arg(kIvec4), entry_cell.arg(), entry_frac.arg(), cell_count.arg()}, bp,
      grid_1d(uint64_t(entries)), {"backproject_bin", shape, 25.0 * entries, 16.0 * N + 16.0 * entries});
  const CellBins bins = cell_binning(rec, entry_cell, cell_count, {"backproject", shape});
  const Tensor& offsets = bins.offsets;
  const Tensor& list = bins.list;
  const Tensor coef = Tensor::empty(ctx, {N * s.quads * 2, 4}, DType::f32, "backproject_grad_coef");
  const struct { uint32_t voxels, channels, quads; } kp{uint32_t(N), s.channels, s.quads};
  const bool vec4 = C % 4 == 0;
  const VkFormat nc_format = vec4 ? kVec4 : VK_FORMAT_UNDEFINED;
  rec.dispatch(sampling_pipeline(ctx, "backproject/grad_coefficients", vec4),
               {forward.count.arg(), forward.std.arg(nc_format), grad_mean.arg(nc_format),
                grad_std.arg(nc_format), coef.arg()},
               kp, grid_1d(uint64_t(N) * s.quads),
               {"backproject_grad_coef", shape, 3.0 * N * C, 12.0 * N * C + 32.0 * N * s.quads});
  const uint32_t qg = quad_group(s);
  const GatherPush gp{uint32_t(texels), s, div_up(s.quads, qg)};
  // Each valid sample is revisited by its 4 texels: weight, bilinear recompute (7 flops per channel) and
  // the gradient c1 + c2 · (s - m) (4 per channel).
  rec.dispatch(sampling_pipeline(ctx, "backproject/gather_grad", vec4, qg, max_entries_per_cell(ctx.caps())),
               {features.arg(vec4 ? kVec4 : VK_FORMAT_UNDEFINED), offsets.arg(), list.arg(), entry_frac.arg(),
                coef.arg(kVec4), forward.mean.arg(nc_format), grad_features.arg()},
               gp, grid_1d(uint64_t(texels) * gp.groups),
               {"backproject_gather", shape, 4.0 * entries * (4.0 + 11.0 * C),
                2.0 * double(features.bytes()) + (32.0 * s.quads + 4.0 * C) * N + 12.0 * entries});
}

}  // namespace uniplane::ops
