#include "engine/ops/bilinear_sample.h"

#include <algorithm>
#include <string>

#include "engine/ops/aliasing.h"
#include "engine/ops/basic.h"
#include "engine/ops/cell_binning.h"
#include "engine/ops/op_util.h"
#include "engine/ops/rows.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline_cache.h"

namespace uniplane::ops {

namespace {

constexpr const char* kOp = "bilinear_sample";
constexpr VkFormat kVec4 = VK_FORMAT_R32G32B32A32_SFLOAT;
constexpr VkFormat kVec2 = VK_FORMAT_R32G32_SFLOAT;
constexpr VkFormat kFloat = VK_FORMAT_R32_SFLOAT;

// Shared by every bilinear_sample shader (the first word is the invocation domain's row count).
struct Push {
  uint32_t rows;  // samples N·P, or texels N·H·W
  uint32_t points, height, width, channels, quads, border;
  uint32_t groups;  // ceil(quads / quad_group) for the shaders that group quads
};

// Quads of 4 channels per invocation in the forward and the image gather (spec constant): the footprint,
// or the list walk, is shared by the group. 8 covers C <= 32 in one invocation.
constexpr uint32_t kQuadGroup = 8;

struct Shape {
  int64_t n, h, w, c, p;
};

void require_shape(const Tensor& t, const uniplane::Shape& want, const char* what) {
  require(t.defined(), kOp, std::string(what) + " is undefined");
  require_dtype(t, DType::f32, kOp);
  require(t.shape() == want, kOp,
          std::string(what) + " '" + t.name() + "' is " + shape_string(t.shape()) + ", expected " +
              shape_string(want));
}

Shape check_inputs(const Tensor& image, const Tensor& points) {
  require(image.defined() && image.rank() == 4, kOp,
          "image must be (N, H, W, C), got " +
              (image.defined() ? shape_string(image.shape()) : std::string("none")));
  require_dtype(image, DType::f32, kOp);
  const Shape s{image.dim(0), image.dim(1), image.dim(2), image.dim(3), points.defined() ? points.dim(1) : 0};
  require(s.n >= 1 && s.h >= 1 && s.w >= 1 && s.c >= 1, kOp,
          "image " + shape_string(image.shape()) + " must have at least one image, pixel and channel");
  require(points.defined() && points.rank() == 3 && points.dim(0) == s.n && points.dim(2) == 2, kOp,
          "points must be (N, P, 2) with N = " + std::to_string(s.n) +
              (points.defined() ? ", got " + shape_string(points.shape()) : std::string(", got none")));
  require_dtype(points, DType::f32, kOp);
  const auto& caps = image.context().caps();
  const int64_t cells = s.n * (s.h + 1) * (s.w + 1);
  require(image.numel() < (int64_t(1) << 31) && s.n * s.p * std::max<int64_t>(s.c, 2) < (int64_t(1) << 31) &&
              cells < (int64_t(1) << 31),
          kOp, "tensors of 2^31 or more elements are not supported");
  require(uint64_t(image.numel()) <= caps.max_texel_buffer_elements &&
              uint64_t(s.n * s.p * s.c) <= caps.max_texel_buffer_elements,
          kOp, "image or output exceeds the device's texel buffer size");
  const uint64_t limit = loop_iteration_limit(caps);
  require(uint64_t(div_up(uint64_t(s.c), 4)) + 64 <= limit, kOp,
          std::to_string(s.c) + " channels need more loop iterations than device '" + caps.name + "' runs");
  return s;
}

uint32_t quad_group(const Shape& s) {
  return std::min<uint32_t>(kQuadGroup, div_up(uint64_t(s.c), 4));
}

Push push_of(const Shape& s, uint64_t rows, const BilinearSampleOptions& o) {
  return {uint32_t(rows),
          uint32_t(s.p),
          uint32_t(s.h),
          uint32_t(s.w),
          uint32_t(s.c),
          div_up(uint64_t(s.c), 4),
          o.padding == SamplePadding::border ? 1u : 0u,
          div_up(div_up(uint64_t(s.c), 4), quad_group(s))};
}

VkFormat rows_format(const Shape& s) {
  return s.c % 4 == 0 ? kVec4 : kFloat;
}

std::string shape_text(const Shape& s) {
  return std::to_string(s.p) + " points x " + shape_string({s.n, s.h, s.w, s.c});
}

// Backward to the image: bin under the corner cells (bin_points), sort the cells' samples
// (ops::cell_binning), gather per texel (gather_grad_image).
void image_gradient(vk::Recorder& rec, const Tensor& points, const Tensor& grad_out, const GradOut& dimage,
                    const Shape& s, const BilinearSampleOptions& o) {
  vk::Context& ctx = points.context();
  const int64_t samples = s.n * s.p, texels = s.n * s.h * s.w, cells = s.n * (s.h + 1) * (s.w + 1);
  require(uint64_t(cells) <= max_cells(ctx.caps()), kOp,
          shape_text(s) + ": too many pixels for the scan's loop limit on device '" + ctx.caps().name + "'");
  if (samples == 0) {
    if (!dimage.accumulate) fill(rec, dimage.tensor, 0.0f);
    return;
  }
  const Tensor entry_cell = Tensor::empty(ctx, {samples}, DType::i32, "bilinear_entry_cell");
  const Tensor entry_frac = Tensor::empty(ctx, {samples, 2}, DType::f32, "bilinear_entry_frac");
  const Tensor cell_count = Tensor::empty(ctx, {cells}, DType::u32, "bilinear_cell_count");
  const std::string shape = shape_text(s);
  fill_bits(rec, cell_count, 0u);
  const Push bp = push_of(s, uint64_t(samples), o);
  rec.dispatch(ctx.pipelines().get("bilinear_sample/bin_points", vk::SpecConstants().set(0, kLocal1D)),
               {points.arg(kVec2), entry_cell.arg(), entry_frac.arg(), cell_count.arg()}, bp,
               grid_1d(uint64_t(samples)), {"bilinear_bin", shape, 10.0 * samples, 24.0 * samples});
  const CellBins bins = cell_binning(rec, entry_cell, cell_count, {"bilinear", shape});
  const Tensor& offsets = bins.offsets;
  const Tensor& list = bins.list;
  const bool vec4 = s.c % 4 == 0;
  const Push gp = push_of(s, uint64_t(texels), o);
  const auto& gather =
      ctx.pipelines().get("bilinear_sample/gather_grad_image", vk::SpecConstants()
                                                                   .set(0, kLocal1D)
                                                                   .set_bool(1, vec4)
                                                                   .set_bool(2, dimage.accumulate)
                                                                   .set(3, max_entries_per_cell(ctx.caps()))
                                                                   .set(4, quad_group(s)));
  // Each sample is revisited by its 4 texels: weight (3 flops) and a multiply-add per channel.
  rec.dispatch(gather,
               {grad_out.arg(rows_format(s)), offsets.arg(VK_FORMAT_R32_UINT), list.arg(VK_FORMAT_R32_UINT),
                entry_frac.arg(kFloat), dimage.tensor.arg()},
               gp, grid_1d(uint64_t(texels) * gp.groups),
               {"bilinear_gather_grad_image", shape, 4.0 * samples * (3.0 + 2.0 * s.c),
                4.0 * double(texels) * s.c * (dimage.accumulate ? 2 : 1) + 4.0 * double(samples) * s.c +
                    12.0 * samples + 8.0 * cells});
}

}  // namespace

void bilinear_sample(vk::Recorder& rec, const Tensor& image, const Tensor& points, const Tensor& out,
                     const Tensor& valid, const BilinearSampleOptions& options) {
  const Shape s = check_inputs(image, points);
  require_shape(out, {s.n, s.p, s.c}, "out");
  require_safe_alias(out, image, false, kOp);
  require_safe_alias(out, points, false, kOp);
  if (valid.defined()) require_shape(valid, {s.n, s.p}, "valid");
  const int64_t samples = s.n * s.p;
  if (samples == 0) return;
  vk::Context& ctx = image.context();
  const bool vec4 = s.c % 4 == 0;
  const Push push = push_of(s, uint64_t(samples), options);
  const auto& pipe = ctx.pipelines().get("bilinear_sample/forward", vk::SpecConstants()
                                                                        .set(0, kLocal1D)
                                                                        .set_bool(1, vec4)
                                                                        .set_bool(2, valid.defined())
                                                                        .set(3, quad_group(s)));
  // Per sample: the footprint (~10 flops per quad) and 4 multiply-adds per channel. Bytes: the image once,
  // the points, the outputs.
  rec.dispatch(
      pipe,
      {image.arg(rows_format(s)), points.arg(kVec2), out.arg(), valid.defined() ? valid.arg() : out.arg()},
      push, grid_1d(uint64_t(samples) * push.groups),
      {kOp, shape_text(s), double(samples) * (10.0 * push.groups + 8.0 * s.c),
       double(image.bytes()) + 8.0 * samples + 4.0 * samples * s.c + (valid.defined() ? 4.0 * samples : 0)});
}

void bilinear_sample_backward(vk::Recorder& rec, const Tensor& image, const Tensor& points,
                              const Tensor& grad_out, const BilinearSampleGrads& grads,
                              const BilinearSampleOptions& options) {
  const Shape s = check_inputs(image, points);
  require_shape(grad_out, {s.n, s.p, s.c}, "grad_out");
  const GradOut& di = grads.dimage;
  const GradOut& dp = grads.dpoints;
  if (di.tensor.defined()) {
    require_shape(di.tensor, image.shape(), "dimage");
    require_safe_alias(di.tensor, grad_out, false, kOp);
    require_safe_alias(di.tensor, points, false, kOp);
  }
  if (dp.tensor.defined()) {
    require_shape(dp.tensor, points.shape(), "dpoints");
    require_safe_alias(dp.tensor, grad_out, false, kOp);
    require_safe_alias(dp.tensor, image, false, kOp);
  }
  if (di.tensor.defined()) image_gradient(rec, points, grad_out, di, s, options);
  const int64_t samples = s.n * s.p;
  if (!dp.tensor.defined() || samples == 0) return;
  vk::Context& ctx = image.context();
  const Push push = push_of(s, uint64_t(samples), options);
  const auto& pipe = ctx.pipelines().get("bilinear_sample/grad_points", vk::SpecConstants()
                                                                            .set(0, kLocal1D)
                                                                            .set_bool(1, s.c % 4 == 0)
                                                                            .set_bool(2, dp.accumulate)
                                                                            .set(3, quad_group(s)));
  // Per sample: 4 taps and the gradient of the grad_out pairing (8 flops per channel and axis).
  rec.dispatch(pipe,
               {image.arg(rows_format(s)), points.arg(kVec2), grad_out.arg(rows_format(s)), dp.tensor.arg()},
               push, grid_1d(uint64_t(samples)),
               {"bilinear_grad_points", shape_text(s), double(samples) * (10.0 + 16.0 * s.c),
                double(samples) * (4.0 * 4 * s.c + 4.0 * s.c + 8.0 * (dp.accumulate ? 3 : 2))});
}

}  // namespace uniplane::ops
