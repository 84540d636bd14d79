#include "engine/nn/lr_schedule.h"

#include <algorithm>
#include <cmath>

#include "engine/util/error.h"

namespace uniplane::nn {

void LrSchedule::validate() const {
  if (!(base_lr >= 0)) throw Error("lr schedule: base_lr must be >= 0");
  if (warmup_steps < 0) throw Error("lr schedule: warmup_steps must be >= 0");
  if (!(warmup_start >= 0 && warmup_start <= 1)) throw Error("lr schedule: warmup_start must be in [0, 1]");
  if (kind == Kind::step && (step_size <= 0 || !(gamma > 0)))
    throw Error("lr schedule: step needs step_size > 0 and gamma > 0");
  if (kind == Kind::cosine && total_steps <= warmup_steps)
    throw Error("lr schedule: cosine needs total_steps > warmup_steps");
  if (kind == Kind::cosine && !(min_lr >= 0 && min_lr <= base_lr))
    throw Error("lr schedule: cosine needs 0 <= min_lr <= base_lr");
}

double LrSchedule::lr(int64_t step) const {
  if (step < 0) throw Error("lr schedule: negative step");
  if (step < warmup_steps) {
    const double f = double(step) / double(warmup_steps);
    return base_lr * (warmup_start + (1.0 - warmup_start) * f);
  }
  const int64_t t = step - warmup_steps;
  switch (kind) {
    case Kind::constant:
      return base_lr;
    case Kind::step:
      return base_lr * std::pow(gamma, double(t / step_size));
    case Kind::cosine: {
      const double T = double(total_steps - warmup_steps);
      const double x = std::min(double(t), T) / T;
      return min_lr + (base_lr - min_lr) * 0.5 * (1.0 + std::cos(M_PI * x));
    }
  }
  return base_lr;
}

const char* lr_schedule_kind_name(LrSchedule::Kind k) {
  switch (k) {
    case LrSchedule::Kind::constant:
      return "constant";
    case LrSchedule::Kind::step:
      return "step";
    case LrSchedule::Kind::cosine:
      return "cosine";
  }
  return "?";
}

LrSchedule::Kind parse_lr_schedule_kind(const std::string& s) {
  if (s == "constant") return LrSchedule::Kind::constant;
  if (s == "step") return LrSchedule::Kind::step;
  if (s == "cosine") return LrSchedule::Kind::cosine;
  throw Error("lr schedule: unknown kind '" + s + "' (constant, step, cosine)");
}

}  // namespace uniplane::nn
