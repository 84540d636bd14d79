#include "engine/ops/layer_norm.h"

#include <initializer_list>
#include <string>

#include "engine/ops/aliasing.h"
#include "engine/ops/basic.h"
#include "engine/ops/op_util.h"
#include "engine/ops/rows.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline_cache.h"

namespace uniplane::ops {

namespace {

constexpr uint32_t kChunk = 256;  // rows per parameter-gradient partial: fixed, so the summation order is too
constexpr uint32_t kRowWG = 64;   // per-row kernels
constexpr uint32_t kWG = 64;

struct Push {
  uint32_t rows, cols, channels, chunks;
  float eps;
  uint32_t accumulate;
};

struct Dims {
  uint32_t rows = 0, channels = 0, chunks = 0;
};

Dims check_x(const Tensor& x, const Tensor& gamma, const LayerNormStats& stats, const std::string& op) {
  require(x.defined() && gamma.defined(), op, "x and gamma must be defined");
  require_dtype(x, DType::f32, op);
  require_dtype(gamma, DType::f32, op);
  require(x.rank() >= 1 && x.dim(-1) >= 1, op,
          "x '" + x.name() + "' is " + shape_string(x.shape()) + ", expected (..., C) with C >= 1");
  require(uint64_t(x.numel()) < (uint64_t(1) << 31), op, "2^31 or more elements are not supported");
  Dims d;
  d.channels = uint32_t(x.dim(-1));
  d.rows = uint32_t(x.numel() / x.dim(-1));
  d.chunks = div_up(d.rows, kChunk);
  require(gamma.numel() == d.channels, op,
          "gamma '" + gamma.name() + "' has " + std::to_string(gamma.numel()) +
              " values, expected C = " + std::to_string(d.channels));
  for (const Tensor* t : {&stats.mean, &stats.rstd}) {
    require(t->defined() && t->dtype() == DType::f32 && t->numel() == d.rows, op,
            "the statistics must be (" + std::to_string(d.rows) + ") f32 tensors, one value per row of x " +
                shape_string(x.shape()));
  }
  return d;
}

void require_like(const Tensor& t, const Tensor& x, const char* what, const std::string& op) {
  require(
      t.defined() && t.dtype() == DType::f32 && t.shape() == x.shape(), op,
      std::string(what) + " must be an f32 tensor of x's shape " + shape_string(x.shape()) +
          (t.defined() ? ", got '" + t.name() + "' " + shape_string(t.shape()) : std::string(", got none")));
}

// Texels of 4 floats where the rows line up with them and every view starts at a 16-byte offset.
uint32_t texel_width(const Dims& d, std::initializer_list<const Tensor*> views) {
  bool vec4 = d.channels % 4 == 0;
  for (const Tensor* t : views)
    if (t->defined()) vec4 = vec4 && t->offset() % 16 == 0;
  return vec4 ? 4 : 1;
}

void require_limits(vk::Context& ctx, const Dims& d, uint32_t w, const std::string& op) {
  const uint64_t texels = uint64_t(d.rows) * d.channels / w;
  require(texels <= ctx.caps().max_texel_buffer_elements && d.rows <= ctx.caps().max_texel_buffer_elements,
          op,
          std::to_string(d.rows) + " x " + std::to_string(d.channels) + " is more than device '" +
              ctx.caps().name + "' holds in one texel buffer (" +
              std::to_string(ctx.caps().max_texel_buffer_elements) + " texels)");
  const uint64_t limit = loop_iteration_limit(ctx.caps());
  require(3ull * d.channels / w + 64 <= limit && uint64_t(d.chunks) + 64 <= limit, op,
          std::to_string(d.rows) + " rows x " + std::to_string(d.channels) +
              " channels need more loop iterations per invocation than device '" + ctx.caps().name +
              "' runs");
}

VkFormat format(uint32_t w) {
  return w == 4 ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_R32_SFLOAT;
}

const char* variant(uint32_t w) {
  return w == 4 ? "_vec4" : "_scalar";
}

std::string shape_label(const Tensor& x, bool residual) {
  return shape_string(x.shape()) + (residual ? " +res" : "");
}

}  // namespace

LayerNormStats layer_norm_stats(const Tensor& x) {
  require(x.defined() && x.rank() >= 1 && x.dim(-1) >= 1, "layer_norm_stats",
          "x must be (..., C) with C >= 1");
  const int64_t rows = x.numel() / x.dim(-1);
  return {Tensor::empty(x.context(), {rows}, DType::f32, x.name() + ".ln_mean"),
          Tensor::empty(x.context(), {rows}, DType::f32, x.name() + ".ln_rstd")};
}

void layer_norm_forward(vk::Recorder& rec, const Tensor& x, const Tensor& gamma, const Tensor& beta,
                        float eps, const Tensor& y, const LayerNormStats& stats, const Tensor& residual) {
  const std::string op = "layer_norm_forward";
  const Dims d = check_x(x, gamma, stats, op);
  require(beta.defined() && beta.dtype() == DType::f32 && beta.numel() == d.channels, op,
          "beta must have C = " + std::to_string(d.channels) + " f32 values");
  require_like(y, x, "y", op);
  const bool has_res = residual.defined();
  if (has_res) require_like(residual, x, "the residual", op);
  require(eps > 0, op, "eps must be positive, got " + std::to_string(eps));
  for (const Tensor* in : {&x, &residual, &gamma, &beta})
    if (in->defined()) require_safe_alias(y, *in, in == &x || in == &residual, op);
  if (d.rows == 0) return;
  vk::Context& ctx = x.context();
  const uint32_t w = texel_width(d, {&x, &residual, &gamma, &beta, &y});
  require_limits(ctx, d, w, op);
  const VkFormat f = format(w);
  const Push push{d.rows, d.channels / w, d.channels, d.chunks, eps, 0};
  const double n = double(d.rows) * d.channels, r = has_res ? 1 : 0;
  rec.dispatch(ctx.pipelines().get(std::string("layer_norm/forward") + variant(w),
                                   vk::SpecConstants().set(0, kRowWG).set_bool(1, has_res)),
               {x.arg(f), (has_res ? residual : x).arg(f), gamma.arg(f), beta.arg(f), y.arg(f),
                stats.mean.arg(VK_FORMAT_R32_SFLOAT), stats.rstd.arg(VK_FORMAT_R32_SFLOAT)},
               push, grid_1d(d.rows, kRowWG),
               {"layer_norm_forward", shape_label(x, has_res), (7 + 3 * r) * n,
                (8 + 4 * r) * n + 8.0 * d.rows + 8.0 * d.channels});
}

void layer_norm_backward(vk::Recorder& rec, const Tensor& x, const Tensor& gamma, const LayerNormStats& stats,
                         const Tensor& dy, const LayerNormGrads& grads, const Tensor& residual) {
  const std::string op = "layer_norm_backward";
  const Dims d = check_x(x, gamma, stats, op);
  require_like(dy, x, "dy", op);
  const bool has_res = residual.defined();
  if (has_res) require_like(residual, x, "the residual", op);
  const Tensor &dx = grads.dx.tensor, &dres = grads.dresidual.tensor;
  require(!dres.defined() || has_res, op, "dresidual is wanted but the norm has no residual");
  if (dx.defined()) require_like(dx, x, "dx", op);
  if (dres.defined()) require_like(dres, x, "dresidual", op);
  require(!(dx.defined() && dres.defined() && shares_memory(dx, dres)), op,
          "dx and dresidual must be different tensors (one pass writes both)");
  for (const GradOut* g : {&grads.dgamma, &grads.dbeta})
    if (g->tensor.defined())
      require(g->tensor.dtype() == DType::f32 && g->tensor.numel() == d.channels, op,
              "parameter gradients must have C = " + std::to_string(d.channels) + " f32 values");
  vk::Context& ctx = x.context();
  const bool params = grads.dgamma.tensor.defined() || grads.dbeta.tensor.defined();
  if (d.rows == 0) {  // no rows: the parameter gradients are zero
    for (const GradOut* g : {&grads.dgamma, &grads.dbeta})
      if (g->tensor.defined() && !g->accumulate) fill(rec, g->tensor, 0.0f);
    return;
  }
  const uint32_t w = texel_width(d, {&x, &residual, &gamma, &dy, &dx, &dres});
  require_limits(ctx, d, w, op);
  const VkFormat f = format(w);
  const double n = double(d.rows) * d.channels, r = has_res ? 1 : 0;
  const std::string label = shape_label(x, has_res);
  const Tensor& res_or_x = has_res ? residual : x;
  Push push{d.rows, d.channels / w, d.channels, d.chunks, 0.0f, 0};
  if (params) {
    const Tensor part = Tensor::empty(ctx, {int64_t(d.chunks), int64_t(d.channels), 2}, DType::f32,
                                      "layer_norm.grad_partials");
    const VkFormat r32 = VK_FORMAT_R32_SFLOAT;
    rec.dispatch(ctx.pipelines().get(std::string("layer_norm/grad_partial") + variant(w),
                                     vk::SpecConstants().set(0, kWG).set_bool(1, has_res).set(2, kChunk)),
                 {x.arg(f), res_or_x.arg(f), dy.arg(f), stats.mean.arg(r32), stats.rstd.arg(r32), part.arg()},
                 push, grid_1d(uint64_t(d.channels / w) * d.chunks, kWG),
                 {"layer_norm_grad_partial", label, (5 + r) * n, (8 + 4 * r) * n + 8.0 * d.rows});
    // A parameter gradient that is not wanted goes to scratch.
    const Tensor scratch = grads.dgamma.tensor.defined() && grads.dbeta.tensor.defined()
                               ? Tensor()
                               : Tensor::empty(ctx, {int64_t(d.channels)}, DType::f32, "layer_norm.unwanted");
    const Tensor& dg = grads.dgamma.tensor.defined() ? grads.dgamma.tensor : scratch;
    const Tensor& db = grads.dbeta.tensor.defined() ? grads.dbeta.tensor : scratch;
    Push fp = push;
    fp.accumulate = (grads.dgamma.tensor.defined() && grads.dgamma.accumulate ? 1u : 0u) |
                    (grads.dbeta.tensor.defined() && grads.dbeta.accumulate ? 2u : 0u);
    rec.dispatch(ctx.pipelines().get("layer_norm/grad_finish", vk::SpecConstants().set(0, kWG)),
                 {part.arg(), dg.arg(), db.arg()}, fp, grid_1d(d.channels, kWG),
                 {"layer_norm_grad_finish", label, 2.0 * d.chunks * d.channels,
                  8.0 * d.chunks * d.channels + 16.0 * d.channels});
  }
  if (!dx.defined() && !dres.defined()) return;
  // With only dresidual wanted, it takes dx's place.
  const GradOut& first = dx.defined() ? grads.dx : grads.dresidual;
  const bool second = dx.defined() && dres.defined();
  const Tensor dummy = second ? Tensor() : Tensor::empty(ctx, {4}, DType::f32, "layer_norm.no_dresidual");
  const double outs = second ? 2 : 1;
  const double reads = (first.accumulate ? 1 : 0) + (second && grads.dresidual.accumulate ? 1 : 0);
  const VkFormat r32 = VK_FORMAT_R32_SFLOAT;
  rec.dispatch(ctx.pipelines().get(std::string("layer_norm/backward_dx") + variant(w),
                                   vk::SpecConstants()
                                       .set(0, kRowWG)
                                       .set_bool(1, has_res)
                                       .set_bool(2, first.accumulate)
                                       .set_bool(3, second)
                                       .set_bool(4, second && grads.dresidual.accumulate)),
               {x.arg(f), res_or_x.arg(f), gamma.arg(f), dy.arg(f), stats.mean.arg(r32), stats.rstd.arg(r32),
                first.tensor.arg(f), second ? dres.arg(f) : dummy.arg(f)},
               push, grid_1d(d.rows, kRowWG),
               {op, label, (12 + 2 * r + outs) * n, (8 + 4 * r + 4 * outs + 4 * reads) * n + 8.0 * d.rows});
}

}  // namespace uniplane::ops
