#include "host/planes/plane_fit.h"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <string>

#include "engine/util/error.h"

namespace uniplane::host {

void PlaneFitStats::add_point(const Eigen::Vector3d& q, double u) {
  if (!(u > 0)) return;
  point_weight += u;
  point_sum += u * q;
  point_outer += u * q * q.transpose();
}

void PlaneFitStats::add_normal(const Eigen::Vector3d& a, double v, double lambda_m2) {
  const double len = a.norm();
  if (!(v > 0) || !(lambda_m2 > 0) || !(len > 0) || !std::isfinite(len)) return;
  const Eigen::Vector3d u = a / len;
  normal_term += lambda_m2 * v * (Eigen::Matrix3d::Identity() - u * u.transpose());
  normal_weight += v;
}

void PlaneFitStats::merge(const PlaneFitStats& o) {
  point_weight += o.point_weight;
  point_sum += o.point_sum;
  point_outer += o.point_outer;
  normal_term += o.normal_term;
  normal_weight += o.normal_weight;
}

Eigen::Vector3d PlaneFitStats::mean_point() const {
  return point_weight > 0 ? Eigen::Vector3d(point_sum / point_weight) : Eigen::Vector3d::Zero();
}

Eigen::Matrix3d PlaneFitStats::system() const {
  Eigen::Matrix3d c = normal_term;
  if (point_weight > 0) c += point_outer - point_sum * point_sum.transpose() / point_weight;
  return 0.5 * (c + c.transpose());
}

FittedPlane fit_plane(const PlaneFitStats& stats, const Eigen::Vector3d& orientation, const char* what) {
  if (stats.empty())
    throw Error(std::string("fit_plane (") + what + "): no point with positive weight to fit a plane to");
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(stats.system());
  FittedPlane p;
  p.normal = eig.eigenvectors().col(0).normalized();  // eigenvalues ascending
  if (p.normal.dot(orientation) < 0) p.normal = -p.normal;
  p.offset = -p.normal.dot(stats.mean_point());
  if (!p.normal.allFinite() || !std::isfinite(p.offset))
    throw Error(std::string("fit_plane (") + what + "): the fit is not finite (non-finite statistics)");
  return p;
}

}  // namespace uniplane::host
