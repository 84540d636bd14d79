#include "tests/reference/point_voxel.h"

#include <map>

namespace uniplane::ref {

namespace {

// Inside the level grid of `stride`: 0 <= c < stride · ceil(dims / stride) on every axis.
bool inside(const ops::FragmentGrid& grid, const Coord& c, int stride) {
  for (size_t a = 0; a < 3; ++a) {
    const int32_t cells = (grid.dims[a] + stride - 1) / stride;
    if (c[a] < 0 || c[a] / stride >= cells) return false;
  }
  return true;
}

}  // namespace

RefPointVoxelMap point_voxel_map(const ops::FragmentGrid& grid, const std::vector<Coord>& points,
                                 int point_stride, const std::vector<Coord>& coarse, int coarse_stride) {
  const int64_t n = int64_t(points.size());
  RefPointVoxelMap m;
  m.n_points = n;
  m.n_voxels = int64_t(coarse.size());
  m.corner_rows.assign(size_t(8 * n), -1);
  m.corner_weights.assign(size_t(8 * n), 0.0);
  m.cell_rows.assign(size_t(n), -1);
  m.cell_counts.assign(coarse.size(), 0);
  std::map<Coord, int32_t> row;
  for (size_t j = 0; j < coarse.size(); ++j)
    if (inside(grid, coarse[j], coarse_stride)) row[coarse[j]] = int32_t(j);
  const int S = coarse_stride;
  for (int64_t i = 0; i < n; ++i) {
    const Coord& p = points[size_t(i)];
    if (!inside(grid, p, point_stride)) continue;
    Coord base = p;
    double f[3];
    for (size_t a = 0; a < 3; ++a) {
      base[a] = p[a] / S * S;  // p >= 0
      f[a] = double(p[a] - base[a]) / S;
    }
    double w[8], sum = 0;
    for (int k = 0; k < 8; ++k) {
      const int o[3] = {k & 1, (k >> 1) & 1, (k >> 2) & 1};
      const Coord corner{base[0] + S * o[0], base[1] + S * o[1], base[2] + S * o[2], p[3]};
      const auto it = row.find(corner);
      w[k] = 0;
      if (it != row.end()) {
        m.corner_rows[size_t(k * n + i)] = it->second;
        w[k] = 1;
        for (size_t a = 0; a < 3; ++a) w[k] *= o[a] ? f[a] : 1 - f[a];
      }
      sum += w[k];
    }
    for (int k = 0; k < 8; ++k) m.corner_weights[size_t(k * n + i)] = w[k] / (sum + 1e-8);
    m.cell_rows[size_t(i)] = m.corner_rows[size_t(i)];  // corner 0 is the cell
    if (m.cell_rows[size_t(i)] >= 0) ++m.cell_counts[size_t(m.cell_rows[size_t(i)])];
  }
  return m;
}

namespace {

// Calls f(point, voxel row, weight) for every corner of every point that has a voxel.
template <class F>
void for_each_corner(const RefPointVoxelMap& m, F f) {
  for (int64_t i = 0; i < m.n_points; ++i)
    for (int64_t k = 0; k < 8; ++k) {
      const int32_t j = m.corner_rows[size_t(k * m.n_points + i)];
      if (j >= 0) f(i, int64_t(j), m.corner_weights[size_t(k * m.n_points + i)]);
    }
}

}  // namespace

std::vector<double> devoxelize(const RefPointVoxelMap& m, const std::vector<double>& voxel,
                               int64_t channels) {
  std::vector<double> out(size_t(m.n_points * channels), 0.0);
  for_each_corner(m, [&](int64_t i, int64_t j, double w) {
    for (int64_t c = 0; c < channels; ++c)
      out[size_t(i * channels + c)] += w * voxel[size_t(j * channels + c)];
  });
  return out;
}

std::vector<double> devoxelize_backward(const RefPointVoxelMap& m, const std::vector<double>& grad_points,
                                        int64_t channels) {
  std::vector<double> out(size_t(m.n_voxels * channels), 0.0);
  for_each_corner(m, [&](int64_t i, int64_t j, double w) {
    for (int64_t c = 0; c < channels; ++c)
      out[size_t(j * channels + c)] += w * grad_points[size_t(i * channels + c)];
  });
  return out;
}

std::vector<double> voxelize_mean(const RefPointVoxelMap& m, const std::vector<double>& points,
                                  int64_t channels) {
  std::vector<double> out(size_t(m.n_voxels * channels), 0.0);
  for (int64_t i = 0; i < m.n_points; ++i) {
    const int32_t j = m.cell_rows[size_t(i)];
    if (j < 0) continue;
    for (int64_t c = 0; c < channels; ++c)
      out[size_t(j * channels + c)] += points[size_t(i * channels + c)] / m.cell_counts[size_t(j)];
  }
  return out;
}

std::vector<double> voxelize_mean_backward(const RefPointVoxelMap& m, const std::vector<double>& grad_voxels,
                                           int64_t channels) {
  std::vector<double> out(size_t(m.n_points * channels), 0.0);
  for (int64_t i = 0; i < m.n_points; ++i) {
    const int32_t j = m.cell_rows[size_t(i)];
    if (j < 0) continue;
    for (int64_t c = 0; c < channels; ++c)
      out[size_t(i * channels + c)] = grad_voxels[size_t(j * channels + c)] / m.cell_counts[size_t(j)];
  }
  return out;
}

}  // namespace uniplane::ref
