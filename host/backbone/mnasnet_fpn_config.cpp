#include "host/backbone/mnasnet_fpn_config.h"

#include <cmath>

#include "engine/util/error.h"

namespace uniplane::backbone {

namespace {

// torchvision.models.mnasnet._round_to_multiple_of(val, 8, round_up_bias=0.9).
int64_t round_to_multiple_of_8(double val) {
  const int64_t divisor = 8;
  const int64_t v = std::max<int64_t>(divisor, int64_t(val + divisor / 2.0) / divisor * divisor);
  return double(v) >= 0.9 * val ? v : v + divisor;
}

}  // namespace

MnasFpnConfig MnasFpnConfig::preset(const std::string& name) {
  if (name == "paper") return paper();
  if (name == "small") return small();
  throw Error("backbone config: unknown preset '" + name + "' (choose paper or small)");
}

MnasFpnConfig MnasFpnConfig::from_json(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw Error(source + ": the backbone config must be a JSON object");
  MnasFpnConfig c;
  for (const auto& [key, value] : j.items()) {
    if (key == "alpha") {
      if (!value.is_number()) throw Error(source + ": \"alpha\" must be a number");
      c.alpha = value.get<double>();
    } else if (key == "bn_momentum") {
      if (!value.is_number()) throw Error(source + ": \"bn_momentum\" must be a number");
      c.bn_momentum = value.get<double>();
    } else if (key == "height" || key == "width") {
      if (!value.is_number_integer()) throw Error(source + ": \"" + key + "\" must be an integer");
      (key == "height" ? c.height : c.width) = value.get<int64_t>();
    } else {
      throw Error(source + ": unknown backbone config field \"" + key +
                  "\" (alpha, bn_momentum, height, width)");
    }
  }
  c.validate(source);
  return c;
}

nlohmann::json MnasFpnConfig::to_json() const {
  return {{"alpha", alpha}, {"bn_momentum", bn_momentum}, {"height", height}, {"width", width}};
}

void MnasFpnConfig::validate(const std::string& source) const {
  if (!(std::isfinite(alpha) && alpha > 0 && alpha <= 4))
    throw Error(source + ": \"alpha\" must be in (0, 4], got " + std::to_string(alpha));
  if (!(bn_momentum >= 0 && bn_momentum <= 1))
    throw Error(source + ": \"bn_momentum\" must be in [0, 1], got " + std::to_string(bn_momentum));
  for (const auto& [name, v] : {std::pair<const char*, int64_t>{"height", height}, {"width", width}})
    if (v <= 0 || v % 16 != 0 || v > 8192)
      throw Error(source + ": \"" + name + "\" must be a positive multiple of 16 up to 8192, got " +
                  std::to_string(v));
}

std::array<int64_t, 5> MnasFpnConfig::depths() const {
  const double base[5] = {32, 16, 24, 40, 80};
  std::array<int64_t, 5> d{};
  for (int i = 0; i < 5; ++i) d[size_t(i)] = round_to_multiple_of_8(base[i] * alpha);
  return d;
}

}  // namespace uniplane::backbone
