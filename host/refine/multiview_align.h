// The planes' geometry aligned to the video by multi-view photo-consistency (UniPlane §3.4 uses view
// consistency to remove the rendering loss's null space): each training view's pixels are warped
// through their front plane (the rasterizer's front ids) into partner views, and per plane a damped
// Gauss-Newton step on the robust warp residual (host/refine/multiview_consistency.h) turns the plane
// about its pivot and moves it along its normal. Why Gauss-Newton and not Adam on this term: the three
// unknowns per plane differ in scale by the plane's extent (a tilt moves its far edge metres from the
// pivot), which the normal equations account for and a per-coordinate step size does not; it converges
// in tens of iterations where Adam at a safe step took hundreds and stalled.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <iosfwd>
#include <vector>

#include "host/planes/plane_set.h"
#include "host/refine/multiview_consistency.h"
#include "host/refine/plane_params.h"
#include "host/refine/refine_views.h"

namespace uniplane::host {

struct MultiViewAlignOptions {
  int partners = 2;           // partner views per training view (most overlap x baseline)
  double max_baseline = 1.5;  // metres; past it perspective and occlusion cost more than parallax gives
  int iterations = 0;         // Gauss-Newton iterations before the photometric fit; 0: none
  double damping = 1e-2;      // Levenberg-Marquardt λ, relative to the system's diagonal
  double max_turn_deg = 2.0;  // largest tilt per iteration
  double max_shift = 0.03;    // largest move along the normal per iteration (m)
  // The largest tilt of the whole correction (three times the prior): past it the frames are
  // explaining something the plane model cannot hold, not the plane.
  double max_total_turn_deg = 15.0;
  // The squared RGB residual a pixel lost by a step is charged at (a gross mismatch).
  double lost_pixel_residual = 1e-3;
  // The prior on each plane's correction (Gaussian, σ): the detector's accuracy. Planes the frames say
  // little about (seen at grazing angles, untextured) stay near where they started.
  double prior_turn_deg = 5.0;
  double prior_shift = 0.05;     // m
  double correlated_pixels = 9;  // pixels per independent residual (the blur's footprint)
  double min_noise = 1e-4;       // floor of the residual variance per channel (8-bit, resampled frames)
  float tau = 0.02f;             // the rasterizer's boundary softness for the front ids
};

// A plane's own extent, beside the rasterizer's convex radial boundary: its polygons (a union of loops)
// in 2D coordinates along (u, v) about origin, taken at the start. A wall's loops leave out its window
// and door openings, whose recessed pixels the convex boundary covers and which pull the plane toward
// the recess.
struct PlaneFootprint {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero(), u = Eigen::Vector3d::UnitX(),
                  v = Eigen::Vector3d::UnitY();
  std::vector<std::vector<Eigen::Vector2d>> loops;  // none: no mask
};

// For each plane of p, the polygons of the plane of `set` with its id (in p's in-plane frame: centre,
// axis, n x axis).
std::vector<PlaneFootprint> plane_footprints(const PlaneSet& set, const PlaneParams& p);

// The front plane index of every pixel of views `which` (V, H, W; -1: none), rendered with p.
std::vector<int32_t> front_ids(vk::Context& ctx, const RefineViews& views, const std::vector<int>& which,
                               const PlaneParams& p, float tau);

// For each of `train` (indices into views.frames), its o.partners partner views among `train`: those
// that see the most of its planes' pixels times their baseline (capped at o.max_baseline). A video
// circling a room gives neighbours in time that barely move and views half a loop away that see other
// walls; both say nothing about depth.
// With footprints (one per plane of p), pixels whose hit lies outside their plane's loops count as none.
std::vector<std::vector<int>> choose_partners(vk::Context& ctx, const RefineViews& views,
                                              const std::vector<int>& train, const PlaneParams& p,
                                              const MultiViewConsistency& mv, const MultiViewAlignOptions& o,
                                              const std::vector<PlaneFootprint>* footprints = nullptr);

struct MultiViewAlignResult {
  std::vector<double> loss;  // the robust loss per iteration (before its step)
  int iterations = 0;
};

// o.iterations Levenberg-Marquardt steps on p's normals and offsets (pivots: p's centres at the start),
// re-rendering the front ids every iteration; a plane's step is kept only where it lowers that plane's
// robust loss plus prior, and planes with too little evidence stay. Progress lines go to `progress`.
MultiViewAlignResult align_planes_multiview(vk::Context& ctx, const RefineViews& views,
                                            const std::vector<int>& train,
                                            const std::vector<std::vector<int>>& partners,
                                            const MultiViewConsistency& mv, const MultiViewAlignOptions& o,
                                            PlaneParams& p, std::ostream& progress,
                                            const std::vector<PlaneFootprint>* footprints = nullptr);

}  // namespace uniplane::host
