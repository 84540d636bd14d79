// Double-precision reference for the plane model's fields (host/refine/plane_mlp.h): Fourier features of
// the rasterizer's sample positions, the shared tanh trunks, the skip inputs and the per-plane heads.
#pragma once

#include <cstdint>
#include <vector>

#include "tests/reference/linear.h"

namespace uniplane::ref {

struct PlaneMlpRef {
  int64_t planes = 0, bins = 0, tex_angles = 0, tex_rings = 0;
  int64_t boundary_freqs = 0, colour_freqs = 0, radius_freqs = 0, basis = 0;
  std::vector<MlpLayer> boundary_trunk, colour_trunk;
  std::vector<double> boundary_head, colour_head;  // (P, basis + 2F + 1), (P, basis + 3 (2F_c + F_r + 1))
};

struct PlaneMlpFields {
  std::vector<double> radii;    // (P, K)
  std::vector<double> colours;  // (P, T, R, 3)
};

PlaneMlpFields plane_mlp(const PlaneMlpRef& m);

}  // namespace uniplane::ref
