#include "host/gt/marching_cubes.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "engine/util/error.h"
#include "host/gt/marching_cubes_table.h"

namespace uniplane::host {

namespace {

std::array<uint8_t, 3> unpack(uint32_t c) {
  return {uint8_t(c & 255u), uint8_t((c >> 8) & 255u), uint8_t((c >> 16) & 255u)};
}

}  // namespace

PlyMesh marching_cubes(const ops::TsdfHostVolume& volume, const MarchingCubesOptions& options) {
  const auto& g = volume.grid;
  const int64_t nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
  const size_t n = size_t(g.voxel_count());
  if (volume.tsdf.size() != n || volume.weight.size() != n)
    throw Error("marching cubes: the volume holds " + std::to_string(volume.tsdf.size()) + " tsdf and " +
                std::to_string(volume.weight.size()) + " weight values for " + std::to_string(n) + " voxels");
  const bool with_color = !volume.color.empty();
  if (with_color && volume.color.size() != n)
    throw Error("marching cubes: the volume's colour array does not match its voxel count");
  const MarchingCubesTable& table = marching_cubes_table();
  PlyMesh mesh;
  // Welding: one vertex per crossed voxel-to-voxel segment, keyed by (lower voxel, axis).
  std::unordered_map<int64_t, int> vertex_of;
  auto vertex = [&](int64_t v0, int axis) -> int {
    const int64_t step = axis == 0 ? 1 : axis == 1 ? nx : nx * ny;
    const int64_t v1 = v0 + step;
    const double a = volume.tsdf[size_t(v0)], b = volume.tsdf[size_t(v1)];
    const double t = a / (a - b);  // a and b have opposite signs (or a == 0)
    // A crossing exactly at a voxel is that voxel's vertex, shared by all its segments (negative keys).
    const int64_t key = t <= 0 ? -1 - v0 : t >= 1 ? -1 - v1 : v0 * 3 + axis;
    const auto it = vertex_of.find(key);
    if (it != vertex_of.end()) return it->second;
    const int64_t i = v0 % nx, j = (v0 / nx) % ny, k = v0 / (nx * ny);
    Eigen::Vector3d p{double(i), double(j), double(k)};
    p[axis] += std::clamp(t, 0.0, 1.0);
    mesh.vertices.push_back(Eigen::Vector3d(g.origin[0], g.origin[1], g.origin[2]) + g.voxel_size * p);
    if (with_color) {
      const auto c0 = unpack(volume.color[size_t(v0)]), c1 = unpack(volume.color[size_t(v1)]);
      std::array<uint8_t, 3> c{};
      for (int ch = 0; ch < 3; ++ch)
        c[size_t(ch)] = uint8_t(std::lround((1 - t) * c0[size_t(ch)] + t * c1[size_t(ch)]));
      mesh.colors.push_back(c);
    }
    const int index = int(mesh.vertices.size()) - 1;
    vertex_of.emplace(key, index);
    return index;
  };
  std::array<int64_t, 8> corner_offset{};
  for (int c = 0; c < 8; ++c)
    corner_offset[size_t(c)] = (c & 1) + ((c >> 1) & 1) * nx + ((c >> 2) & 1) * nx * ny;
  for (int64_t k = 0; k + 1 < nz; ++k)
    for (int64_t j = 0; j + 1 < ny; ++j)
      for (int64_t i = 0; i + 1 < nx; ++i) {
        const int64_t base = (k * ny + j) * nx + i;
        int cs = 0;
        bool valid = true;
        for (int c = 0; c < 8 && valid; ++c) {
          const size_t v = size_t(base + corner_offset[size_t(c)]);
          const float t = volume.tsdf[v];
          valid = volume.weight[v] > options.min_weight && std::isfinite(t) &&
                  (!options.require_band || std::abs(t) < 1.0f);
          if (t < 0) cs |= 1 << c;
        }
        if (!valid || cs == 0 || cs == 255) continue;
        const auto& tris = table.triangles[size_t(cs)];
        for (size_t q = 0; q < tris.size(); q += 3) {
          Eigen::Vector3i f;
          for (int r = 0; r < 3; ++r) {
            const int e = tris[q + size_t(r)];
            f[r] = vertex(base + corner_offset[size_t(table.edge_corner[size_t(e)][0])],
                          table.edge_axis[size_t(e)]);
          }
          // Two crossings may coincide when a corner is exactly 0: drop the degenerate triangle.
          if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) continue;
          mesh.faces.push_back(f);
        }
      }
  return mesh;
}

}  // namespace uniplane::host
