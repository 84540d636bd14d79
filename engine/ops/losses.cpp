#include "engine/ops/losses.h"

#include <cmath>
#include <string>
#include <utility>

#include "engine/ops/aliasing.h"
#include "engine/ops/op_util.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline_cache.h"

namespace uniplane::ops {

namespace {

static_assert((kLocal1D & (kLocal1D - 1)) == 0, "the forwards' workgroup_sum needs a power-of-two size");

const vk::Pipeline& pipeline(vk::Context& ctx, const char* shader, vk::SpecConstants spec = {}) {
  return ctx.pipelines().get(shader, spec.set(0, kLocal1D));
}

uint32_t check_pair(const Tensor& x, const Tensor& t, const std::string& op) {
  require(x.defined() && t.defined(), op, "input or target is undefined");
  require_dtype(x, DType::f32, op);
  require_dtype(t, DType::f32, op);
  require(x.shape() == t.shape(), op,
          "input '" + x.name() + "' is " + shape_string(x.shape()) + ", target '" + t.name() + "' is " +
              shape_string(t.shape()) + "; they must have one shape");
  require(x.numel() > 0, op, "the input is empty");
  return checked_u32(x.numel(), op, "element count");
}

void check_grad_args(const Tensor& x, const Tensor& dloss, const GradOut& dx, const std::string& op) {
  require(dloss.defined() && dloss.numel() == 1 && dloss.dtype() == DType::f32, op,
          "the loss gradient must be one f32 value");
  require(dx.tensor.defined() && dx.tensor.dtype() == DType::f32 && dx.tensor.numel() == x.numel(), op,
          "the input gradient must be f32 with the input's " + std::to_string(x.numel()) + " elements");
}

// Fixed chunk sizes of pass 1 (so the summation order depends on the shape only).
constexpr uint32_t kElementChunk = 16384;  // MSE, BCE: elements per workgroup; dice: values per row chunk
constexpr uint32_t kRowChunk = 1024;       // softmax CE: rows per workgroup

enum class FinishMode : uint32_t { mean = 0, ratio = 1, dice = 2 };

Tensor make_partials(vk::Context& ctx, uint32_t parts, const char* op) {
  return Tensor::empty(ctx, {2 * int64_t(parts)}, DType::f32, std::string(op) + ".partials");
}

// Pass 2: the stats (stats_size floats) from pass 1's partials.
Tensor finish(vk::Recorder& rec, const Tensor& partials, FinishMode mode, uint32_t parts, uint32_t count,
              float smooth, int64_t stats_size, const char* op) {
  vk::Context& ctx = partials.context();
  Tensor stats = Tensor::empty(ctx, {stats_size}, DType::f32, std::string(op) + ".stats");
  struct {
    uint32_t parts, count;
    float smooth;
  } push{parts, count, smooth};
  rec.dispatch(pipeline(ctx, "loss/finish", vk::SpecConstants().set(1, uint32_t(mode))),
               {partials.arg(), stats.arg()}, push, {1, 1, 1},
               {std::string(op) + "_finish", std::to_string(partials.numel() / 2), double(partials.numel()),
                4.0 * double(partials.numel() + stats_size)});
  return stats;
}

}  // namespace

Tensor mse_forward(vk::Recorder& rec, const Tensor& x, const Tensor& target) {
  const std::string op = "mse_forward";
  const uint32_t n = check_pair(x, target, op);
  const uint32_t parts = div_up(n, kElementChunk);
  Tensor partials = make_partials(x.context(), parts, "mse");
  struct {
    uint32_t n, chunk;
  } push{n, kElementChunk};
  rec.dispatch(pipeline(x.context(), "loss/mse_forward"), {x.arg(), target.arg(), partials.arg()}, push,
               {parts, 1, 1}, {op, shape_string(x.shape()), 3.0 * n, 8.0 * n});
  return finish(rec, partials, FinishMode::mean, parts, n, 0, 4, "mse");
}

void mse_backward(vk::Recorder& rec, const Tensor& x, const Tensor& target, const Tensor& dloss,
                  const GradOut& dx) {
  const std::string op = "mse_backward";
  const uint32_t n = check_pair(x, target, op);
  check_grad_args(x, dloss, dx, op);
  struct {
    uint32_t n, accumulate;
  } push{n, dx.accumulate ? 1u : 0u};
  rec.dispatch(pipeline(x.context(), "loss/mse_backward"),
               {x.arg(), target.arg(), dloss.arg(), dx.tensor.arg()}, push, grid_1d(n),
               {op, shape_string(x.shape()), 4.0 * n, 12.0 * n});
}

Tensor bce_with_logits_forward(vk::Recorder& rec, const Tensor& logits, const Tensor& target,
                               const BceOptions& options) {
  const std::string op = "bce_with_logits_forward";
  const uint32_t n = check_pair(logits, target, op);
  require(std::isfinite(options.pos_weight) && options.pos_weight > 0, op, "pos_weight must be > 0");
  const uint32_t parts = div_up(n, kElementChunk);
  Tensor partials = make_partials(logits.context(), parts, "bce");
  struct {
    uint32_t n, chunk;
    float pos_weight;
  } push{n, kElementChunk, options.pos_weight};
  rec.dispatch(pipeline(logits.context(), "loss/bce_logits_forward"),
               {logits.arg(), target.arg(), partials.arg()}, push, {parts, 1, 1},
               {op, shape_string(logits.shape()), 10.0 * n, 8.0 * n});
  return finish(rec, partials, FinishMode::mean, parts, n, 0, 4, "bce");
}

void bce_with_logits_backward(vk::Recorder& rec, const Tensor& logits, const Tensor& target,
                              const BceOptions& options, const Tensor& dloss, const GradOut& dlogits) {
  const std::string op = "bce_with_logits_backward";
  const uint32_t n = check_pair(logits, target, op);
  check_grad_args(logits, dloss, dlogits, op);
  struct {
    uint32_t n, accumulate;
    float pos_weight;
  } push{n, dlogits.accumulate ? 1u : 0u, options.pos_weight};
  rec.dispatch(pipeline(logits.context(), "loss/bce_logits_backward"),
               {logits.arg(), target.arg(), dloss.arg(), dlogits.tensor.arg()}, push, grid_1d(n),
               {op, shape_string(logits.shape()), 10.0 * n, 12.0 * n});
}

namespace {
struct CeDims {
  uint32_t rows, classes;
};
CeDims check_ce(const Tensor& logits, const Tensor& target, const Tensor& w, const std::string& op) {
  require(logits.defined() && target.defined(), op, "logits or target is undefined");
  require_dtype(logits, DType::f32, op);
  require_dtype(target, DType::i32, op);
  require(logits.rank() == 2 && logits.numel() > 0, op,
          "logits '" + logits.name() + "' are " + shape_string(logits.shape()) + ", expected rows x classes");
  require(target.numel() == logits.dim(0), op,
          "target '" + target.name() + "' has " + std::to_string(target.numel()) + " values for " +
              std::to_string(logits.dim(0)) + " rows");
  if (w.defined()) {
    require_dtype(w, DType::f32, op);
    require(w.numel() == logits.dim(1), op,
            "class weights have " + std::to_string(w.numel()) + " values for " +
                std::to_string(logits.dim(1)) + " classes");
  }
  checked_u32(logits.numel(), op, "element count");
  return {uint32_t(logits.dim(0)), uint32_t(logits.dim(1))};
}
}  // namespace

Tensor softmax_cross_entropy_forward(vk::Recorder& rec, const Tensor& logits, const Tensor& target,
                                     const Tensor& class_weight) {
  const std::string op = "softmax_cross_entropy_forward";
  const CeDims d = check_ce(logits, target, class_weight, op);
  const uint32_t parts = div_up(d.rows, kRowChunk);
  Tensor partials = make_partials(logits.context(), parts, "softmax_ce");
  const bool has_w = class_weight.defined();
  struct {
    uint32_t rows, classes, chunk;
  } push{d.rows, d.classes, kRowChunk};
  const double n = double(d.rows) * d.classes;
  rec.dispatch(pipeline(logits.context(), "loss/softmax_ce_forward", vk::SpecConstants().set_bool(1, has_w)),
               {logits.arg(), target.arg(), has_w ? class_weight.arg() : logits.arg(), partials.arg()}, push,
               {parts, 1, 1}, {op, shape_string(logits.shape()), 4.0 * n, 4.0 * n + 8.0 * d.rows});
  return finish(rec, partials, FinishMode::ratio, parts, d.rows, 0, 4, "softmax_ce");
}

void softmax_cross_entropy_backward(vk::Recorder& rec, const Tensor& logits, const Tensor& target,
                                    const Tensor& class_weight, const Tensor& stats, const Tensor& dloss,
                                    const GradOut& dlogits) {
  const std::string op = "softmax_cross_entropy_backward";
  const CeDims d = check_ce(logits, target, class_weight, op);
  check_grad_args(logits, dloss, dlogits, op);
  require(stats.defined() && stats.numel() >= 2, op, "stats must come from softmax_cross_entropy_forward");
  const bool has_w = class_weight.defined();
  struct {
    uint32_t rows, classes, accumulate;
  } push{d.rows, d.classes, dlogits.accumulate ? 1u : 0u};
  const double n = double(d.rows) * d.classes;
  rec.dispatch(pipeline(logits.context(), "loss/softmax_ce_backward", vk::SpecConstants().set_bool(1, has_w)),
               {logits.arg(), target.arg(), has_w ? class_weight.arg() : logits.arg(), stats.arg(),
                dloss.arg(), dlogits.tensor.arg()},
               push, grid_1d(d.rows), {op, shape_string(logits.shape()), 6.0 * n, 12.0 * n});
}

namespace {
CeDims check_dice(const Tensor& x, const Tensor& t, const DiceOptions& o, const std::string& op) {
  check_pair(x, t, op);
  require(x.rank() == 2, op,
          "input '" + x.name() + "' is " + shape_string(x.shape()) + ", expected masks x values");
  require(std::isfinite(o.smooth) && o.smooth > 0, op, "smooth must be > 0 (it keeps empty masks defined)");
  return {uint32_t(x.dim(0)), uint32_t(x.dim(1))};
}
}  // namespace

Tensor dice_forward(vk::Recorder& rec, const Tensor& x, const Tensor& target, const DiceOptions& options) {
  const std::string op = "dice_forward";
  const CeDims d = check_dice(x, target, options, op);
  require(d.rows <= x.context().caps().max_workgroup_count[1], op, "too many masks for the device's grid");
  const uint32_t chunks = div_up(d.classes, kElementChunk);
  Tensor partials = make_partials(x.context(), d.rows * chunks, "dice");
  struct {
    uint32_t n, chunk, chunks;
  } push{d.classes, kElementChunk, chunks};
  const double n = double(d.rows) * d.classes;
  rec.dispatch(
      pipeline(x.context(), "loss/dice_forward", vk::SpecConstants().set_bool(1, options.from_logits)),
      {x.arg(), target.arg(), partials.arg()}, push, {chunks, d.rows, 1},
      {op, shape_string(x.shape()), (options.from_logits ? 7.0 : 3.0) * n, 8.0 * n});
  return finish(rec, partials, FinishMode::dice, chunks, d.rows, options.smooth, 4 + 2 * int64_t(d.rows),
                "dice");
}

void dice_backward(vk::Recorder& rec, const Tensor& x, const Tensor& target, const DiceOptions& options,
                   const Tensor& stats, const Tensor& dloss, const GradOut& dx) {
  const std::string op = "dice_backward";
  const CeDims d = check_dice(x, target, options, op);
  check_grad_args(x, dloss, dx, op);
  require(stats.defined() && stats.numel() == 4 + 2 * int64_t(d.rows), op,
          "stats must come from dice_forward");
  struct {
    uint32_t rows, n;
    float smooth;
    uint32_t accumulate;
  } push{d.rows, d.classes, options.smooth, dx.accumulate ? 1u : 0u};
  const double n = double(d.rows) * d.classes;
  rec.dispatch(
      pipeline(x.context(), "loss/dice_backward", vk::SpecConstants().set_bool(1, options.from_logits)),
      {x.arg(), target.arg(), stats.arg(), dloss.arg(), dx.tensor.arg()}, push, grid_1d(n),
      {op, shape_string(x.shape()), 10.0 * n, 12.0 * n});
}

namespace {
void require_scalar(const Tensor& t, const char* what, const std::string& op) {
  require(t.defined() && t.numel() == 1 && t.dtype() == DType::f32, op,
          std::string(what) + " must be one f32 value");
}
}  // namespace

namespace {

// rows, cols of a cosine pair (rank 2, one shape, cols in [1, 4096]).
std::pair<uint32_t, uint32_t> check_cosine(const Tensor& x, const Tensor& t, const CosineOptions& o,
                                           const std::string& op) {
  check_pair(x, t, op);
  require(x.rank() == 2 && x.dim(1) >= 1 && x.dim(1) <= 4096, op,
          "input '" + x.name() + "' is " + shape_string(x.shape()) + ", expected rows x cols, cols <= 4096");
  require(std::isfinite(o.eps) && o.eps > 0, op, "eps must be > 0");
  return {checked_u32(x.dim(0), op, "row count"), uint32_t(x.dim(1))};
}

}  // namespace

Tensor cosine_distance_forward(vk::Recorder& rec, const Tensor& x, const Tensor& target,
                               const CosineOptions& options) {
  const std::string op = "cosine_distance_forward";
  const auto [rows, cols] = check_cosine(x, target, options, op);
  const uint32_t parts = div_up(rows, kRowChunk);
  Tensor partials = make_partials(x.context(), parts, "cosine");
  struct {
    uint32_t rows, cols, chunk;
    float eps;
  } push{rows, cols, kRowChunk, options.eps};
  rec.dispatch(
      pipeline(x.context(), "loss/cosine_forward", vk::SpecConstants().set(1, options.absolute ? 1u : 0u)),
      {x.arg(), target.arg(), partials.arg()}, push, {parts, 1, 1},
      {op, shape_string(x.shape()), 6.0 * rows * cols, 8.0 * rows * cols});
  return finish(rec, partials, FinishMode::mean, parts, rows, 0, 4, "cosine");
}

void cosine_distance_backward(vk::Recorder& rec, const Tensor& x, const Tensor& target,
                              const CosineOptions& options, const Tensor& dloss, const GradOut& dx) {
  const std::string op = "cosine_distance_backward";
  const auto [rows, cols] = check_cosine(x, target, options, op);
  check_grad_args(x, dloss, dx, op);
  struct {
    uint32_t rows, cols, accumulate;
    float eps;
  } push{rows, cols, dx.accumulate ? 1u : 0u, options.eps};
  rec.dispatch(
      pipeline(x.context(), "loss/cosine_backward", vk::SpecConstants().set(1, options.absolute ? 1u : 0u)),
      {x.arg(), target.arg(), dloss.arg(), dx.tensor.arg()}, push, grid_1d(rows),
      {op, shape_string(x.shape()), 10.0 * rows * cols, 12.0 * rows * cols});
}

Tensor weighted_sum_forward(vk::Recorder& rec, const Tensor& a, float wa, const Tensor& b, float wb) {
  const std::string op = "weighted_sum";
  require_scalar(a, "a", op);
  require_scalar(b, "b", op);
  require(std::isfinite(wa) && std::isfinite(wb), op, "weights must be finite");
  Tensor y = Tensor::empty(a.context(), {1}, DType::f32, "weighted_sum");
  struct {
    float wa, wb;
  } push{wa, wb};
  rec.dispatch(a.context().pipelines().get("loss/weighted_sum"), {a.arg(), b.arg(), y.arg()}, push, {1, 1, 1},
               {op, "1", 3, 12});
  return y;
}

void weighted_sum_backward(vk::Recorder& rec, const Tensor& dy, float wa, const GradOut& da, float wb,
                           const GradOut& db) {
  const std::string op = "weighted_sum_backward";
  require_scalar(dy, "dy", op);
  const bool has_a = da.tensor.defined(), has_b = db.tensor.defined();
  if (!has_a && !has_b) return;
  if (has_a) require_scalar(da.tensor, "da", op);
  if (has_b) require_scalar(db.tensor, "db", op);
  // The shader writes its first target always: put a wanted one there.
  const GradOut& first = has_a ? da : db;
  struct {
    float wa, wb;
    uint32_t acc_a, acc_b, has_b;
  } push{has_a ? wa : wb, wb, first.accumulate ? 1u : 0u, db.accumulate ? 1u : 0u, has_a && has_b ? 1u : 0u};
  const Tensor& second = has_a && has_b ? db.tensor : first.tensor;
  require(!(has_a && has_b && same_elements(da.tensor, db.tensor)), op,
          "da and db are one tensor: pass db undefined and the summed weight");
  rec.dispatch(dy.context().pipelines().get("loss/weighted_sum_backward"),
               {dy.arg(), first.tensor.arg(), second.arg()}, push, {1, 1, 1}, {op, "1", 4, 20});
}

}  // namespace uniplane::ops
