#include "host/export/ply_writer.h"

#include <cmath>
#include <cstring>
#include <ostream>

#include "engine/util/error.h"
#include "host/planes/polygon_triangulation.h"
#include "host/util/atomic_file.h"

namespace uniplane::host {

namespace {

template <typename T>
void put(std::ostream& out, T v) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &v, sizeof(T));  // little-endian host (x86-64, ARM64)
  out.write(bytes, sizeof(T));
}

void check_mesh(const std::string& path, const PlyMesh& mesh) {
  if (!mesh.colors.empty() && mesh.colors.size() != mesh.vertices.size())
    throw Error(path + ": " + std::to_string(mesh.colors.size()) + " colours for " +
                std::to_string(mesh.vertices.size()) + " vertices");
  if (!mesh.labels.empty() && mesh.labels.size() != mesh.vertices.size())
    throw Error(path + ": " + std::to_string(mesh.labels.size()) + " labels for " +
                std::to_string(mesh.vertices.size()) + " vertices");
  for (size_t i = 0; i < mesh.vertices.size(); ++i)
    if (!mesh.vertices[i].allFinite()) throw Error(path + ": vertex " + std::to_string(i) + " is not finite");
  const long n = long(mesh.vertices.size());
  for (size_t f = 0; f < mesh.faces.size(); ++f)
    for (int k = 0; k < 3; ++k)
      if (mesh.faces[f][k] < 0 || mesh.faces[f][k] >= n)
        throw Error(path + ": face " + std::to_string(f) + " refers to a vertex out of range");
}

}  // namespace

void write_ply(const std::string& path, const PlyMesh& mesh, PlyFormat format) {
  check_mesh(path, mesh);
  const bool binary = format == PlyFormat::binary_little_endian;
  const bool colors = !mesh.colors.empty(), labels = !mesh.labels.empty();
  write_file_atomically(
      path,
      [&](std::ostream& out) {
        out << "ply\nformat " << (binary ? "binary_little_endian" : "ascii") << " 1.0\n"
            << "comment written by uniplane\n"
            << "element vertex " << mesh.vertices.size() << "\n"
            << "property float x\nproperty float y\nproperty float z\n";
        if (colors) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
        if (labels) out << "property int plane_id\n";
        out << "element face " << mesh.faces.size() << "\n"
            << "property list uchar int vertex_indices\nend_header\n";
        if (binary) {
          for (size_t i = 0; i < mesh.vertices.size(); ++i) {
            for (int k = 0; k < 3; ++k) put(out, float(mesh.vertices[i][k]));
            if (colors)
              for (int k = 0; k < 3; ++k) put(out, mesh.colors[i][k]);
            if (labels) put(out, int32_t(mesh.labels[i]));
          }
          for (const auto& f : mesh.faces) {
            put(out, uint8_t(3));
            for (int k = 0; k < 3; ++k) put(out, int32_t(f[k]));
          }
          return;
        }
        out.precision(9);  // round-trips a float
        for (size_t i = 0; i < mesh.vertices.size(); ++i) {
          out << float(mesh.vertices[i].x()) << ' ' << float(mesh.vertices[i].y()) << ' '
              << float(mesh.vertices[i].z());
          if (colors)
            out << ' ' << int(mesh.colors[i][0]) << ' ' << int(mesh.colors[i][1]) << ' '
                << int(mesh.colors[i][2]);
          if (labels) out << ' ' << mesh.labels[i];
          out << '\n';
        }
        for (const auto& f : mesh.faces) out << "3 " << f[0] << ' ' << f[1] << ' ' << f[2] << '\n';
      },
      binary);
}

PlyMesh planarrecon_mesh(const PlaneSet& set) {
  PlyMesh mesh;
  mesh.vertices.reserve(set.total_vertices());
  mesh.colors.reserve(set.total_vertices());
  mesh.faces.reserve(set.total_faces());
  for (const auto& p : set.planes) {
    const int base = int(mesh.vertices.size());
    const auto color = encode_plane_color(p.id);
    for (const auto& v : p.vertices) {
      mesh.vertices.push_back(v);
      mesh.colors.push_back(color);
    }
    for (const auto& f : p.faces) mesh.faces.emplace_back(f + Eigen::Vector3i::Constant(base));
  }
  return mesh;
}

void write_planarrecon_ply(const std::string& path, const PlaneSet& input, PlyFormat format) {
  PlaneSet set = input;
  for (auto& p : set.planes) {
    if (p.faces.empty() && p.polygons.empty())
      throw Error(path + ": plane " + std::to_string(p.id) + " has neither a mesh nor polygons");
    mesh_from_polygons(p);
  }
  validate_plane_set(set, path);
  write_ply(path, planarrecon_mesh(set), format);
}

}  // namespace uniplane::host
