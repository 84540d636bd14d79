// A plane set (or a mesh) moved rigidly into another frame: every vertex and polygon point x becomes R x + t,
// normals R n, offsets d − (R n)·t, so n·x + d = 0 still holds. Textures and UVs ride along unchanged.
// Exports use it to write planes found in the engine's z-up world in the user's own frame, and back.
#pragma once

#include <Eigen/Core>

#include "host/export/ply_mesh.h"
#include "host/planes/plane_set.h"

namespace uniplane::host {

// `to_from` must be rigid (a rotation and a translation; checked to 1e-6); throws Error otherwise.
PlaneSet transform_plane_set(const PlaneSet& set, const Eigen::Matrix4d& to_from);
// The same for a mesh's vertices (colours, labels and faces unchanged).
PlyMesh transform_mesh(const PlyMesh& mesh, const Eigen::Matrix4d& to_from);

}  // namespace uniplane::host
