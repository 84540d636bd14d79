// Additive statistics of a plane fit, shared by the per-fragment plane extraction
// (host/planes/planes_from_masks.h) and the global plane map (host/tracking/plane_map.h).
//
// The fit minimises, over unit n and d (n·x + d = 0),
//   E(n, d) = Σ_m u_m (n·q_m + d)²  +  Σ_m λ_m v_m (1 − (n·a_m)²)
// where q_m are surface points (m) with weights u_m, a_m unit normal observations with weights v_m
// (1 − (n·a)² = sin² of the angle between n and ±a, so a's sign does not matter) and λ_m (m²) converts
// a squared angle into a squared distance. d = −n·q̄ (q̄ the u-weighted mean) and n is the eigenvector
// of the smallest eigenvalue of  C + N,  C = Σ u (q − q̄)(q − q̄)ᵀ,  N = Σ λ v (I − a aᵀ).
// Everything is kept as sums (Σu, Σu q, Σu q qᵀ, N), so merging two fits is an addition and the merged
// fit is exactly the fit of the union of their observations.
#pragma once

#include <Eigen/Core>

namespace uniplane::host {

struct PlaneFitStats {
  double point_weight = 0;                                // Σ u
  Eigen::Vector3d point_sum = Eigen::Vector3d::Zero();    // Σ u q
  Eigen::Matrix3d point_outer = Eigen::Matrix3d::Zero();  // Σ u q qᵀ
  Eigen::Matrix3d normal_term = Eigen::Matrix3d::Zero();  // Σ λ v (I − a aᵀ)
  double normal_weight = 0;                               // Σ v (bookkeeping only)

  void add_point(const Eigen::Vector3d& q, double u);
  // `a` is normalised here; a zero or non-finite a is ignored.
  void add_normal(const Eigen::Vector3d& a, double v, double lambda_m2);
  void merge(const PlaneFitStats& other);
  bool empty() const { return point_weight <= 0; }
  Eigen::Vector3d mean_point() const;  // q̄ (zero when empty)
  Eigen::Matrix3d system() const;      // C + N (symmetric)
};

struct FittedPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0;
};

// The minimiser of E. `orientation` picks the sign: the result has n·orientation >= 0.
// Throws uniplane::Error naming `what` when there is no point weight or the result is not finite.
FittedPlane fit_plane(const PlaneFitStats& stats, const Eigen::Vector3d& orientation, const char* what);

}  // namespace uniplane::host
