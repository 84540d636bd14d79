// Turns plane polygons (boundary loops in world coordinates) into triangle meshes for export and
// evaluation: each loop is expressed in a 2-D basis of its plane and ear-clipped.
#pragma once

#include <Eigen/Core>

#include <utility>
#include <vector>

#include "host/planes/plane_set.h"

namespace uniplane::host {

// Orthonormal (u, v) spanning the plane with u × v = n, chosen deterministically from n.
std::pair<Eigen::Vector3d, Eigen::Vector3d> plane_basis(const Eigen::Vector3d& normal);

// Whether x lies inside the closed loop (even-odd crossings; either winding).
bool inside_polygon(const std::vector<Eigen::Vector2d>& loop, const Eigen::Vector2d& x);

// Ear clipping of one simple polygon (no holes, either winding). Returns triangles as indices into
// `loop`, counter-clockwise in the (x, y) frame of the points. Throws Error for fewer than 3 points,
// zero area, or a self-intersecting loop that leaves no ear.
std::vector<Eigen::Vector3i> triangulate_polygon(const std::vector<Eigen::Vector2d>& loop);

// For a plane with polygons and no faces: sets vertices and faces from its polygons (vertices projected
// onto the plane, faces counter-clockwise seen from the side n points to). Planes that already have a
// mesh are left alone. Throws Error naming the plane id if a polygon cannot be triangulated.
void mesh_from_polygons(Plane& plane);
void mesh_from_polygons(PlaneSet& set);

}  // namespace uniplane::host
