#include "engine/ops/group_norm.h"

#include <algorithm>
#include <initializer_list>
#include <string>

#include "engine/ops/basic.h"
#include "engine/ops/elementwise.h"
#include "engine/ops/op_util.h"
#include "engine/ops/rows.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline_cache.h"

namespace uniplane::ops {

namespace {

constexpr uint32_t kChunk = 256;  // rows per partial: fixed, so the summation order is too
constexpr uint32_t kWG = 64;
constexpr uint32_t kApplyRows = 8;  // rows per invocation of the fused apply

struct Push {
  uint32_t rows, channels, groups, chunks;
  float eps;
  uint32_t accumulate;
};

struct Dims {
  uint32_t rows, channels, groups, chunks;
};

Dims check(const Tensor& x, const Tensor& gamma, int groups, const Tensor& stats, const std::string& op) {
  require(x.defined() && gamma.defined() && stats.defined(), op, "x, gamma and stats must be defined");
  for (const Tensor* t : {&x, &gamma, &stats}) require_dtype(*t, DType::f32, op);
  require(x.rank() == 2, op,
          "x '" + x.name() + "' is " + shape_string(x.shape()) + ", expected (voxels, channels)");
  const int64_t c = x.dim(1);
  require(groups >= 1 && c % groups == 0, op,
          std::to_string(c) + " channels do not split into " + std::to_string(groups) + " equal groups");
  require(gamma.numel() == c, op, "gamma must have " + std::to_string(c) + " values");
  require(stats.numel() == 2 * int64_t(groups), op,
          "stats must have 2 * groups = " + std::to_string(2 * groups) + " values");
  require(uint64_t(x.numel()) < (uint64_t(1) << 31), op, "2^31 or more elements are not supported");
  const uint32_t rows = checked_u32(x.dim(0), op, "rows");
  return {rows, uint32_t(c), uint32_t(groups), div_up(rows, kChunk)};
}

void require_loops(vk::Context& ctx, const Dims& d, const std::string& op) {
  const uint64_t need = 2ull * d.chunks * (d.channels / d.groups) + kChunk * 2;
  require(need + 64 <= loop_iteration_limit(ctx.caps()), op,
          std::to_string(d.rows) + " rows x " + std::to_string(d.channels / d.groups) +
              " channels per group need more loop iterations per invocation than device '" + ctx.caps().name +
              "' runs");
}

}  // namespace

namespace {

// The texel-buffer passes need aligned views within the device's texel limit; 4-channel texels also
// need C % 4 == 0 and 16-byte offsets.
struct TexelLayout {
  bool texel = false, vec4 = false;
};

TexelLayout texel_layout(vk::Context& ctx, const Dims& d, std::initializer_list<const Tensor*> ts) {
  const uint64_t align = std::max<uint64_t>(ctx.caps().min_texel_buffer_offset_alignment, 1);
  const uint64_t n = uint64_t(d.rows) * d.channels;
  TexelLayout l;
  l.texel = n <= ctx.caps().max_texel_buffer_elements;
  l.vec4 = d.channels % 4 == 0;
  for (const Tensor* t : ts) {
    l.texel = l.texel && t->offset() % align == 0;
    l.vec4 = l.vec4 && t->offset() % 16 == 0;
  }
  l.vec4 = l.vec4 && l.texel;
  return l;
}

}  // namespace

void group_norm_forward(vk::Recorder& rec, const Tensor& x, const Tensor& gamma, const Tensor& beta,
                        int groups, float eps, const Tensor& y, const Tensor& stats) {
  group_norm_forward(rec, x, gamma, beta, groups, eps, y, stats, GroupNormEpilogue{});
}

void group_norm_forward(vk::Recorder& rec, const Tensor& x, const Tensor& gamma, const Tensor& beta,
                        int groups, float eps, const Tensor& y, const Tensor& stats,
                        const GroupNormEpilogue& epilogue) {
  const std::string op = "group_norm_forward";
  const Dims d = check(x, gamma, groups, stats, op);
  require(beta.defined() && beta.numel() == d.channels && beta.dtype() == DType::f32, op,
          "beta must have " + std::to_string(d.channels) + " f32 values");
  require(y.defined() && y.shape() == x.shape() && y.dtype() == DType::f32, op, "y must have x's shape");
  require(eps > 0, op, "eps must be positive");
  const Tensor& res = epilogue.residual;
  const bool has_res = res.defined();
  require(!has_res || (res.shape() == x.shape() && res.dtype() == DType::f32), op,
          "the residual must be an f32 tensor of x's shape " + shape_string(x.shape()));
  vk::Context& ctx = x.context();
  if (d.rows == 0) {  // nothing to normalise; the statistics of an empty set are reported as 0
    fill(rec, stats, 0.0f);
    return;
  }
  require_loops(ctx, d, op);
  require(d.chunks <= ctx.caps().max_workgroup_count[1], op, "too many rows for the device's grid");
  const Push push{d.rows, d.channels, d.groups, d.chunks, eps, 0};
  Tensor part =
      Tensor::empty(ctx, {int64_t(d.chunks), int64_t(d.channels), 2}, DType::f32, "group_norm.partials");
  const double n = double(d.rows) * d.channels;
  const TexelLayout in_layout = texel_layout(ctx, d, {&x});
  if (in_layout.vec4)
    rec.dispatch(ctx.pipelines().get("group_norm/stats_partial_vec4",
                                     vk::SpecConstants().set(0, kLocal1D).set(1, kChunk)),
                 {x.arg(VK_FORMAT_R32G32B32A32_SFLOAT), part.arg()}, push,
                 grid_1d(uint64_t(d.channels / 4) * d.chunks),
                 {"group_norm_stats", shape_string(x.shape()), 4 * n, 8 * n});
  else
    rec.dispatch(
        ctx.pipelines().get("group_norm/stats_partial", vk::SpecConstants().set(0, kWG).set(1, kChunk)),
        {x.arg(), part.arg()}, push, {div_up(d.channels, kWG), d.chunks, 1},
        {"group_norm_stats", shape_string(x.shape()), 4 * n, 8 * n});
  rec.dispatch(ctx.pipelines().get("group_norm/stats_finish", vk::SpecConstants().set(0, kWG).set(1, kChunk)),
               {part.arg(), stats.arg()}, push, grid_1d(d.groups, kWG),
               {"group_norm_stats_finish", shape_string(x.shape()), 6.0 * d.chunks * d.channels,
                8.0 * d.chunks * d.channels});
  const TexelLayout l = has_res ? texel_layout(ctx, d, {&x, &y, &res}) : texel_layout(ctx, d, {&x, &y});
  const double extra = (has_res ? 1 : 0) + (epilogue.relu ? 1 : 0);
  if (l.texel) {  // one fused pass: norm, residual, ReLU
    const VkFormat fmt = l.vec4 ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_R32_SFLOAT;
    const uint32_t cols = l.vec4 ? d.channels / 4 : d.channels;
    rec.dispatch(ctx.pipelines().get(l.vec4 ? "group_norm/apply_fused_vec4" : "group_norm/apply_fused_scalar",
                                     vk::SpecConstants()
                                         .set(0, kLocal1D)
                                         .set(1, kApplyRows)
                                         .set_bool(2, has_res)
                                         .set_bool(3, epilogue.relu)),
                 {x.arg(fmt), stats.arg(), gamma.arg(), beta.arg(), (has_res ? res : x).arg(fmt), y.arg(fmt)},
                 push, grid_1d(uint64_t(cols) * div_up(d.rows, kApplyRows)),
                 {op, shape_string(x.shape()) + (has_res ? " +res" : "") + (epilogue.relu ? " relu" : ""),
                  (3 + extra) * n, (8 + 4 * (has_res ? 1 : 0)) * n});
    return;
  }
  // Unaligned views: the scalar apply, then the epilogue as separate passes.
  const bool separate = has_res || epilogue.relu;
  const Tensor normed = separate ? Tensor::empty(ctx, x.shape(), DType::f32, "group_norm.normed") : y;
  rec.dispatch(ctx.pipelines().get("group_norm/apply", vk::SpecConstants().set(0, kLocal1D)),
               {x.arg(), stats.arg(), gamma.arg(), beta.arg(), normed.arg()}, push, grid_1d(uint64_t(n)),
               {op, shape_string(x.shape()), 3 * n, 8 * n});
  if (!separate) return;
  if (!has_res) {
    activation(rec, Activation::relu, normed, y);
    return;
  }
  if (!epilogue.relu) {
    add(rec, normed, res, y);
    return;
  }
  const Tensor sum = Tensor::empty(ctx, x.shape(), DType::f32, "group_norm.sum");
  add(rec, normed, res, sum);
  activation(rec, Activation::relu, sum, y);
}

void group_norm_backward(vk::Recorder& rec, const Tensor& x, const Tensor& gamma, const Tensor& stats,
                         int groups, const Tensor& dy, const GroupNormGrads& grads) {
  const std::string op = "group_norm_backward";
  const Dims d = check(x, gamma, groups, stats, op);
  require(dy.defined() && dy.shape() == x.shape() && dy.dtype() == DType::f32, op, "dy must have x's shape");
  const bool params = grads.dgamma.tensor.defined();
  require(params == grads.dbeta.tensor.defined(), op, "dgamma and dbeta are wanted both or neither");
  require(!params || grads.dgamma.accumulate == grads.dbeta.accumulate, op,
          "dgamma and dbeta must both accumulate or both overwrite");
  if (params)
    for (const Tensor* t : {&grads.dgamma.tensor, &grads.dbeta.tensor})
      require(t->numel() == d.channels && t->dtype() == DType::f32, op,
              "parameter gradients must have " + std::to_string(d.channels) + " f32 values");
  if (grads.dx.tensor.defined())
    require(grads.dx.tensor.shape() == x.shape() && grads.dx.tensor.dtype() == DType::f32, op,
            "dx must have x's shape");
  vk::Context& ctx = x.context();
  if (d.rows == 0) {
    if (params && !grads.dgamma.accumulate) {
      fill(rec, grads.dgamma.tensor, 0.0f);
      fill(rec, grads.dbeta.tensor, 0.0f);
    }
    return;
  }
  require_loops(ctx, d, op);
  require(d.chunks <= ctx.caps().max_workgroup_count[1], op, "too many rows for the device's grid");
  Tensor part =
      Tensor::empty(ctx, {int64_t(d.chunks), int64_t(d.channels), 2}, DType::f32, "group_norm.grad_partials");
  Tensor coef = Tensor::empty(ctx, {int64_t(d.groups), 2}, DType::f32, "group_norm.coef");
  const double n = double(d.rows) * d.channels;
  Push push{d.rows, d.channels, d.groups, d.chunks, 0.0f, params && grads.dgamma.accumulate ? 1u : 0u};
  constexpr VkFormat kVec4 = VK_FORMAT_R32G32B32A32_SFLOAT;
  if (texel_layout(ctx, d, {&x, &dy}).vec4)
    rec.dispatch(ctx.pipelines().get("group_norm/grad_partial_vec4",
                                     vk::SpecConstants().set(0, kLocal1D).set(1, kChunk)),
                 {x.arg(kVec4), dy.arg(kVec4), stats.arg(), part.arg()}, push,
                 grid_1d(uint64_t(d.channels / 4) * d.chunks),
                 {"group_norm_grad_partial", shape_string(x.shape()), 5 * n, 8 * n});
  else
    rec.dispatch(
        ctx.pipelines().get("group_norm/grad_partial", vk::SpecConstants().set(0, kWG).set(1, kChunk)),
        {x.arg(), dy.arg(), stats.arg(), part.arg()}, push, {div_up(d.channels, kWG), d.chunks, 1},
        {"group_norm_grad_partial", shape_string(x.shape()), 5 * n, 8 * n});
  const Tensor& dg = params ? grads.dgamma.tensor : coef;
  const Tensor& dbt = params ? grads.dbeta.tensor : coef;
  rec.dispatch(
      ctx.pipelines().get("group_norm/grad_finish", vk::SpecConstants().set(0, kWG).set_bool(1, params)),
      {part.arg(), gamma.arg(), coef.arg(), dg.arg(), dbt.arg()}, push, grid_1d(d.groups, kWG),
      {"group_norm_grad_finish", shape_string(x.shape()), 4.0 * d.chunks * d.channels,
       8.0 * d.chunks * d.channels});
  if (!grads.dx.tensor.defined()) return;
  push.accumulate = grads.dx.accumulate ? 1u : 0u;
  const Tensor& dx = grads.dx.tensor;
  const vk::OpStats stats_dx{op, shape_string(x.shape()), 8 * n, (grads.dx.accumulate ? 16 : 12) * n};
  if (texel_layout(ctx, d, {&x, &dy, &dx}).vec4)
    rec.dispatch(
        ctx.pipelines().get(
            "group_norm/backward_apply_vec4",
            vk::SpecConstants().set(0, kLocal1D).set(1, kApplyRows).set_bool(2, grads.dx.accumulate)),
        {x.arg(kVec4), dy.arg(kVec4), stats.arg(), gamma.arg(), coef.arg(),
         (grads.dx.accumulate ? dx : x).arg(kVec4), dx.arg(kVec4)},
        push, grid_1d(uint64_t(d.channels / 4) * div_up(d.rows, kApplyRows)), stats_dx);
  else
    rec.dispatch(ctx.pipelines().get("group_norm/backward_apply", vk::SpecConstants().set(0, kLocal1D)),
                 {x.arg(), dy.arg(), stats.arg(), gamma.arg(), coef.arg(), dx.arg()}, push,
                 grid_1d(uint64_t(n)), stats_dx);
}

}  // namespace uniplane::ops
