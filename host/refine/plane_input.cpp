#include "host/refine/plane_input.h"

#include <filesystem>
#include <map>
#include <vector>

#include "host/export/planes_json.h"
#include "host/export/ply_reader.h"
#include "host/planes/plane_boundary.h"

namespace uniplane::host {

void add_boundaries_from_mesh(PlaneSet& set, const PlyMesh& mesh, const std::string& mesh_path) {
  const std::vector<int> ids = vertex_plane_ids(mesh, mesh_path);
  std::map<int, std::vector<Eigen::Vector3d>> points;
  for (size_t v = 0; v < ids.size(); ++v)
    if (ids[v] >= 0) points[ids[v]].push_back(mesh.vertices[v]);
  for (Plane& p : set.planes) {
    if (!p.polygons.empty()) continue;
    const auto it = points.find(p.id);
    if (it == points.end()) continue;
    auto loop = convex_boundary(p.normal, p.offset, it->second);
    if (loop.size() >= 3) p.polygons = {std::move(loop)};
  }
}

PlaneSet read_refine_planes(const std::string& path) {
  PlaneSet set = read_planes_json(path);
  bool missing = false;
  for (const Plane& p : set.planes) missing |= p.polygons.empty();
  const std::string mesh_path = (std::filesystem::path(path).parent_path() / "planes_mesh.ply").string();
  if (missing && std::filesystem::exists(mesh_path))
    add_boundaries_from_mesh(set, read_ply(mesh_path), mesh_path);
  return set;
}

}  // namespace uniplane::host
