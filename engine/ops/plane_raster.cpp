#include "engine/ops/plane_raster.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "engine/ops/aliasing.h"
#include "engine/ops/op_util.h"
#include "engine/ops/rows.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline_cache.h"

namespace uniplane::ops {

namespace {

constexpr const char* kOp = "plane_raster";
constexpr uint32_t kBlock = 1024;       // pixels per pass-2 partial sum
constexpr uint32_t kRecordFloats = 20;  // per (pixel, plane) in pass 1
constexpr VkFormat kVec4 = VK_FORMAT_R32G32B32A32_SFLOAT;

// Shared by forward.comp, grad_records.comp and grad_partials.comp (raster_common.glsl).
struct Push {
  uint32_t views, height, width, planes, bins;
  uint32_t pixel_begin, pixel_count;
  uint32_t block_begin;
  float tau, near_t, parallel_eps;
  float bg_r, bg_g, bg_b;
  uint32_t tex_t, tex_r;
  float depth_softness;
};

struct Shape {
  int64_t v, h, w, p, k, tt = 1, tr = 1;
  int64_t texels() const { return tt * tr; }
  int64_t pixels() const { return v * h * w; }
};

std::string got(const Tensor& t) {
  return t.defined() ? shape_string(t.shape()) : std::string("none");
}

void require_f32(const Tensor& t, const uniplane::Shape& want, const char* what) {
  require(t.defined() && t.shape() == want, kOp,
          std::string(what) + " must be " + shape_string(want) + ", got " + got(t));
  require_dtype(t, DType::f32, kOp);
}

Shape check_inputs(const RasterCameras& cam, const RasterPlanes& pl, const PlaneRasterOptions& o) {
  require(cam.intrinsics.defined() && cam.intrinsics.rank() == 2 && cam.intrinsics.dim(1) == 4, kOp,
          "intrinsics must be (V, 4) = fx, fy, cx, cy, got " + got(cam.intrinsics));
  const int64_t v = cam.intrinsics.dim(0);
  require(v >= 1, kOp, "at least one view is needed");
  require_f32(cam.intrinsics, {v, 4}, "intrinsics");
  require_f32(cam.cam_to_world, {v, 4, 4}, "cam_to_world");
  require(cam.height >= 1 && cam.width >= 1, kOp,
          "image size " + std::to_string(cam.width) + "x" + std::to_string(cam.height) + " must be positive");
  require(pl.normals.defined() && pl.normals.rank() == 2, kOp,
          "normals must be (P, 3), got " + got(pl.normals));
  const int64_t p = pl.normals.dim(0);
  require(
      p >= 1 && p <= kMaxRasterPlanes, kOp,
      std::to_string(p) + " planes: between 1 and " + std::to_string(kMaxRasterPlanes) + " are supported");
  require_f32(pl.normals, {p, 3}, "normals");
  require_f32(pl.offsets, {p}, "offsets");
  require_f32(pl.centres, {p, 3}, "centres");
  require_f32(pl.axes, {p, 3}, "axes");
  require(
      pl.colours.defined() && (pl.colours.rank() == 2 || pl.colours.rank() == 4) && pl.colours.dim(0) == p &&
          pl.colours.dim(pl.colours.rank() - 1) == 3,
      kOp,
      "colours must be (P, 3) or (P, T, R, 3) with P = " + std::to_string(p) + ", got " + got(pl.colours));
  require_dtype(pl.colours, DType::f32, kOp);
  const int64_t tt = pl.colours.rank() == 4 ? pl.colours.dim(1) : 1;
  const int64_t tr = pl.colours.rank() == 4 ? pl.colours.dim(2) : 1;
  require(tt >= 1 && tr >= 1 && tt * tr <= kMaxRasterTexels && tt < 65536 && tr < 65536, kOp,
          "colour texture " + got(pl.colours) + ": T, R >= 1 and T·R <= " + std::to_string(kMaxRasterTexels) +
              " are supported");
  if (tr > 1 || pl.texture_radius.defined()) require_f32(pl.texture_radius, {p}, "texture_radius");
  require(pl.radii.defined() && pl.radii.rank() == 2 && pl.radii.dim(0) == p, kOp,
          "radii must be (P, K) with P = " + std::to_string(p) + ", got " + got(pl.radii));
  const int64_t k = pl.radii.dim(1);
  require(k >= 1 && k <= kMaxRasterBins, kOp,
          std::to_string(k) + " boundary bins: between 1 and " + std::to_string(kMaxRasterBins) +
              " are supported");
  require_dtype(pl.radii, DType::f32, kOp);
  require(std::isfinite(o.tau) && o.tau > 0.0f, kOp, "tau must be positive and finite");
  require(std::isfinite(o.depth_softness) && o.depth_softness >= 0.0f, kOp,
          "depth_softness must be finite and >= 0");
  require(std::isfinite(o.near) && o.near >= 0.0f, kOp, "near must be non-negative and finite");
  require(std::isfinite(o.parallel_eps) && o.parallel_eps >= 0.0f && o.parallel_eps < 1.0f, kOp,
          "parallel_eps must lie in [0, 1)");
  const Shape s{v, cam.height, cam.width, p, k, tt, tr};
  require(s.pixels() < (int64_t(1) << 31), kOp,
          std::to_string(s.pixels()) + " pixels: fewer than 2^31 are supported");
  return s;
}

Push push_of(const Shape& s, const PlaneRasterOptions& o, uint64_t begin, uint64_t count) {
  return {uint32_t(s.v),   uint32_t(s.h),   uint32_t(s.w),   uint32_t(s.p),
          uint32_t(s.k),   uint32_t(begin), uint32_t(count), 0u,
          o.tau,           o.near,          o.parallel_eps,  o.background[0],
          o.background[1], o.background[2], uint32_t(s.tt),  uint32_t(s.tr),
          o.depth_softness};
}

std::string shape_text(const Shape& s) {
  return std::to_string(s.p) + " planes x " + std::to_string(s.k) + " bins x " + std::to_string(s.tt) + "x" +
         std::to_string(s.tr) + " texels -> " + shape_string({s.v, s.h, s.w});
}

// The planes packed for the hit test, (P, 3) rgba32f texels (plane_pack.comp).
Tensor pack_planes(vk::Recorder& rec, const RasterPlanes& pl, const Shape& s) {
  vk::Context& ctx = pl.radii.context();
  const Tensor packed = Tensor::empty(ctx, {s.p, 3, 4}, DType::f32, "plane_raster_packed");
  const bool extent = pl.texture_radius.defined();
  const struct { uint32_t planes, bins, has_extent; } push{uint32_t(s.p), uint32_t(s.k), extent ? 1u : 0u};
  rec.dispatch(ctx.pipelines().get("plane_raster/plane_pack", vk::SpecConstants().set(0, kLocal1D)),
               {pl.normals.arg(), pl.offsets.arg(), pl.centres.arg(), pl.axes.arg(), pl.radii.arg(),
                packed.arg(), extent ? pl.texture_radius.arg() : pl.radii.arg()},
               push, grid_1d(uint64_t(s.p)),
               {"plane_raster_pack", shape_text(s), double(s.p * s.k), 4.0 * double(s.p * (10 + s.k + 12))});
  return packed;
}

std::vector<vk::Arg> input_args(const RasterCameras& cam, const RasterPlanes& pl, const Tensor& packed) {
  return {cam.intrinsics.arg(), cam.cam_to_world.arg(), packed.arg(kVec4), pl.radii.arg(), pl.colours.arg()};
}

// Input bytes read per pixel: every plane's parameters once (uniform across the pixels of a dispatch).
double plane_bytes(const Shape& s) {
  return 4.0 * double(s.p) * (10.0 + double(s.k) + 3.0 * double(s.texels()));
}

}  // namespace

void plane_raster(vk::Recorder& rec, const RasterCameras& cameras, const RasterPlanes& planes,
                  const RasterOutputs& out, const PlaneRasterOptions& options) {
  const Shape s = check_inputs(cameras, planes, options);
  require_f32(out.colour, {s.v, s.h, s.w, 3}, "colour");
  if (out.depth.defined()) require_f32(out.depth, {s.v, s.h, s.w}, "depth");
  if (out.front_id.defined()) {
    require(out.front_id.shape() == uniplane::Shape{s.v, s.h, s.w}, kOp,
            "front_id must be " + shape_string({s.v, s.h, s.w}) + ", got " + got(out.front_id));
    require_dtype(out.front_id, DType::i32, kOp);
  }
  for (const Tensor* t : {&out.colour, &out.depth, &out.front_id}) {
    if (!t->defined()) continue;
    for (const Tensor* in :
         {&cameras.intrinsics, &cameras.cam_to_world, &planes.normals, &planes.offsets, &planes.centres,
          &planes.axes, &planes.radii, &planes.colours, &planes.texture_radius})
      if (in->defined()) require_safe_alias(*t, *in, false, kOp);
  }
  vk::Context& ctx = cameras.intrinsics.context();
  const auto& pipe = ctx.pipelines().get("plane_raster/forward", vk::SpecConstants()
                                                                     .set(0, kLocal1D)
                                                                     .set(1, uint32_t(s.p))
                                                                     .set_bool(2, out.depth.defined())
                                                                     .set_bool(3, out.front_id.defined()));
  auto args = input_args(cameras, planes, pack_planes(rec, planes, s));
  args.push_back(out.colour.arg());
  args.push_back(out.depth.defined() ? out.depth.arg() : out.colour.arg());
  args.push_back(out.front_id.defined() ? out.front_id.arg() : out.colour.arg());
  const uint64_t pixels = uint64_t(s.pixels());
  const Push push = push_of(s, options, 0, pixels);
  // Per (pixel, plane): the hit and the cull test (~30 flops); the angle, boundary and compositing of the
  // covering hits depend on the scene and are not counted.
  rec.dispatch(pipe, args, push, grid_1d(pixels),
               {kOp, shape_text(s), double(pixels) * double(s.p) * 30.0,
                plane_bytes(s) + double(pixels) * (12.0 + (out.depth.defined() ? 4 : 0) +
                                                   (out.front_id.defined() ? 4 : 0))});
}

void plane_raster_backward(vk::Recorder& rec, const RasterCameras& cameras, const RasterPlanes& planes,
                           const Tensor& grad_colour, const PlaneRasterGrads& grads,
                           const PlaneRasterOptions& options) {
  const Shape s = check_inputs(cameras, planes, options);
  require_f32(grad_colour, {s.v, s.h, s.w, 3}, "grad_colour");
  const GradOut* outs[6] = {&grads.dnormals, &grads.doffsets, &grads.dcentres,
                            &grads.daxes,    &grads.dcolours, &grads.dradii};
  const Tensor* params[6] = {&planes.normals, &planes.offsets, &planes.centres,
                             &planes.axes,    &planes.colours, &planes.radii};
  const char* names[6] = {"dnormals", "doffsets", "dcentres", "daxes", "dcolours", "dradii"};
  uint32_t want = 0, accumulate = 0;
  for (int i = 0; i < 6; ++i) {
    const Tensor& g = outs[i]->tensor;
    if (!g.defined()) continue;
    require_f32(g, params[i]->shape(), names[i]);
    require_safe_alias(g, grad_colour, false, kOp);
    for (const Tensor* in : params) require_safe_alias(g, *in, false, kOp);
    if (planes.texture_radius.defined()) require_safe_alias(g, planes.texture_radius, false, kOp);
    want |= 1u << i;
    if (outs[i]->accumulate) accumulate |= 1u << i;
  }
  if (want == 0) return;
  vk::Context& ctx = cameras.intrinsics.context();
  const uint64_t pixels = uint64_t(s.pixels());
  const uint64_t per_pixel = uint64_t(s.p) * kRecordFloats * 4;
  const uint64_t block = kBlock;
  const uint64_t chunk = std::max<uint64_t>(block, options.record_budget_bytes / per_pixel / block * block);
  const uint64_t chunk_pixels = std::min<uint64_t>(chunk, div_up(pixels, block) * block);
  const uint64_t blocks = div_up(pixels, block), slots = 10 + uint64_t(s.k) + 3 * uint64_t(s.texels());
  require(
      blocks + 64 <= loop_iteration_limit(ctx.caps()), kOp,
      shape_text(s) + ": too many pixels for the reduction's block loop on device '" + ctx.caps().name + "'");
  const Tensor records =
      Tensor::empty(ctx, {int64_t(chunk_pixels * s.p * kRecordFloats)}, DType::f32, "plane_raster_records");
  const Tensor slot_of =
      Tensor::empty(ctx, {int64_t(chunk_pixels * s.p)}, DType::u32, "plane_raster_slot_of");
  const Tensor partials =
      Tensor::empty(ctx, {int64_t(blocks * s.p * slots)}, DType::f32, "plane_raster_partials");
  const auto& records_pipe = ctx.pipelines().get("plane_raster/grad_records",
                                                 vk::SpecConstants().set(0, kLocal1D).set(1, uint32_t(s.p)));
  const auto& partials_pipe =
      ctx.pipelines().get("plane_raster/grad_partials", vk::SpecConstants()
                                                            .set(0, kLocal1D)
                                                            .set(1, uint32_t(block))
                                                            .set(2, uint32_t(s.k))
                                                            .set(3, uint32_t(s.texels())));
  const std::string shape = shape_text(s);
  auto args = input_args(cameras, planes, pack_planes(rec, planes, s));
  args.push_back(grad_colour.arg());
  args.push_back(records.arg());
  args.push_back(slot_of.arg());
  for (uint64_t begin = 0; begin < pixels; begin += chunk_pixels) {
    const uint64_t count = std::min(chunk_pixels, pixels - begin);
    Push push = push_of(s, options, begin, count);
    push.block_begin = uint32_t(begin / block);
    // Per (pixel, plane): the hit test and cull (~30 flops). The records (20 floats per covering hit)
    // depend on the scene and are not counted: bytes are the inputs, grad_colour and slot_of.
    rec.dispatch(records_pipe, args, push, grid_1d(count),
                 {"plane_raster_grad_records", shape, double(count) * double(s.p) * 30.0,
                  plane_bytes(s) + 12.0 * double(count) + 4.0 * double(count) * double(s.p)});
    const uint64_t chunk_blocks = div_up(count, block);
    rec.dispatch(partials_pipe, {records.arg(), slot_of.arg(), partials.arg()}, push,
                 grid_1d(chunk_blocks * s.p),
                 {"plane_raster_grad_partials", shape, 0,
                  4.0 * double(count) * double(s.p) + 4.0 * double(chunk_blocks * s.p * slots)});
  }
  const struct {
    uint32_t planes, bins, blocks, colour_values;
  } rp{uint32_t(s.p), uint32_t(s.k), uint32_t(blocks), uint32_t(3 * s.texels())};
  const auto& reduce_pipe = ctx.pipelines().get(
      "plane_raster/grad_reduce", vk::SpecConstants().set(0, kLocal1D).set(1, want).set(2, accumulate));
  // Gradients not asked for are never written (WANT); their bindings take a one-float stand-in.
  const Tensor unused = Tensor::empty(ctx, {1}, DType::f32, "plane_raster_unused_grad");
  std::vector<vk::Arg> reduce_args{partials.arg()};
  for (const GradOut* g : outs) reduce_args.push_back(g->tensor.defined() ? g->tensor.arg() : unused.arg());
  rec.dispatch(reduce_pipe, reduce_args, rp, grid_1d(uint64_t(s.p) * slots),
               {"plane_raster_grad_reduce", shape, double(blocks * s.p * slots),
                4.0 * double(blocks * s.p * slots) + 8.0 * double(s.p * slots)});
}

}  // namespace uniplane::ops
