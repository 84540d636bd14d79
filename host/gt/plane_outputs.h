// From a labelled mesh to the files every plane producer writes (`uniplane gt`, `uniplane baseline`):
// the plane set (each plane's faces, vertices projected onto its plane, and from a coloured mesh its
// median colour and texture) and, in one output directory, planes.json, planes.glb, planes_mesh.ply
// (PlanarRecon's id colours) and the unsegmented mesh (with its vertex colours), each atomically.
#pragma once

#include <string>
#include <vector>

#include "host/export/ply_mesh.h"
#include "host/gt/plane_segmentation.h"
#include "host/io/scene.h"
#include "host/planes/plane_set.h"
#include "host/planes/plane_texture.h"

namespace uniplane::host {

// Plane i gets id i, the faces whose three vertices carry label i, and those faces' vertices moved
// onto its plane. Planes left without a face are dropped (ids stay dense: the survivors are renumbered
// in order). `frames` is stored as every plane's frame list. When the mesh has vertex colours, each
// plane's colour is its vertices' median colour and it gets a texture (host/planes/plane_texture.h);
// otherwise its colour is instance_color(id).
PlaneSet plane_set_from_labels(const PlyMesh& mesh, const std::vector<int>& vertex_plane,
                               const std::vector<MeshPlane>& planes, const std::vector<int>& frames = {},
                               const PlaneTextureOptions& texture = {});

struct PlaneOutputFiles {
  std::string planes_json, planes_mesh, planes_glb, mesh;
};

// Creates `dir` if needed; writes DIR/planes.json, DIR/planes.glb, DIR/planes_mesh.ply and (when `mesh` has
// faces) DIR/<mesh_name>. Throws Error naming the file that could not be written.
PlaneOutputFiles write_plane_outputs(const std::string& dir, const PlaneSet& set, const PlyMesh& mesh,
                                     const std::string& mesh_name = "tsdf_mesh.ply");
// The same for a plane set and mesh built in the reader's z-up world: both are written in the user's own
// world frame (DESIGN.md §3), moved there by the inverse of alignment.world_from_input.
PlaneOutputFiles write_plane_outputs_in_input_world(const std::string& dir, const PlaneSet& aligned_set,
                                                    const PlyMesh& aligned_mesh,
                                                    const WorldAlignment& alignment,
                                                    const std::string& mesh_name = "tsdf_mesh.ply");

}  // namespace uniplane::host
