#include "tests/reference/tsdf.h"

#include <cmath>

namespace uniplane::ref {

TsdfReference::TsdfReference(const ops::TsdfGrid& g, const ops::TsdfOptions& o) : grid(g), options(o) {
  const size_t n = size_t(g.voxel_count());
  tsdf.assign(n, 1.0);
  weight.assign(n, 0.0);
  color.assign(o.color ? n : 0, 0u);
  color_weight.assign(o.color ? n : 0, 0.0);
  ambiguous.assign(n, 0);
}

namespace {
// Distance of x to the nearest half-integer (a nearest-pixel rounding boundary).
double to_boundary(double x) {
  return std::abs(x - (std::floor(x) + 0.5));
}
}  // namespace

void TsdfReference::integrate(const std::vector<float>& depth, int width, int height,
                              const ops::TsdfView& view, const std::vector<uint32_t>& rgb, double margin_px,
                              double margin_m) {
  const auto& P = view.camera_to_world;
  double R[3][3], t[3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R[r][c] = P[size_t(c * 4 + r)];
  for (int r = 0; r < 3; ++r) t[r] = -(R[r][0] * P[3] + R[r][1] * P[7] + R[r][2] * P[11]);
  const double fx = view.K[0], fy = view.K[4], cx = view.K[2], cy = view.K[5];
  const double trunc = options.truncation;
  const double behind = options.behind_truncation > 0 ? options.behind_truncation : trunc;
  const auto& d = grid.dims;
  for (int64_t k = 0; k < d[2]; ++k)
    for (int64_t j = 0; j < d[1]; ++j)
      for (int64_t i = 0; i < d[0]; ++i) {
        const size_t v = size_t((k * d[1] + j) * d[0] + i);
        const double w[3] = {grid.origin[0] + double(i) * grid.voxel_size,
                             grid.origin[1] + double(j) * grid.voxel_size,
                             grid.origin[2] + double(k) * grid.voxel_size};
        double c[3];
        for (int r = 0; r < 3; ++r) c[r] = R[r][0] * w[0] + R[r][1] * w[1] + R[r][2] * w[2] + t[r];
        if (std::abs(c[2]) < 1e-4) ambiguous[v] = 1;
        if (!(c[2] > 1e-6)) continue;
        const double u = fx * c[0] / c[2] + cx;
        const double vv = fy * c[1] / c[2] + cy;
        if (to_boundary(u) < margin_px || to_boundary(vv) < margin_px) ambiguous[v] = 1;
        if (!(u >= -0.5 && u < width - 0.5 && vv >= -0.5 && vv < height - 0.5)) continue;
        const int pu = int(std::floor(u + 0.5)), pv = int(std::floor(vv + 0.5));
        const size_t pix = size_t(pv) * size_t(width) + size_t(pu);
        const double dd = depth[pix];
        if (!(dd > 0)) continue;
        const double sdf = dd - c[2];
        if (std::abs(sdf + behind) < margin_m) ambiguous[v] = 1;
        if (sdf < -behind) continue;
        const double obs = std::min(1.0, sdf / trunc);
        const double w_obs = options.behind_dropoff ? 1.0 + std::min(obs, 0.0) : 1.0;
        if (!(w_obs > 0)) continue;
        const double w_old = weight[v];
        const double w_sum = w_old + w_obs;
        tsdf[v] = (tsdf[v] * w_old + obs * w_obs) / w_sum;
        weight[v] = options.max_weight > 0 ? std::min(w_sum, double(options.max_weight)) : w_sum;
        if (options.color && std::abs(sdf - trunc) < margin_m) ambiguous[v] = 1;
        if (options.color && sdf < trunc) {
          const double cw_old = color_weight[v], cw_sum = cw_old + w_obs;
          uint32_t packed = 0;
          for (int s = 0; s < 24; s += 8) {
            const double o = double((color[v] >> s) & 255u);
            const double n = double((rgb[pix] >> s) & 255u);
            const double avg = (o * cw_old + n * w_obs) / cw_sum;
            packed |= uint32_t(std::min(std::floor(avg + 0.5), 255.0)) << s;
          }
          color[v] = packed;
          color_weight[v] = options.max_weight > 0 ? std::min(cw_sum, double(options.max_weight)) : cw_sum;
        }
      }
}

}  // namespace uniplane::ref
