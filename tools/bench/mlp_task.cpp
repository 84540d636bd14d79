#include "tools/bench/mlp_task.h"

#include <chrono>
#include <cmath>

#include "engine/nn/checkpoint.h"
#include "engine/nn/functional_losses.h"
#include "engine/nn/rng.h"
#include "engine/ops/basic.h"
#include "engine/util/error.h"

namespace uniplane::bench {

namespace {

std::vector<int64_t> widths(const MlpTaskOptions& o) {
  std::vector<int64_t> w{2};
  for (int i = 0; i < o.hidden_layers; ++i) w.push_back(o.hidden);
  w.push_back(1);
  return w;
}

nlohmann::json config_of(const MlpTaskOptions& o) {
  return {{"task", "fit sin(pi x) cos(pi y)"},
          {"samples", o.samples},
          {"hidden", o.hidden},
          {"hidden_layers", o.hidden_layers},
          {"steps", o.steps},
          {"lr", o.lr},
          {"warmup", o.warmup},
          {"min_lr", o.min_lr},
          {"weight_decay", o.weight_decay},
          {"max_norm", o.max_norm},
          {"seed", o.seed}};
}

}  // namespace

double mlp_task_target(double x, double y) {
  return std::sin(M_PI * x) * std::cos(M_PI * y);
}

MlpTask::MlpTask(vk::Context& ctx, const MlpTaskOptions& options)
    : ctx_(ctx), o_(options), model_(widths(options), ops::Activation::relu), tape_(ctx) {
  if (o_.samples < 1 || o_.hidden < 1 || o_.hidden_layers < 1 || o_.steps <= o_.warmup)
    throw Error("mlp task: needs samples, hidden, hidden_layers >= 1 and steps > warmup");
  arena_ = &model_.materialize(ctx, o_.seed);
  nn::AdamWOptions ao;
  ao.weight_decay = o_.weight_decay;
  ao.clip.max_norm = o_.max_norm;
  ao.clip.track_norm = true;
  ao.dispatch = o_.per_parameter_update ? nn::UpdateDispatch::per_parameter : nn::UpdateDispatch::flat;
  opt_ = std::make_unique<nn::AdamW>(*arena_, ao);
  schedule_.kind = nn::LrSchedule::Kind::cosine;
  schedule_.base_lr = o_.lr;
  schedule_.warmup_steps = o_.warmup;
  schedule_.total_steps = o_.steps;
  schedule_.min_lr = o_.min_lr;
  schedule_.validate();
  tape_.track(*arena_);

  // Points: a jittered grid over [-1, 1]^2 (covers the square evenly for any sample count).
  nn::Rng rng(o_.seed, "mlp_task.data");
  const int64_t side = int64_t(std::ceil(std::sqrt(double(o_.samples))));
  for (int64_t i = 0; i < o_.samples; ++i) {
    const double gx = (double(i % side) + rng.uniform()) / double(side);
    const double gy = (double(i / side) + rng.uniform()) / double(side);
    const float px = float(2 * gx - 1), py = float(2 * std::min(gy, 1.0) - 1);
    xv_.push_back(px);
    xv_.push_back(py);
    tv_.push_back(float(mlp_task_target(px, py)));
  }
  x_ = Tensor::from(ctx, {o_.samples, 2}, xv_, "mlp_task.x");
  t_ = Tensor::from(ctx, {o_.samples, 1}, tv_, "mlp_task.t");
}

std::vector<StepRecord> MlpTask::run(int64_t n) {
  std::vector<StepRecord> out;
  Tensor losses = Tensor::empty(ctx_, {std::max<int64_t>(n, 1) * 2}, DType::f32, "mlp_task.losses");
  for (int64_t i = 0; i < n; ++i) {
    StepRecord r;
    r.step = step_;
    r.lr = schedule_.lr(step_);
    const auto t0 = std::chrono::steady_clock::now();
    vk::Recorder rec(ctx_);
    model_.zero_grad(rec);
    const Tensor loss = nn::mse_loss(rec, &tape_, model_.forward(rec, x_, &tape_), t_);
    tape_.backward(rec, loss);
    opt_->step(rec, r.lr);
    ops::copy(rec, loss, losses, 1, 0, 2 * i);                   // losses and norms stay on the GPU
    ops::copy(rec, opt_->grad_norm(), losses, 1, 0, 2 * i + 1);  // until the end of the run
    rec.submit_and_wait();
    tape_.clear();
    r.step_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    out.push_back(r);
    ++step_;
  }
  if (n > 0) {
    const std::vector<float> v = losses.download<float>();
    for (int64_t i = 0; i < n; ++i) {
      out[size_t(i)].loss = v[size_t(2 * i)];
      out[size_t(i)].grad_norm = v[size_t(2 * i + 1)];
    }
  }
  return out;
}

double MlpTask::loss() {
  vk::Recorder rec(ctx_);
  const Tensor l = nn::mse_loss(rec, nullptr, model_.forward(rec, x_, nullptr), t_);
  rec.submit_and_wait();
  return l.download<float>()[0];
}

void MlpTask::save(const std::string& path) const {
  nn::save_checkpoint(path, *arena_, opt_.get(), {step_, config_of(o_)});
}

void MlpTask::load(const std::string& path) {
  const nn::CheckpointInfo info = nn::load_checkpoint(path, *arena_, opt_.get());
  if (info.config != config_of(o_))
    throw Error(path + ": checkpoint config " + info.config.dump() + " differs from this run's " +
                config_of(o_).dump());
  step_ = info.step;
}

}  // namespace uniplane::bench
