// The planes refinement starts from: planes.json, and where its planes carry no polygon (planes.json from
// `uniplane gt` stores none), their boundaries from the planes_mesh.ply beside it (PlanarRecon's id
// colours): the convex hull of each plane's vertices projected onto it (UniPlane §3.4 assumes convex
// planes).
#pragma once

#include <string>

#include "host/export/ply_mesh.h"
#include "host/planes/plane_set.h"

namespace uniplane::host {

// Planes without polygons get the convex boundary of their labelled vertices; ids with no vertex keep none.
void add_boundaries_from_mesh(PlaneSet& set, const PlyMesh& mesh, const std::string& mesh_path);

// read_planes_json(path), then add_boundaries_from_mesh from DIR(path)/planes_mesh.ply when some plane has
// no polygon and that file exists. Throws Error naming the file on unreadable input.
PlaneSet read_refine_planes(const std::string& path);

}  // namespace uniplane::host
