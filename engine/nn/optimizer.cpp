#include "engine/nn/optimizer.h"

#include <cmath>

#include "engine/ops/op_util.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline_cache.h"

namespace uniplane::nn {

static_assert(kArenaAlign == 256, "shaders/optim/*.comp map element i to block i >> 8");
static_assert(ops::kLocal1D == 256, "the reduction shaders need a power-of-two local size");

namespace {
const vk::Pipeline& pipeline(vk::Context& ctx, const char* shader) {
  return ctx.pipelines().get(shader, vk::SpecConstants().set(0, ops::kLocal1D));
}
}  // namespace

Optimizer::Optimizer(ParameterArena& arena, const ClipOptions& clip, std::string kind)
    : arena_(&arena), clip_(clip), kind_(std::move(kind)) {
  clip_result_ = Tensor::from(arena.context(), {2}, std::vector<float>{0.0f, 1.0f}, kind_ + "_grad_norm");
  // Chunks of whole local sizes, at most kLocal1D of them, so pass 2 is one workgroup.
  const uint64_t n = uint64_t(arena.padded_numel());
  const uint64_t per_group = (n + ops::kLocal1D - 1) / ops::kLocal1D;
  chunk_ = uint32_t((per_group + ops::kLocal1D - 1) / ops::kLocal1D * ops::kLocal1D);
  groups_ = ops::div_up(n, chunk_);
  partials_ = Tensor::empty(arena.context(), {int64_t(groups_)}, DType::f32, kind_ + "_grad_partials");
}

Tensor Optimizer::add_state(const std::string& name) {
  Tensor t = Tensor::from(arena_->context(), {arena_->padded_numel()},
                          std::vector<float>(size_t(arena_->padded_numel()), 0.0f), kind_ + "_" + name);
  state_.emplace_back(name, t);
  return t;
}

std::vector<std::pair<int64_t, int64_t>> Optimizer::dispatch_ranges(UpdateDispatch d) const {
  const ParameterArena& a = *arena_;
  if (d == UpdateDispatch::flat || a.parameters().empty()) return {{0, a.padded_numel()}};
  std::vector<std::pair<int64_t, int64_t>> out;
  for (size_t i = 0; i < a.parameters().size(); ++i) {
    const int64_t begin = a.parameters()[i]->offset;
    const int64_t end = i + 1 < a.parameters().size() ? a.parameters()[i + 1]->offset : a.padded_numel();
    out.emplace_back(begin, end);
  }
  return out;
}

void Optimizer::record_clip(vk::Recorder& rec) {
  vk::Context& ctx = arena_->context();
  const Tensor& g = arena_->grads();
  struct {
    uint32_t n, chunk;
  } p1{uint32_t(g.numel()), chunk_};
  rec.dispatch(pipeline(ctx, "optim/grad_sq_partial"), {g.arg(), partials_.arg()}, p1, {groups_, 1, 1},
               {"grad_sq_partial", std::to_string(p1.n), 2.0 * p1.n, 4.0 * p1.n});
  struct {
    uint32_t count;
    float max_norm;
  } p2{groups_, float(clip_.max_norm)};
  rec.dispatch(pipeline(ctx, "optim/clip_scale"), {partials_.arg(), clip_result_.arg()}, p2, {1, 1, 1},
               {"clip_scale", std::to_string(groups_), double(groups_), 4.0 * groups_ + 8});
}

void Optimizer::step(vk::Recorder& rec, double lr) {
  if (!(lr >= 0) || !std::isfinite(lr))
    throw Error(kind_ + ": learning rate " + std::to_string(lr) + " is not >= 0");
  if (clip_.max_norm > 0 || clip_.track_norm) record_clip(rec);
  update(rec, lr, step_ + 1);
  arena_->touch();  // values change: derived data (folded batch norms) must refresh
  ++step_;
}

AdamW::AdamW(ParameterArena& arena, const AdamWOptions& options)
    : Optimizer(arena, options.clip, "adamw"), options_(options) {
  ops::require(options.beta1 >= 0 && options.beta1 < 1 && options.beta2 >= 0 && options.beta2 < 1, "adamw",
               "betas must be in [0, 1)");
  ops::require(options.eps > 0 && options.weight_decay >= 0, "adamw",
               "eps must be > 0 and weight decay >= 0");
  exp_avg_ = add_state("exp_avg");
  exp_avg_sq_ = add_state("exp_avg_sq");
}

void AdamW::update(vk::Recorder& rec, double lr, int64_t step) {
  const ParameterArena& a = *arena_;
  struct {
    uint32_t n, block_offset;
    float lr, beta1, beta2, eps, weight_decay, bias_correction1, bias_correction2_sqrt;
  } p{0,
      0,
      float(lr),
      float(options_.beta1),
      float(options_.beta2),
      float(options_.eps),
      float(options_.weight_decay),
      float(1.0 - std::pow(options_.beta1, double(step))),
      float(std::sqrt(1.0 - std::pow(options_.beta2, double(step))))};
  for (auto [begin, end] : dispatch_ranges(options_.dispatch)) {
    p.n = uint32_t(end - begin);
    p.block_offset = uint32_t(begin / kArenaAlign);
    rec.dispatch(pipeline(a.context(), "optim/adamw"),
                 {a.values().slice(begin, end).arg(), a.grads().slice(begin, end).arg(),
                  exp_avg_.slice(begin, end).arg(), exp_avg_sq_.slice(begin, end).arg(),
                  a.block_table().arg(), a.param_table().arg(), clip_result_.arg()},
                 p, ops::grid_1d(p.n), {"adamw", std::to_string(p.n), 18.0 * p.n, 7.0 * 4.0 * p.n});
  }
}

Sgd::Sgd(ParameterArena& arena, const SgdOptions& options)
    : Optimizer(arena, options.clip, "sgd"), options_(options) {
  ops::require(options.momentum >= 0 && options.weight_decay >= 0, "sgd",
               "momentum and weight decay must be >= 0");
  ops::require(!options.nesterov || options.momentum > 0, "sgd", "Nesterov momentum needs momentum > 0");
  momentum_ = add_state("momentum");
}

void Sgd::update(vk::Recorder& rec, double lr, int64_t step) {
  (void)step;
  const ParameterArena& a = *arena_;
  struct {
    uint32_t n, block_offset;
    float lr, momentum, weight_decay;
    uint32_t nesterov;
  } p{0, 0, float(lr), float(options_.momentum), float(options_.weight_decay), options_.nesterov ? 1u : 0u};
  for (auto [begin, end] : dispatch_ranges(options_.dispatch)) {
    p.n = uint32_t(end - begin);
    p.block_offset = uint32_t(begin / kArenaAlign);
    rec.dispatch(
        pipeline(a.context(), "optim/sgd"),
        {a.values().slice(begin, end).arg(), a.grads().slice(begin, end).arg(),
         momentum_.slice(begin, end).arg(), a.block_table().arg(), a.param_table().arg(), clip_result_.arg()},
        p, ops::grid_1d(p.n), {"sgd", std::to_string(p.n), 6.0 * p.n, 5.0 * 4.0 * p.n});
  }
}

}  // namespace uniplane::nn
