#include "tests/reference/plane_mlp.h"

#include <cmath>
#include <numbers>

namespace uniplane::ref {

namespace {

void angle_features(std::vector<double>& out, double theta, int64_t freqs) {
  for (int64_t k = 1; k <= freqs; ++k) {
    out.push_back(std::cos(double(k) * theta));
    out.push_back(std::sin(double(k) * theta));
  }
}

}  // namespace

PlaneMlpFields plane_mlp(const PlaneMlpRef& m) {
  const double two_pi = 2 * std::numbers::pi;
  PlaneMlpFields f;
  // Boundary: r_ik = head_i · [trunk(φ(θ_k)) | φ(θ_k) | 1].
  std::vector<double> phi;
  for (int64_t k = 0; k < m.bins; ++k)
    angle_features(phi, two_pi * double(k) / double(m.bins), m.boundary_freqs);
  const int64_t fb = 2 * m.boundary_freqs;
  const std::vector<double> gb = mlp(m.boundary_trunk, phi, m.bins);
  const int64_t db = m.basis + fb + 1;
  for (int64_t i = 0; i < m.planes; ++i)
    for (int64_t k = 0; k < m.bins; ++k) {
      const double* w = &m.boundary_head[size_t(i * db)];
      double r = w[db - 1];
      for (int64_t j = 0; j < m.basis; ++j) r += w[j] * gb[size_t(k * m.basis + j)];
      for (int64_t j = 0; j < fb; ++j) r += w[m.basis + j] * phi[size_t(k * fb + j)];
      f.radii.push_back(r);
    }
  // Colour: c_itc = head_i · [trunk(ψ(θ_t, s_j))[channel c's basis] | ψ in block c | e_c].
  const int64_t fc = 2 * m.colour_freqs + m.radius_freqs, texels = m.tex_angles * m.tex_rings;
  std::vector<double> psi;
  for (int64_t t = 0; t < m.tex_angles; ++t)
    for (int64_t j = 0; j < m.tex_rings; ++j) {
      angle_features(psi, two_pi * double(t) / double(m.tex_angles), m.colour_freqs);
      const double s = m.tex_rings > 1 ? double(j) / double(m.tex_rings - 1) : 0.0;
      for (int64_t k = 1; k <= m.radius_freqs; ++k) psi.push_back(std::cos(double(k) * std::numbers::pi * s));
    }
  const std::vector<double> gc = mlp(m.colour_trunk, psi, texels);
  const int64_t dc = m.basis + 3 * (fc + 1);
  for (int64_t i = 0; i < m.planes; ++i)
    for (int64_t t = 0; t < texels; ++t)
      for (int64_t c = 0; c < 3; ++c) {
        const double* w = &m.colour_head[size_t(i * dc)];
        double v = 0;
        for (int64_t j = 0; j < m.basis; ++j) v += w[j] * gc[size_t(t * 3 * m.basis + c * m.basis + j)];
        const double* block = w + m.basis + c * (fc + 1);
        for (int64_t j = 0; j < fc; ++j) v += block[j] * psi[size_t(t * fc + j)];
        v += block[fc];
        f.colours.push_back(v);
      }
  return f;
}

}  // namespace uniplane::ref
