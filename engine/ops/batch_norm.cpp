#include "engine/ops/batch_norm.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/ops/aliasing.h"
#include "engine/ops/op_util.h"
#include "engine/ops/rows.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline_cache.h"

namespace uniplane::ops {

namespace {

constexpr uint32_t kMinRowsPerChunk = 64;
constexpr uint32_t kRowsPerInvocation = 16;  // apply and dx: one channel group over this many rows

struct Dims {
  uint32_t m, c;
  bool vec4() const { return c % 4 == 0; }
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

constexpr VkFormat kVec4 = VK_FORMAT_R32G32B32A32_SFLOAT;

// The row passes come as an rgba32f texel-buffer shader (C % 4 == 0, every M x C operand's view aligned
// for a texel buffer and within the device's texel limit) and a scalar storage-buffer one (any C or view).
enum class BnKernel { vec4, scalar };

BnKernel bn_kernel(vk::Context& ctx, Dims d, std::initializer_list<const Tensor*> ts) {
  if (!d.vec4()) return BnKernel::scalar;
  const uint64_t align = std::max<uint64_t>(ctx.caps().min_texel_buffer_offset_alignment, 16);
  bool texel = uint64_t(d.m) * d.c / 4 <= ctx.caps().max_texel_buffer_elements;
  for (const Tensor* t : ts) texel = texel && t->offset() % align == 0;
  return texel ? BnKernel::vec4 : BnKernel::scalar;
}

// Channel groups per row: C / 4 for the vec4 kernels, C for the scalar ones.
uint32_t group_count(Dims d, BnKernel kind) {
  return kind == BnKernel::vec4 ? d.c / 4 : d.c;
}

const vk::Pipeline& row_pipeline(vk::Context& ctx, const char* pass, BnKernel kind, Activation act,
                                 vk::SpecConstants spec = {}) {
  return ctx.pipelines().get(
      std::string("norm/batch_") + pass + (kind == BnKernel::vec4 ? "_vec4" : "_scalar"),
      spec.set(0, kLocal1D).set(1, uint32_t(act)));
}

// An M x C operand: an rgba32f texel view for the vec4 kernels, the plain buffer otherwise.
vk::Arg row_arg(const Tensor& t, BnKernel kind) {
  return kind == BnKernel::vec4 ? t.arg(kVec4) : t.arg();
}

// Rows per chunk of the statistics pass: at least kMinRowsPerChunk, more where the finalisation's two
// walks over the chunks would pass the device's loop limit.
struct Chunks {
  uint32_t rows, count;
};

Chunks chunks_of(const vk::DeviceCaps& caps, uint32_t m, const std::string& op) {
  const uint64_t limit = loop_iteration_limit(caps);
  const uint64_t max_chunks = std::max<uint64_t>(limit / 2, 1);
  const uint32_t rows = std::max<uint32_t>(kMinRowsPerChunk, div_up(m, max_chunks));
  require(uint64_t(rows) <= limit, op,
          std::to_string(m) + " rows are too many for this device's loop limit (" + std::to_string(limit) +
              " iterations per invocation)");
  return {rows, div_up(m, rows)};
}

struct FinalizePush {
  uint32_t m, c, chunks, rows;
  float eps, momentum;
  uint32_t flags;
};

// Chunk partials (batch_stats, mode 0 forward / 1 backward) into a chunks x 2C tensor.
Tensor chunk_stats(vk::Recorder& rec, uint32_t mode, const Tensor& x, const Tensor& dy, const Tensor& stats,
                   const Tensor& gamma, const Tensor& beta, Activation act, Dims d, Chunks k,
                   const std::string& op) {
  vk::Context& ctx = x.context();
  const Tensor part = Tensor::empty(ctx, {int64_t(k.count), 2 * int64_t(d.c)}, DType::f32, op + ".partials");
  const Tensor& bound = mode == 0 ? x : dy;  // inputs the forward does not read are bound, unused
  const BnKernel kind = bn_kernel(ctx, d, {&x, &bound});
  struct {
    uint32_t m, cv, chunks, rows;
  } push{d.m, group_count(d, kind), k.count, k.rows};
  const double n = double(d.m) * d.c;
  rec.dispatch(
      row_pipeline(ctx, "stats", kind, mode == 0 ? Activation::none : act, vk::SpecConstants().set(2, mode)),
      {row_arg(x, kind), row_arg(bound, kind), (mode == 0 ? x : stats).arg(), (mode == 0 ? x : gamma).arg(),
       (mode == 0 ? x : beta).arg(), part.arg()},
      push, grid_1d(uint64_t(k.count) * push.cv),
      {op + " chunk_stats", shape_string(x.shape()), (mode == 0 ? 4.0 : 6.0) * n,
       4.0 * n * (mode == 0 ? 1 : 2) + 8.0 * k.count * d.c});
  return part;
}

void apply(vk::Recorder& rec, const Tensor& x, const Tensor& stats, const Tensor& gamma, const Tensor& beta,
           Dims d, Activation act, const Tensor& y, const std::string& op) {
  const BnKernel kind = bn_kernel(x.context(), d, {&x, &y});
  struct {
    uint32_t m, cv, blocks;
  } push{d.m, group_count(d, kind), div_up(d.m, kRowsPerInvocation)};
  const double n = double(d.m) * d.c;
  rec.dispatch(row_pipeline(x.context(), "apply", kind, act, vk::SpecConstants().set(2, kRowsPerInvocation)),
               {row_arg(x, kind), stats.arg(), gamma.arg(), beta.arg(), row_arg(y, kind)}, push,
               grid_1d(uint64_t(push.blocks) * push.cv),
               {op + " apply", shape_string(x.shape()), (act == Activation::none ? 3.0 : 4.0) * n, 8.0 * n});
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
                              const Tensor& y, const Tensor& stats, const Tensor& num_batches_tracked) {
  const std::string op = "batch_norm";
  const Dims d = dims_of(x, op);
  check_forward(x, gamma, beta, y, d, p, op);
  require_vector(stats, 2 * d.c, op, "stats");
  const bool update = running_mean.defined() || running_var.defined();
  if (update) {
    require_vector(running_mean, d.c, op, "running_mean");
    require_vector(running_var, d.c, op, "running_var");
  }
  if (num_batches_tracked.defined()) require_vector(num_batches_tracked, 1, op, "num_batches_tracked");
  require(d.m > 0, op, "x '" + x.name() + "' has no rows: batch statistics need at least one");
  vk::Context& ctx = x.context();
  const Chunks k = chunks_of(ctx.caps(), d.m, op);
  const Tensor part =
      chunk_stats(rec, 0, x, Tensor(), Tensor(), Tensor(), Tensor(), Activation::none, d, k, op);
  const FinalizePush push{d.m,
                          d.c,
                          k.count,
                          k.rows,
                          p.eps,
                          p.momentum,
                          (update ? 1u : 0u) | (num_batches_tracked.defined() ? 2u : 0u)};
  const Tensor& rm = update ? running_mean : stats;  // bound, unused without the update
  const Tensor& rv = update ? running_var : stats;
  const Tensor& count = num_batches_tracked.defined() ? num_batches_tracked : stats;
  rec.dispatch(
      ctx.pipelines().get("norm/batch_finalize", vk::SpecConstants().set(0, kLocal1D).set(1, 0u)),
      {part.arg(), rm.arg(), rv.arg(), count.arg(), stats.arg(), stats.arg(), stats.arg(), stats.arg()}, push,
      grid_1d(d.c),
      {op + " finalize", std::to_string(d.c), 6.0 * k.count * d.c, 8.0 * k.count * d.c + 24.0 * d.c});
  apply(rec, x, stats, gamma, beta, d, p.activation, y, op);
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
  const FinalizePush push{d.m, d.c, 0, 0, p.eps, p.momentum, 0};
  rec.dispatch(ctx.pipelines().get("norm/batch_finalize", vk::SpecConstants().set(0, kLocal1D).set(1, 1u)),
               {stats.arg(), running_mean.arg(), running_var.arg(), stats.arg(), stats.arg(), stats.arg(),
                stats.arg(), stats.arg()},
               push, grid_1d(d.c), {op + " finalize", std::to_string(d.c), 2.0 * d.c, 16.0 * d.c});
  apply(rec, x, stats, gamma, beta, d, p.activation, y, op);
}

void batch_norm_backward(vk::Recorder& rec, const Tensor& x, const Tensor& gamma, const Tensor& beta,
                         const Tensor& stats, const Tensor& dy, Activation act, const BatchNormGrads& g) {
  const std::string op = "batch_norm_backward";
  const Dims d = dims_of(x, op);
  require_vector(gamma, d.c, op, "gamma");
  require_vector(beta, d.c, op, "beta");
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
  const Chunks k = chunks_of(ctx.caps(), d.m, op);
  const Tensor part = chunk_stats(rec, 1, x, dy, stats, gamma, beta, act, d, k, op);
  const Tensor sums = Tensor::empty(ctx, {int64_t(2 * d.c)}, DType::f32, "bn.dsums");
  const uint32_t flags = (g.dgamma.tensor.defined() ? 4u : 0u) | (g.dbeta.tensor.defined() ? 8u : 0u) |
                         (g.dgamma.accumulate ? 16u : 0u) | (g.dbeta.accumulate ? 32u : 0u);
  const FinalizePush push{d.m, d.c, k.count, k.rows, 0.0f, 0.0f, flags};
  const Tensor& dg = g.dgamma.tensor.defined() ? g.dgamma.tensor : sums;  // bound, unused when not wanted
  const Tensor& db = g.dbeta.tensor.defined() ? g.dbeta.tensor : sums;
  rec.dispatch(
      ctx.pipelines().get("norm/batch_finalize", vk::SpecConstants().set(0, kLocal1D).set(1, 2u)),
      {part.arg(), stats.arg(), stats.arg(), stats.arg(), stats.arg(), sums.arg(), dg.arg(), db.arg()}, push,
      grid_1d(d.c),
      {op + " finalize", std::to_string(d.c), 2.0 * k.count * d.c, 8.0 * k.count * d.c + 24.0 * d.c});
  if (!g.dx.tensor.defined()) return;
  const Tensor& dx = g.dx.tensor;
  const BnKernel kind = bn_kernel(ctx, d, {&x, &dy, &dx});
  struct {
    uint32_t m, cv, blocks, accumulate;
  } dx_push{d.m, group_count(d, kind), div_up(d.m, kRowsPerInvocation), g.dx.accumulate ? 1u : 0u};
  const double n = double(d.m) * d.c;
  std::vector<vk::Arg> args{row_arg(x, kind), row_arg(dy, kind), stats.arg(),      sums.arg(),
                            gamma.arg(),      beta.arg(),        row_arg(dx, kind)};
  if (kind == BnKernel::vec4) args.push_back((g.dx.accumulate ? dx : x).arg(kVec4));
  vk::SpecConstants spec = vk::SpecConstants().set(2, kRowsPerInvocation);
  if (kind == BnKernel::vec4) spec.set_bool(3, g.dx.accumulate);
  rec.dispatch(row_pipeline(ctx, "dx", kind, act, spec), args, dx_push,
               grid_1d(uint64_t(dx_push.blocks) * dx_push.cv),
               {op + " dx", shape_string(x.shape()), (act == Activation::none ? 9.0 : 12.0) * n,
                4.0 * n * (g.dx.accumulate ? 4 : 3)});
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
