#include "engine/ops/batch_norm.h"

#include <cmath>
#include <string>

#include "engine/ops/aliasing.h"
#include "engine/ops/op_util.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline_cache.h"

namespace uniplane::ops {

namespace {

constexpr uint32_t kRowsPerChunk = 256;

struct Dims {
  uint32_t m, c;
};

Dims dims_of(const Tensor& x, const std::string& op) {
  require_dtype(x, DType::f32, op);
  require(x.rank() >= 2, op, "x '" + x.name() + "' is " + shape_string(x.shape()) + ", expected rank >= 2");
  require(x.numel() < (int64_t(1) << 31), op, "tensors of 2^31 or more elements are not supported");
  const int64_t c = x.dim(x.rank() - 1);
  return {uint32_t(c > 0 ? x.numel() / c : 0), uint32_t(c)};
}

void require_vector(const Tensor& t, uint32_t n, const std::string& op, const char* what) {
  require(t.defined(), op, std::string(what) + " is missing");
  require_dtype(t, DType::f32, op);
  require(t.numel() == int64_t(n), op,
          std::string(what) + " '" + t.name() + "' has " + std::to_string(t.numel()) + " values, expected " +
              std::to_string(n));
}

const vk::Pipeline& pipeline(vk::Context& ctx, const char* shader, vk::SpecConstants spec) {
  return ctx.pipelines().get(shader, spec.set(0, kLocal1D));
}

// Per-channel sums of `width` C values over the rows: partials of kRowsPerChunk rows, then column_sum.
void channel_sums(vk::Recorder& rec, uint32_t mode, const Tensor& x, const Tensor& dy, const Tensor& s,
                  Dims d, const Tensor& out, const std::string& op) {
  vk::Context& ctx = x.context();
  const uint32_t chunks = div_up(d.m, kRowsPerChunk), width = mode == 2 ? 2 : 1;
  const Tensor part =
      Tensor::empty(ctx, {int64_t(chunks), int64_t(width * d.c)}, DType::f32, op + ".partials");
  struct {
    uint32_t m, c, chunks;
  } push{d.m, d.c, chunks};
  const double n = double(d.m) * d.c;
  rec.dispatch(pipeline(ctx, "norm/batch_partials", vk::SpecConstants().set(1, mode).set(2, kRowsPerChunk)),
               {x.arg(), (mode == 2 ? dy : x).arg(), (mode == 0 ? x : s).arg(), part.arg()}, push,
               grid_1d(uint64_t(chunks) * d.c),
               {op + " partials", shape_string(x.shape()), (mode == 0 ? 1.0 : 3.0) * n,
                4.0 * n * (mode == 2 ? 2 : 1)});
  struct {
    uint32_t chunks, cols, accumulate;
  } push2{chunks, width * d.c, 0};
  rec.dispatch(ctx.pipelines().get("linear/column_sum", vk::SpecConstants().set(0, kLocal1D)),
               {part.arg(), out.arg()}, push2, grid_1d(width * d.c),
               {op + " column_sum", std::to_string(chunks) + "x" + std::to_string(width * d.c),
                double(chunks) * width * d.c, 4.0 * double(chunks + 1) * width * d.c});
}

void apply(vk::Recorder& rec, const Tensor& x, const Tensor& stats, const Tensor& gamma, const Tensor& beta,
           Dims d, const Tensor& y, const std::string& op) {
  struct {
    uint32_t n, c;
  } push{d.m * d.c, d.c};
  rec.dispatch(pipeline(x.context(), "norm/batch_apply", vk::SpecConstants()),
               {x.arg(), stats.arg(), gamma.arg(), beta.arg(), y.arg()}, push, grid_1d(push.n),
               {op + " apply", shape_string(x.shape()), 3.0 * push.n, 8.0 * push.n});
}

void check_forward(const Tensor& x, const Tensor& gamma, const Tensor& beta, const Tensor& y, Dims d,
                   const BatchNormParams& p, const std::string& op) {
  require_vector(gamma, d.c, op, "gamma");
  require_vector(beta, d.c, op, "beta");
  require(y.defined() && y.shape() == x.shape(), op,
          "y must have x's shape " + shape_string(x.shape()) +
              (y.defined() ? ", got " + shape_string(y.shape()) : ""));
  require_dtype(y, DType::f32, op);
  require_safe_alias(y, x, false, op);
  require(p.eps > 0 && std::isfinite(p.eps) && p.momentum >= 0 && p.momentum <= 1, op,
          "eps must be > 0 and momentum in [0, 1]");
}

}  // namespace

void batch_norm_forward_train(vk::Recorder& rec, const Tensor& x, const Tensor& gamma, const Tensor& beta,
                              const Tensor& running_mean, const Tensor& running_var, const BatchNormParams& p,
                              const Tensor& y, const Tensor& stats) {
  const std::string op = "batch_norm";
  const Dims d = dims_of(x, op);
  check_forward(x, gamma, beta, y, d, p, op);
  require_vector(stats, 2 * d.c, op, "stats");
  const bool update = running_mean.defined() || running_var.defined();
  if (update) {
    require_vector(running_mean, d.c, op, "running_mean");
    require_vector(running_var, d.c, op, "running_var");
  }
  require(d.m > 0, op, "x '" + x.name() + "' has no rows: batch statistics need at least one");
  vk::Context& ctx = x.context();
  const Tensor sum_x = Tensor::empty(ctx, {int64_t(d.c)}, DType::f32, "bn.sum_x");
  const Tensor sum_sq = Tensor::empty(ctx, {int64_t(d.c)}, DType::f32, "bn.sum_sq");
  channel_sums(rec, 0, x, Tensor(), Tensor(), d, sum_x, op);
  channel_sums(rec, 1, x, Tensor(), sum_x, d, sum_sq, op);
  struct {
    uint32_t m, c;
    float eps, momentum;
  } push{d.m, d.c, p.eps, p.momentum};
  const Tensor& rm = update ? running_mean : sum_x;  // bound, unused without the update
  const Tensor& rv = update ? running_var : sum_sq;
  rec.dispatch(pipeline(ctx, "norm/batch_finalize", vk::SpecConstants().set(1, 0u).set(2, update ? 1u : 0u)),
               {sum_x.arg(), sum_sq.arg(), rm.arg(), rv.arg(), stats.arg()}, push, grid_1d(d.c),
               {op + " finalize", std::to_string(d.c), 8.0 * d.c, 32.0 * d.c});
  apply(rec, x, stats, gamma, beta, d, y, op);
}

void batch_norm_forward_eval(vk::Recorder& rec, const Tensor& x, const Tensor& gamma, const Tensor& beta,
                             const Tensor& running_mean, const Tensor& running_var, const BatchNormParams& p,
                             const Tensor& y) {
  const std::string op = "batch_norm_eval";
  const Dims d = dims_of(x, op);
  check_forward(x, gamma, beta, y, d, p, op);
  require_vector(running_mean, d.c, op, "running_mean");
  require_vector(running_var, d.c, op, "running_var");
  if (d.m == 0) return;
  vk::Context& ctx = x.context();
  const Tensor stats = Tensor::empty(ctx, {int64_t(2 * d.c)}, DType::f32, "bn.stats");
  struct {
    uint32_t m, c;
    float eps, momentum;
  } push{d.m, d.c, p.eps, p.momentum};
  rec.dispatch(pipeline(ctx, "norm/batch_finalize", vk::SpecConstants().set(1, 1u).set(2, 0u)),
               {running_mean.arg(), running_var.arg(), running_mean.arg(), running_var.arg(), stats.arg()},
               push, grid_1d(d.c), {op + " finalize", std::to_string(d.c), 2.0 * d.c, 16.0 * d.c});
  apply(rec, x, stats, gamma, beta, d, y, op);
}

void batch_norm_backward(vk::Recorder& rec, const Tensor& x, const Tensor& gamma, const Tensor& stats,
                         const Tensor& dy, const BatchNormGrads& g) {
  const std::string op = "batch_norm_backward";
  const Dims d = dims_of(x, op);
  require_vector(gamma, d.c, op, "gamma");
  require_vector(stats, 2 * d.c, op, "stats");
  require(dy.defined() && dy.shape() == x.shape(), op, "dy must have x's shape " + shape_string(x.shape()));
  require_dtype(dy, DType::f32, op);
  if (g.dx.tensor.defined()) {
    require(g.dx.tensor.shape() == x.shape(), op, "dx must have x's shape " + shape_string(x.shape()));
    require_dtype(g.dx.tensor, DType::f32, op);
    require_safe_alias(g.dx.tensor, x, false, op);
    require_safe_alias(g.dx.tensor, dy, false, op);
  }
  if (g.dgamma.tensor.defined()) require_vector(g.dgamma.tensor, d.c, op, "dgamma");
  if (g.dbeta.tensor.defined()) require_vector(g.dbeta.tensor, d.c, op, "dbeta");
  if (d.m == 0) return;
  vk::Context& ctx = x.context();
  const Tensor sums = Tensor::empty(ctx, {int64_t(2 * d.c)}, DType::f32, "bn.dsums");
  channel_sums(rec, 2, x, dy, stats, d, sums, op);
  const auto& p = [&](uint32_t param_grads) -> const vk::Pipeline& {
    return pipeline(ctx, "norm/batch_backward", vk::SpecConstants().set(1, param_grads));
  };
  struct {
    uint32_t n, m, c, flags;
  } push{d.m * d.c, d.m, d.c, 0};
  if (g.dgamma.tensor.defined() || g.dbeta.tensor.defined()) {
    push.flags = (g.dgamma.accumulate ? 1u : 0u) | (g.dbeta.accumulate ? 2u : 0u) |
                 (g.dgamma.tensor.defined() ? 4u : 0u) | (g.dbeta.tensor.defined() ? 8u : 0u);
    const Tensor& dg = g.dgamma.tensor.defined() ? g.dgamma.tensor : g.dbeta.tensor;
    const Tensor& db = g.dbeta.tensor.defined() ? g.dbeta.tensor : g.dgamma.tensor;
    rec.dispatch(p(1),
                 {x.arg(), dy.arg(), stats.arg(), sums.arg(), gamma.arg(), dg.arg(), dg.arg(), db.arg()},
                 push, grid_1d(d.c), {op + " param_grads", std::to_string(d.c), 1.0 * d.c, 24.0 * d.c});
  }
  if (g.dx.tensor.defined()) {
    push.flags = g.dx.accumulate ? 1u : 0u;
    const Tensor& dx = g.dx.tensor;
    rec.dispatch(
        p(0), {x.arg(), dy.arg(), stats.arg(), sums.arg(), gamma.arg(), dx.arg(), dx.arg(), dx.arg()}, push,
        grid_1d(push.n),
        {op + " dx", shape_string(x.shape()), 9.0 * push.n, 4.0 * push.n * (g.dx.accumulate ? 4 : 3)});
  }
}

void batch_norm_fold(vk::Recorder& rec, const Tensor& weight, const Tensor& bias, const Tensor& gamma,
                     const Tensor& beta, const Tensor& running_mean, const Tensor& running_var, float eps,
                     const Tensor& folded_weight, const Tensor& folded_bias) {
  const std::string op = "batch_norm_fold";
  require(weight.defined() && weight.rank() >= 1 && weight.dim(0) > 0, op, "weight must have Cout rows");
  require_dtype(weight, DType::f32, op);
  require(weight.numel() < (int64_t(1) << 31), op, "weights of 2^31 or more elements are not supported");
  const uint32_t c = uint32_t(weight.dim(0)), n = uint32_t(weight.numel());
  if (bias.defined()) require_vector(bias, c, op, "bias");
  require_vector(gamma, c, op, "gamma");
  require_vector(beta, c, op, "beta");
  require_vector(running_mean, c, op, "running_mean");
  require_vector(running_var, c, op, "running_var");
  require_vector(folded_bias, c, op, "folded_bias");
  require(folded_weight.defined() && folded_weight.numel() == weight.numel(), op,
          "folded_weight must have weight's " + std::to_string(n) + " elements");
  require_dtype(folded_weight, DType::f32, op);
  require(eps > 0 && std::isfinite(eps), op, "eps must be > 0");
  for (const Tensor* in : {&weight, &bias, &gamma, &beta, &running_mean, &running_var})
    if (in->defined()) {
      require_safe_alias(folded_weight, *in, false, op);
      require_safe_alias(folded_bias, *in, false, op);
    }
  struct {
    uint32_t n, per;
    float eps;
  } push{n, n / c, eps};
  const Tensor& b = bias.defined() ? bias : gamma;  // bound, unused without a bias
  rec.dispatch(
      pipeline(weight.context(), "norm/batch_fold", vk::SpecConstants().set(1, bias.defined() ? 1u : 0u)),
      {weight.arg(), b.arg(), gamma.arg(), beta.arg(), running_mean.arg(), running_var.arg(),
       folded_weight.arg(), folded_bias.arg()},
      push, grid_1d(n), {op, shape_string(weight.shape()), 2.0 * n, 8.0 * n});
}

void fold_batch_norm(std::vector<float>& weight, std::vector<float>& bias, const std::vector<float>& gamma,
                     const std::vector<float>& beta, const std::vector<float>& mean,
                     const std::vector<float>& var, float eps) {
  const size_t c = gamma.size();
  if (c == 0 || beta.size() != c || mean.size() != c || var.size() != c || weight.size() % c != 0 ||
      (!bias.empty() && bias.size() != c))
    throw Error(
        "fold_batch_norm: gamma, beta, mean, var must have Cout values, weight a multiple of Cout, bias "
        "Cout or none");
  const size_t per = weight.size() / c;
  if (bias.empty()) bias.assign(c, 0.0f);
  for (size_t o = 0; o < c; ++o) {
    if (!(var[o] >= 0))
      throw Error("fold_batch_norm: running_var[" + std::to_string(o) + "] is negative or NaN");
    const double s = double(gamma[o]) / std::sqrt(double(var[o]) + double(eps));
    for (size_t i = 0; i < per; ++i) weight[o * per + i] = float(double(weight[o * per + i]) * s);
    bias[o] = float((double(bias[o]) - double(mean[o])) * s + double(beta[o]));
  }
}

}  // namespace uniplane::ops
