// Differentiable rasterization of bounded planes into posed pinhole views (UniPlane's refinement
// renderer), forward and a deterministic backward to every plane parameter.
//
// Cameras: intrinsics (V, 4) f32 = fx, fy, cx, cy; cam_to_world (V, 4, 4) f32 row-major [R | t; 0 0 0 1],
// OpenCV axes (x right, y down, z forward). Pixel (x, y) of an H x W view has its centre on the integer
// coordinates (x, y); its ray starts at t and runs along R · ((x - cx) / fx, (y - cy) / fy, 1), so the ray
// parameter of a hit is the camera z-depth.
//
// Planes (P of them, 1 <= P <= kMaxRasterPlanes), all f32:
//   normals (P, 3) n, offsets (P) d: the plane n·x + d = 0, n used as given (callers keep it unit; the
//     gradient is the one of the raw vector, chain through a normalisation yourself);
//   centres (P, 3) c: the origin of the in-plane polar frame, a free parameter (the paper's plane centre;
//     it need not lie on the plane, only its projection matters for r and θ);
//   axes (P, 3) u: the primary in-plane axis, v = n × u; (a, b) = ((x - c)·u, (x - c)·v),
//     r = |(a, b)|, θ = atan2(b, a) in [0, 2π);
//   radii (P, K) f32, 1 <= K <= kMaxRasterBins: the boundary f_b as a radial function sampled at
//     θ_k = 2πk / K, linearly interpolated in θ (periodic). Why samples, not the paper's MLP: the op stays
//     exact and cheap, and an MLP f_b (or any other boundary model) is fitted on top by the caller through
//     dL/dradii, evaluated at the fixed angles θ_k;
//   colours (P, 3) or (P, T, R, 3): the colour function f_c(θ, r) as a per-plane polar texture, bilinear in
//     (θ, r): texel (t, j) at θ_t = 2πt / T (periodic in θ) and r_j = j · texture_radius[i] / (R - 1), r
//     beyond texture_radius clamped to the last ring (no gradient to r there); (P, 3) is T = R = 1, one
//     colour per plane. Why a texture and not the paper's MLP: the bilinear colour and its derivatives to θ,
//     r and the texels are exact and cheap in the shader, and a texture bakes straight into the export; an
//     MLP f_c is fitted on top by the caller through dL/dcolours at the texel positions, as f_b through
//     dradii. T, R >= 1, T·R <= kMaxRasterTexels (pass 2 keeps a plane's texel sums in private memory);
//   texture_radius (P) f32 > 0: the radial extent of each plane's texture, required when R > 1 (a constant:
//     no gradient; a plane whose extent is <= 0 shows its last ring only).
// Per pixel: every plane whose |cos(ray, normal)| exceeds parallel_eps (default 1e-4) and whose hit lies
// beyond near (default 1e-3) is a hit; hits are sorted by depth (ties by plane index) and composited front to
// back:
//   σ_i = σ((f_b(θ_i) - r_i) / τ),  α_i = max(σ_i - 1e-6, 0) / (1 - 1e-6)  (a coverage floor: continuous,
//   and exactly 0 beyond max_k radii + 13.8·τ, so such hits are culled before the angle, the boundary and
//   the sort; the per-pixel work scales with the planes that can cover the pixel),
//   T_i = Π_{j<i} (1 - α_j),  colour = Σ_i T_i α_i c_i(θ_i, r_i) + T_N · background.
// With options.depth_softness γ > 0 the depth order is soft: T_i = Π_{j≠i} (1 - α_j σ((t_i - t_j) / γ)),
// colour = Σ_i T_i α_i c_i + Π_j (1 - α_j) · background, which tends to the hard order as γ → 0 and is
// continuous where two planes cross (t_i = t_j), so the crossing line's place in the image carries a
// gradient to both planes' n and d (the hard order gives it none); its per-pixel cost is cubic in the
// covering hits (the backward's products leave one factor out without dividing by it, which may be 0).
// Outputs: colour (V, H, W, 3) f32; depth (V, H, W) f32 = the camera depth of the first hit with α > 0.5
// (0 where none); front_id (V, H, W) i32 = that hit's plane index (-1 where none). Depth and id are not
// differentiable (piecewise constant); both are optional.
//
// Backward (colour only): dL/d normals, offsets, centres, axes, radii, colours. The depth order of the hits
// is piecewise constant and gets no gradient (the compositing makes coverage continuous; only the swap of
// two planes' order at their intersection line is a discontinuity; the soft order removes it and adds the
// order's own gradient to each hit's depth). Within 1e-6 of a centre the angle
// carries no gradient. The texture's colour gradient flows to θ and r (so to the geometry) and to the four
// texels of each hit. Deterministic, no float atomics: pass 1 writes one record (20 floats) per
// pixel and covering hit, and a (pixel, plane) slot table, for a chunk of pixels sized to
// options.record_budget_bytes (room for P records per pixel); pass 2 sums each plane's records over a
// block of 1024 pixels in pixel order; pass 3 sums the blocks per parameter in block order. Chunks hold
// whole blocks, so the result does not depend on the budget.
// Scratch: the block partials hold 4 · (V·H·W / 1024) · P · (10 + K + 3·T·R) bytes.
// Limits: P <= kMaxRasterPlanes (the per-pixel insertion sort stays within llvmpipe's loop cap); the
// backward's block count V·H·W / 1024 within the loop cap (about 67M pixels on llvmpipe).
#pragma once

#include <array>
#include <cstdint>

#include "engine/ops/grad_out.h"
#include "engine/tensor.h"

namespace uniplane::ops {

constexpr int64_t kMaxRasterPlanes = 256;
constexpr int64_t kMaxRasterBins = 256;
constexpr int64_t kMaxRasterTexels = 1024;

struct RasterCameras {
  Tensor intrinsics;    // (V, 4)
  Tensor cam_to_world;  // (V, 4, 4)
  int64_t height = 0, width = 0;
};

struct RasterPlanes {
  Tensor normals, offsets, centres, axes, radii,
      colours;            // (P, 3), (P), (P, 3), (P, 3), (P, K), (P, [T, R,] 3)
  Tensor texture_radius;  // (P), required when R > 1
};

struct PlaneRasterOptions {
  float tau = 0.02f;           // boundary softness, in scene units (metres)
  float near = 1e-3f;          // hits at ray parameter <= near are ignored
  float parallel_eps = 1e-4f;  // rays with |cos(ray, normal)| <= this miss the plane
  std::array<float, 3> background{0.0f, 0.0f, 0.0f};
  float depth_softness = 0.0f;  // γ (scene units): 0 the hard depth order, > 0 the soft one (above)
  uint64_t record_budget_bytes = uint64_t(64) << 20;  // backward pass-1 scratch per chunk
};

struct RasterOutputs {
  Tensor colour;    // (V, H, W, 3), required
  Tensor depth;     // (V, H, W) f32, optional
  Tensor front_id;  // (V, H, W) i32, optional
};

void plane_raster(vk::Recorder& rec, const RasterCameras& cameras, const RasterPlanes& planes,
                  const RasterOutputs& out, const PlaneRasterOptions& options = {});

struct PlaneRasterGrads {
  GradOut dnormals, doffsets, dcentres, daxes, dradii, dcolours;  // undefined tensors are not computed
};

// grad_colour (V, H, W, 3) is dL/dcolour; every defined gradient is overwritten or accumulated.
void plane_raster_backward(vk::Recorder& rec, const RasterCameras& cameras, const RasterPlanes& planes,
                           const Tensor& grad_colour, const PlaneRasterGrads& grads,
                           const PlaneRasterOptions& options = {});

}  // namespace uniplane::ops
