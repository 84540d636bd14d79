// Settings of the 2D backbone (host/backbone/mnasnet_fpn.h), one JSON object; every field optional:
//   "alpha":  width multiplier of MNASNet (torchvision's mnasnet<alpha>); 1.0 is PlanarRecon's
//             "fpn-mnas-1" (so ImageNet/PlanarRecon weights load only at 1.0). Default 1.0.
//   "bn_momentum": the batch norms' running-statistics momentum in [0, 1] (torch's rule: new = (1 - m)
//             old + m batch). Default 0.1, torch's default; torchvision's MNASNet uses 1 - 0.9997.
//   "height", "width": the input image size in pixels, each a positive multiple of 16 (the FPN upsamples
//             the 1/16 map twice and adds it to the 1/8 and 1/4 maps, so the sizes must halve exactly).
// Presets: "paper" = 1.0 at 640 x 480 (PlanarRecon's input); "small" = 1.0 at 320 x 240, the CPU default:
// a quarter of the paper's pixels and FLOPs, the same weights (see `uniplane bench backbone`).
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace uniplane::backbone {

struct MnasFpnConfig {
  double alpha = 1.0;
  int64_t height = 240;
  int64_t width = 320;
  double bn_momentum = 0.1;

  static MnasFpnConfig paper() { return {1.0, 480, 640}; }
  static MnasFpnConfig small() { return {1.0, 240, 320}; }
  // "paper" or "small"; throws naming the choices otherwise.
  static MnasFpnConfig preset(const std::string& name);

  // Throws Error naming `source` and the field for unknown fields, wrong types or values out of range.
  static MnasFpnConfig from_json(const nlohmann::json& j, const std::string& source);
  nlohmann::json to_json() const;
  void validate(const std::string& source) const;

  // torchvision's _get_depths(alpha): [32, 16, 24, 40, 80, 96, 192, 320] * alpha rounded to multiples of 8
  // (never below 90 % of the exact value). Only the first five are used (layers 0-10).
  std::array<int64_t, 5> depths() const;
};

}  // namespace uniplane::backbone
