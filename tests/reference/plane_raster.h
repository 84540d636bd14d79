// Double-precision reference of ops::plane_raster (engine/ops/plane_raster.h): the same pixel rays, hit
// rule (parallel cosine and near), depth order with ties by plane index, polar frame, interpolated radial
// boundary, polar colour texture (bilinear in (θ, r), periodic in θ, clamped beyond the texture radius),
// coverage floor and front-to-back compositing (without the op's culling, which only skips hits whose α is
// exactly 0).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace uniplane::ref {

// The op's coverage floor: α = max(σ - floor, 0) / (1 - floor).
constexpr double kRasterAlphaFloor = 1e-6;

struct RasterScene {
  int64_t views = 1, height = 1, width = 1, planes = 1, bins = 1;
  std::vector<double> intrinsics;  // (V, 4)
  std::vector<double> poses;       // (V, 4, 4) camera-to-world, row-major
  int64_t tex_t = 1, tex_r = 1;    // colours (P, T, R, 3)
  std::vector<double> normals, offsets, centres, axes, radii, colours;
  std::vector<double> texture_radius;  // (P), read when tex_r > 1
  double tau = 0.02, near = 1e-3, parallel_eps = 1e-4;
  double depth_softness = 0;  // γ > 0: the soft depth order T_i = Π_{j≠i} (1 - α_j σ((t_i - t_j) / γ))
  std::array<double, 3> background{0, 0, 0};
};

struct RasterImage {
  std::vector<double> colour;  // (V, H, W, 3)
  std::vector<double> depth;   // (V, H, W): front hit (α > 0.5) depth, 0 where none
  std::vector<int> front_id;   // (V, H, W): its plane, -1 where none
  // (V, H, W): 1 where a float evaluation may disagree about the front hit: some hit has |α - 0.5| below
  // the given margin before the front hit, or two consecutive hits lie within a relative depth margin.
  std::vector<uint8_t> ambiguous;
  std::vector<int> covering;      // (V, H, W): hits with α > 0.5 (2 or more: an occlusion)
  std::vector<double> front_cos;  // (V, H, W): |cos(ray, normal)| of the front hit, 1 where none
};

RasterImage plane_raster(const RasterScene& s, double alpha_margin = 1e-3, double depth_margin = 2e-5);

}  // namespace uniplane::ref
