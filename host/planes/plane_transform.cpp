#include "host/planes/plane_transform.h"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <cmath>
#include <string>

#include "engine/util/error.h"

namespace uniplane::host {

namespace {

void check_rigid(const Eigen::Matrix4d& m, const char* what) {
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  const bool rigid = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6 &&
                     std::abs(R.determinant() - 1) < 1e-6 &&
                     (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() < 1e-12;
  if (!rigid) throw Error(std::string(what) + ": the transform is not a rotation plus a translation");
}

}  // namespace

PlaneSet transform_plane_set(const PlaneSet& set, const Eigen::Matrix4d& to_from) {
  check_rigid(to_from, "transform_plane_set");
  const Eigen::Matrix3d R = to_from.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = to_from.topRightCorner<3, 1>();
  PlaneSet out = set;
  for (Plane& p : out.planes) {
    p.normal = (R * p.normal).normalized();
    p.offset -= p.normal.dot(t);
    for (Eigen::Vector3d& v : p.vertices) v = R * v + t;
    for (auto& loop : p.polygons)
      for (Eigen::Vector3d& v : loop) v = R * v + t;
  }
  return out;
}

PlyMesh transform_mesh(const PlyMesh& mesh, const Eigen::Matrix4d& to_from) {
  check_rigid(to_from, "transform_mesh");
  PlyMesh out = mesh;
  for (Eigen::Vector3d& v : out.vertices) v = (to_from * v.homogeneous()).head<3>();
  return out;
}

}  // namespace uniplane::host
