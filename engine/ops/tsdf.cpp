#include "engine/ops/tsdf.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/ops/basic.h"
#include "engine/ops/op_util.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline_cache.h"

namespace uniplane::ops {

namespace {

constexpr const char* kOp = "tsdf";

struct IntegratePush {
  float base[4];
  float step_x[4];
  float step_y[4];
  float step_z[4];
  float intr[4];
  uint32_t nx, ny, z0, count;
  uint32_t width, height;
  float trunc;
  float max_weight;
  float behind;
  uint32_t dropoff;
};
static_assert(sizeof(IntegratePush) == 120, "push constants must stay within 128 bytes");

// World-to-camera [R | t] of a camera-to-world pose [Rc | c]: R = Rcᵀ, t = −Rcᵀ c.
void world_to_camera(const std::array<double, 16>& c2w, double R[3][3], double t[3]) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R[r][c] = c2w[size_t(c * 4 + r)];
  for (int r = 0; r < 3; ++r) t[r] = -(R[r][0] * c2w[3] + R[r][1] * c2w[7] + R[r][2] * c2w[11]);
}

void check_view(const TsdfView& view) {
  for (double v : view.K) require(std::isfinite(v), kOp, "intrinsics contain a non-finite value");
  for (double v : view.camera_to_world) require(std::isfinite(v), kOp, "pose contains a non-finite value");
  require(view.K[0] > 0 && view.K[4] > 0, kOp, "intrinsics need fx > 0 and fy > 0");
  require(view.K[1] == 0 && view.K[3] == 0 && view.K[6] == 0 && view.K[7] == 0 && view.K[8] == 1, kOp,
          "intrinsics must be [fx 0 cx; 0 fy cy; 0 0 1] (no skew)");
  const auto& P = view.camera_to_world;
  require(P[12] == 0 && P[13] == 0 && P[14] == 0 && P[15] == 1, kOp, "pose bottom row must be 0 0 0 1");
}

}  // namespace

TsdfVolume::TsdfVolume(vk::Context& ctx, const TsdfGrid& grid, const TsdfOptions& options)
    : ctx_(ctx), grid_(grid), options_(options) {
  for (int a = 0; a < 3; ++a) {
    require(grid.dims[size_t(a)] > 0, kOp, "volume dimensions must be positive");
    require(std::isfinite(grid.origin[size_t(a)]), kOp, "volume origin must be finite");
  }
  require(std::isfinite(grid.voxel_size) && grid.voxel_size > 0, kOp, "voxel size must be positive");
  require(std::isfinite(options.truncation) && options.truncation > 0, kOp, "truncation must be positive");
  require(options.max_weight >= 0, kOp, "max_weight must be >= 0");
  require(std::isfinite(options.behind_truncation) && options.behind_truncation >= 0 &&
              options.behind_truncation <= options.truncation,
          kOp, "behind_truncation must be in [0, truncation] (0: the truncation)");
  const int64_t layer = grid.dims[0] * grid.dims[1];
  // Each slab array is bound whole as one texel buffer: its bytes must fit maxStorageBufferRange as well
  // (so it can also be bound as a storage buffer, e.g. by fill) and its texels maxTexelBufferElements.
  const auto& caps = ctx.caps();
  int64_t limit =
      std::min<int64_t>(int64_t(caps.max_storage_buffer_range) / 4, int64_t(caps.max_texel_buffer_elements));
  limit = std::min<int64_t>(limit, int64_t(caps.max_memory_allocation_size / 4));
  limit = std::min<int64_t>(limit, int64_t(INT32_MAX));  // imageBuffer coordinates are int
  if (options.max_slab_voxels > 0) limit = std::min(limit, options.max_slab_voxels);
  require(layer <= limit, kOp,
          "one z-layer of " + std::to_string(grid.dims[0]) + "x" + std::to_string(grid.dims[1]) +
              " voxels exceeds the slab limit of " + std::to_string(limit) +
              " voxels (maxStorageBufferRange / maxTexelBufferElements); use a coarser voxel size");
  layers_per_slab_ = std::min<int64_t>(grid.dims[2], limit / layer);
  for (int64_t z0 = 0; z0 < grid.dims[2]; z0 += layers_per_slab_) {
    Slab s;
    s.z0 = z0;
    s.nz = std::min(layers_per_slab_, grid.dims[2] - z0);
    const int64_t n = s.nz * layer;
    // Built with append: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string here.
    std::string tag("[");
    tag.append(std::to_string(s.z0)).append(":").append(std::to_string(s.z0 + s.nz)).append("]");
    s.tsdf = Tensor::empty(ctx, {n}, DType::f32, "tsdf" + tag);
    s.weight = Tensor::empty(ctx, {n}, DType::f32, "tsdf_weight" + tag);
    if (options.color) {
      s.color = Tensor::empty(ctx, {n}, DType::u32, "tsdf_color" + tag);
      s.color_weight = Tensor::empty(ctx, {n}, DType::f32, "tsdf_color_weight" + tag);
    }
    slabs_.push_back(std::move(s));
  }
}

void TsdfVolume::reset(vk::Recorder& rec) {
  for (const Slab& s : slabs_) {
    fill(rec, s.tsdf, 1.0f);
    fill(rec, s.weight, 0.0f);
    if (s.color.defined()) {
      fill_bits(rec, s.color, 0u);
      fill(rec, s.color_weight, 0.0f);
    }
  }
}

void TsdfVolume::integrate(vk::Recorder& rec, const Tensor& depth, const TsdfView& view,
                           const Tensor& color) {
  require(depth.defined() && depth.rank() == 2, kOp, "depth must be an (H, W) tensor");
  require_dtype(depth, DType::f32, kOp);
  const int64_t H = depth.dim(0), W = depth.dim(1);
  require(H > 0 && W > 0, kOp, "depth image is empty");
  require(options_.color == color.defined(), kOp,
          options_.color ? "this volume fuses colour: pass the colour image"
                         : "this volume does not fuse colour (TsdfOptions::color is false)");
  if (color.defined()) {
    require_dtype(color, DType::u32, kOp);
    require(color.rank() == 2 && color.dim(0) == H && color.dim(1) == W, kOp,
            "colour image " + shape_string(color.shape()) + " must match the depth image " +
                shape_string(depth.shape()));
  }
  check_view(view);

  double R[3][3], t[3];
  world_to_camera(view.camera_to_world, R, t);
  IntegratePush push{};
  const double vs = grid_.voxel_size;
  for (int r = 0; r < 3; ++r) {
    push.base[r] =
        float(R[r][0] * grid_.origin[0] + R[r][1] * grid_.origin[1] + R[r][2] * grid_.origin[2] + t[r]);
    push.step_x[r] = float(R[r][0] * vs);
    push.step_y[r] = float(R[r][1] * vs);
    push.step_z[r] = float(R[r][2] * vs);
  }
  push.intr[0] = float(view.K[0]);
  push.intr[1] = float(view.K[4]);
  push.intr[2] = float(view.K[2]);
  push.intr[3] = float(view.K[5]);
  push.nx = checked_u32(grid_.dims[0], kOp, "volume x size");
  push.ny = checked_u32(grid_.dims[1], kOp, "volume y size");
  push.width = checked_u32(W, kOp, "depth width");
  push.height = checked_u32(H, kOp, "depth height");
  push.trunc = float(options_.truncation);
  push.max_weight = options_.max_weight;
  push.behind = float(options_.behind_truncation > 0 ? options_.behind_truncation : options_.truncation);
  push.dropoff = options_.behind_dropoff ? 1u : 0u;

  const char* shader = options_.color ? "tsdf/integrate_color" : "tsdf/integrate";
  const vk::Pipeline& pipe = ctx_.pipelines().get(shader, vk::SpecConstants().set(0, kLocal1D));
  const std::string shape = shape_string(depth.shape()) + "->" + std::to_string(grid_.dims[0]) + "x" +
                            std::to_string(grid_.dims[1]) + "x" + std::to_string(grid_.dims[2]);
  for (const Slab& s : slabs_) {
    push.z0 = uint32_t(s.z0);
    push.count = checked_u32(s.tsdf.numel(), kOp, "slab voxel count");
    std::vector<vk::Arg> args{depth.arg()};
    if (options_.color) args.push_back(color.arg());
    args.push_back(s.tsdf.arg());
    args.push_back(s.weight.arg());
    if (options_.color) {
      args.push_back(s.color.arg());
      args.push_back(s.color_weight.arg());
    }
    // ~40 flops per voxel to place and project it; reads and writes tsdf and weight (and colour).
    const double n = double(push.count);
    const double bytes = n * (options_.color ? 36.0 : 20.0);
    rec.dispatch(pipe, std::move(args), push, grid_1d(push.count),
                 {options_.color ? "tsdf_integrate_color" : "tsdf_integrate", shape, 40.0 * n, bytes});
  }
}

TsdfHostVolume TsdfVolume::download() const {
  TsdfHostVolume out;
  out.grid = grid_;
  out.truncation = options_.truncation;
  const size_t total = size_t(grid_.voxel_count());
  out.tsdf.reserve(total);
  out.weight.reserve(total);
  if (options_.color) out.color.reserve(total);
  for (const Slab& s : slabs_) {
    const auto t = s.tsdf.download<float>();
    const auto w = s.weight.download<float>();
    out.tsdf.insert(out.tsdf.end(), t.begin(), t.end());
    out.weight.insert(out.weight.end(), w.begin(), w.end());
    if (options_.color) {
      const auto c = s.color.download<uint32_t>();
      out.color.insert(out.color.end(), c.begin(), c.end());
    }
  }
  return out;
}

std::vector<uint32_t> pack_rgb8(const uint8_t* rgb, size_t pixels) {
  std::vector<uint32_t> out(pixels);
  for (size_t i = 0; i < pixels; ++i)
    out[i] = uint32_t(rgb[3 * i]) | (uint32_t(rgb[3 * i + 1]) << 8) | (uint32_t(rgb[3 * i + 2]) << 16);
  return out;
}

}  // namespace uniplane::ops
