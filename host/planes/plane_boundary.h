// A plane's boundary from points on or near it (its voxels), as one loop in world coordinates that
// host/planes/polygon_triangulation and the exporters take: the 2-D convex hull of the points projected
// onto the plane (UniPlane §3.4 assumes convex planes; PlanarRecon's Delaunay fills the hull too), or a
// concave outline of the projected voxels' footprint for planes that are not convex (L-shaped floors).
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

// The outer outline of the union of cell_m squares centred on the projected points (a raster in the
// plane's basis, closed by one cell to bridge sampling gaps, its largest 4-connected piece with holes
// filled and diagonal pinches filled so the loop is simple), counter-clockwise seen from n, collinear
// corners dropped. Empty when no point is given or cell_m is not > 0.
std::vector<Eigen::Vector3d> outline_boundary(const Eigen::Vector3d& normal, double offset,
                                              const std::vector<Eigen::Vector3d>& points, double cell_m);

}  // namespace uniplane::host
