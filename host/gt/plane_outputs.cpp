#include "host/gt/plane_outputs.h"

#include <Eigen/LU>

#include <filesystem>

#include "engine/util/error.h"
#include "host/export/glb_writer.h"
#include "host/export/planes_json.h"
#include "host/export/ply_writer.h"
#include "host/planes/plane_transform.h"

namespace uniplane::host {

PlaneSet plane_set_from_labels(const PlyMesh& mesh, const std::vector<int>& vertex_plane,
                               const std::vector<MeshPlane>& planes, const std::vector<int>& frames,
                               const PlaneTextureOptions& texture) {
  if (vertex_plane.size() != mesh.vertices.size())
    throw Error("plane set: " + std::to_string(vertex_plane.size()) + " labels for " +
                std::to_string(mesh.vertices.size()) + " vertices");
  std::vector<std::vector<Eigen::Vector3i>> faces(planes.size());
  for (const auto& f : mesh.faces) {
    const int l = vertex_plane[size_t(f[0])];
    if (l >= 0 && l < int(planes.size()) && vertex_plane[size_t(f[1])] == l &&
        vertex_plane[size_t(f[2])] == l)
      faces[size_t(l)].push_back(f);
  }
  const bool with_color = !mesh.colors.empty();
  if (with_color && mesh.colors.size() != mesh.vertices.size())
    throw Error("plane set: " + std::to_string(mesh.colors.size()) + " colours for " +
                std::to_string(mesh.vertices.size()) + " vertices");
  PlaneSet set;
  std::vector<int> local(mesh.vertices.size(), -1);
  for (size_t i = 0; i < planes.size(); ++i) {
    if (faces[i].empty()) continue;
    Plane p;
    p.id = int(set.planes.size());
    p.normal = planes[i].plane.normal;
    p.offset = planes[i].plane.offset;
    p.color = instance_color(p.id);
    p.frames = frames;
    std::vector<std::array<uint8_t, 3>> colors;  // the mesh's colours of p.vertices, when it has them
    for (const auto& f : faces[i]) {
      Eigen::Vector3i g;
      for (int k = 0; k < 3; ++k) {
        int& l = local[size_t(f[k])];
        if (l < 0) {
          const Eigen::Vector3d& x = mesh.vertices[size_t(f[k])];
          l = int(p.vertices.size());
          p.vertices.push_back(x - (p.normal.dot(x) + p.offset) * p.normal);
          if (with_color) colors.push_back(mesh.colors[size_t(f[k])]);
        }
        g[k] = l;
      }
      p.faces.push_back(g);
    }
    for (const auto& f : faces[i])
      for (int k = 0; k < 3; ++k) local[size_t(f[k])] = -1;
    if (with_color) {
      p.color = median_color(colors);
      p.texture = plane_texture(p, colors, texture);
    }
    set.planes.push_back(std::move(p));
  }
  return set;
}

PlaneOutputFiles write_plane_outputs(const std::string& dir, const PlaneSet& set, const PlyMesh& mesh,
                                     const std::string& mesh_name) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir))
    throw Error(dir + ": cannot create the output directory (" + ec.message() + ")");
  PlaneOutputFiles files;
  files.planes_json = (fs::path(dir) / "planes.json").string();
  files.planes_mesh = (fs::path(dir) / "planes_mesh.ply").string();
  files.planes_glb = (fs::path(dir) / "planes.glb").string();
  write_planes_json(files.planes_json, set);
  write_planarrecon_ply(files.planes_mesh, set);
  write_glb(files.planes_glb, set);
  if (!mesh.faces.empty()) {
    files.mesh = (fs::path(dir) / mesh_name).string();
    write_ply(files.mesh, mesh);
  }
  return files;
}

PlaneOutputFiles write_plane_outputs_in_input_world(const std::string& dir, const PlaneSet& aligned_set,
                                                    const PlyMesh& aligned_mesh,
                                                    const WorldAlignment& alignment,
                                                    const std::string& mesh_name) {
  const Eigen::Matrix4d input_from_world = alignment.world_from_input.inverse();
  return write_plane_outputs(dir, transform_plane_set(aligned_set, input_from_world),
                             transform_mesh(aligned_mesh, input_from_world), mesh_name);
}

}  // namespace uniplane::host
