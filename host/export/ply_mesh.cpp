#include "host/export/ply_mesh.h"

#include "engine/util/error.h"

namespace uniplane::host {

std::array<uint8_t, 3> encode_plane_color(int id) {
  if (id < 0 || id > kMaxPlanarReconId)
    throw Error("PLY plane colour: id " + std::to_string(id) + " is outside 0.." +
                std::to_string(kMaxPlanarReconId) + " ((id+1)*100 must fit in 24-bit RGB)");
  const uint32_t value = uint32_t(id + 1) * 100u;
  return {uint8_t(value >> 16), uint8_t((value >> 8) & 255u), uint8_t(value & 255u)};
}

std::optional<int> decode_plane_color(const std::array<uint8_t, 3>& rgb) {
  const uint32_t value = (uint32_t(rgb[0]) << 16) | (uint32_t(rgb[1]) << 8) | uint32_t(rgb[2]);
  if (value % 100u != 0u) return std::nullopt;
  return int(value / 100u) - 1;
}

std::vector<int> vertex_plane_ids(const PlyMesh& mesh, const std::string& path) {
  std::vector<int> ids;
  if (!mesh.labels.empty()) {
    ids.reserve(mesh.labels.size());
    for (int l : mesh.labels) ids.push_back(l < 0 ? -1 : l);
    return ids;
  }
  if (mesh.colors.empty()) return ids;
  ids.reserve(mesh.colors.size());
  for (size_t i = 0; i < mesh.colors.size(); ++i) {
    const auto id = decode_plane_color(mesh.colors[i]);
    if (!id) {
      const auto& c = mesh.colors[i];
      throw Error(path + ": vertex " + std::to_string(i) + " has colour (" + std::to_string(c[0]) + ", " +
                  std::to_string(c[1]) + ", " + std::to_string(c[2]) +
                  "), which is not a plane-id colour ((id+1)*100 as 24-bit RGB, black = no plane)");
    }
    ids.push_back(*id);
  }
  return ids;
}

}  // namespace uniplane::host
