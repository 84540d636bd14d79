// A plane's boundary from points on or near it (its voxels): the points projected onto the plane and the
// 2-D convex hull of the projections, as one loop in world coordinates that host/planes/polygon_triangulation
// and the exporters take.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace uniplane::host {

// The convex hull of the points projected onto n·x + d = 0 (n unit), counter-clockwise seen from the side
// n points to, collinear points dropped. Empty when the projections span no area (fewer than three
// points, or all on one line within `min_area_m2`).
std::vector<Eigen::Vector3d> convex_boundary(const Eigen::Vector3d& normal, double offset,
                                             const std::vector<Eigen::Vector3d>& points,
                                             double min_area_m2 = 1e-10);

}  // namespace uniplane::host
