#include "host/planes/planes_from_masks.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <string>

#include "engine/util/error.h"

namespace uniplane::host {
namespace {

constexpr const char* kCall = "planes_from_masks";
constexpr double kPi = 3.14159265358979323846;

[[noreturn]] void fail(const std::string& message) {
  throw Error(std::string(kCall) + ": " + message);
}

void check_size(const char* field, size_t got, size_t want, const std::string& why) {
  if (got != want) {
    std::ostringstream s;
    s << field << " has " << got << " values, expected " << want << " (" << why << ")";
    fail(s.str());
  }
}

template <class T>
void check_finite(const char* field, const std::vector<T>& v, size_t row_length, const char* row_name,
                  const char* column_name = "component") {
  for (size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(double(v[i]))) {
      std::ostringstream s;
      s << field << "[" << i << "] (" << row_name << " " << i / row_length;
      if (row_length > 1) s << ", " << column_name << " " << i % row_length;
      s << ") is not finite (" << double(v[i]) << ")";
      fail(s.str());
    }
}

void check_probability(const char* field, const std::vector<float>& v) {
  for (size_t i = 0; i < v.size(); ++i)
    if (v[i] < 0.0f || v[i] > 1.0f) {
      std::ostringstream s;
      s << field << "[" << i << "] = " << v[i] << " is not a probability in [0, 1]";
      fail(s.str());
    }
}

void validate(const MaskPlaneInput& in, const PlanesFromMasksOptions& o) {
  auto bad_option = [](const char* name, double value, const char* rule) {
    std::ostringstream s;
    s << "option " << name << " = " << value << " " << rule;
    fail(s.str());
  };
  if (!(o.plane_probability_threshold >= 0 && o.plane_probability_threshold < 1))
    bad_option("plane_probability_threshold", o.plane_probability_threshold, "must be in [0, 1)");
  if (!(o.mask_probability_threshold > 0 && o.mask_probability_threshold < 1))
    bad_option("mask_probability_threshold", o.mask_probability_threshold, "must be in (0, 1)");
  if (o.min_voxels < 3)
    bad_option("min_voxels", double(o.min_voxels), "must be >= 3 (a plane needs 3 points)");
  if (!(o.offset_scale_m > 0) || !std::isfinite(o.offset_scale_m))
    bad_option("offset_scale_m", o.offset_scale_m, "must be finite and > 0");
  if (o.irls_iterations < 0) bad_option("irls_iterations", o.irls_iterations, "must be >= 0");
  if (!(o.tukey_c > 0)) bad_option("tukey_c", o.tukey_c, "must be > 0");
  if (!(o.min_residual_scale_voxels > 0))
    bad_option("min_residual_scale_voxels", o.min_residual_scale_voxels, "must be > 0");
  if (!(o.min_angle_scale_deg > 0)) bad_option("min_angle_scale_deg", o.min_angle_scale_deg, "must be > 0");
  if (!(in.voxel_size_m > 0) || !std::isfinite(in.voxel_size_m))
    bad_option("voxel_size_m (input)", in.voxel_size_m, "must be finite and > 0");

  const size_t n = in.positions.size(), nq = in.plane_probability.size();
  check_size("occupancy", in.occupancy.size(), n, "one per voxel");
  check_size("normal", in.normal.size(), 3 * n, "3 per voxel");
  check_size("offset", in.offset.size(), n, "one per voxel");
  check_size("center", in.center.size(), 3 * n, "3 per voxel");
  check_size("mask_logits", in.mask_logits.size(), nq * n, "queries x voxels");
  if (in.embedding_channels < 0) fail("embedding_channels is negative");
  check_size("embeddings", in.embeddings.size(), nq * size_t(in.embedding_channels), "queries x channels");
  if (!in.track_ids.empty()) check_size("track_ids", in.track_ids.size(), nq, "one per query, or none");

  for (size_t i = 0; i < n; ++i)
    if (!in.positions[i].allFinite()) {
      std::ostringstream s;
      s << "positions[" << i << "] (voxel " << i << ") is not finite";
      fail(s.str());
    }
  check_finite("occupancy", in.occupancy, 1, "voxel");
  check_finite("normal", in.normal, 3, "voxel");
  check_finite("offset", in.offset, 1, "voxel");
  check_finite("center", in.center, 3, "voxel");
  check_finite("plane_probability", in.plane_probability, 1, "query");
  check_finite("mask_logits", in.mask_logits, std::max<size_t>(n, 1), "query", "voxel");
  check_finite("embeddings", in.embeddings, size_t(std::max<int64_t>(in.embedding_channels, 1)), "query",
               "channel");
  check_probability("occupancy", in.occupancy);
  check_probability("plane_probability", in.plane_probability);
  for (size_t q = 0; q < in.track_ids.size(); ++q)
    if (in.track_ids[q] < -1) {
      std::ostringstream s;
      s << "track_ids[" << q << "] = " << in.track_ids[q] << " (must be -1 or a global plane id >= 0)";
      fail(s.str());
    }
}

double sigmoid(double x) {
  return 1.0 / (1.0 + std::exp(-x));
}

// Weighted median: the smallest value whose cumulative weight (in value order) reaches half the total.
// Expected O(n) by repeated selection (nth_element) instead of a sort: it runs several times per IRLS step.
double weighted_median(std::vector<std::pair<double, double>> vw) {
  if (vw.empty()) return 0.0;
  double total = 0;
  for (const auto& e : vw) total += e.second;
  const double target = 0.5 * total;
  size_t lo = 0, hi = vw.size();
  double before = 0;  // weight of the values ranked below lo
  while (hi - lo > 1) {
    const size_t mid = lo + (hi - lo) / 2;
    std::nth_element(vw.begin() + ptrdiff_t(lo), vw.begin() + ptrdiff_t(mid), vw.begin() + ptrdiff_t(hi));
    double left = 0;
    for (size_t i = lo; i < mid; ++i) left += vw[i].second;
    if (before + left >= target) {
      hi = mid;
    } else {
      before += left;
      lo = mid;
    }
  }
  return vw[lo].first;
}

double tukey(double r, double cutoff) {
  const double t = r / cutoff;
  return std::abs(t) < 1 ? (1 - t * t) * (1 - t * t) : 0.0;
}

struct VoxelEvidence {
  Eigen::Vector3d x, q, a;  // position, surface point, unit normal (zero when the prediction is zero)
  double w;                 // occupancy weight
};

struct FitResult {
  Eigen::Vector3d normal;
  double offset;
  PlaneFitStats stats;
  int64_t inliers;
  double rms;
};

FitResult robust_fit(const std::vector<VoxelEvidence>& ev, double voxel_size,
                     const PlanesFromMasksOptions& o) {
  // Start: the sign-free principal normal direction, oriented with the weighted majority.
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (const auto& e : ev) m += e.w * e.a * e.a.transpose();
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  if (m.trace() > 0) {
    n = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(m).eigenvectors().col(2).normalized();
  } else {  // no usable normal prediction: the positions' PCA normal
    PlaneFitStats s;
    for (const auto& e : ev) s.add_point(e.x, e.w);
    n = fit_plane(s, n, kCall).normal;
  }
  double vote = 0;
  for (const auto& e : ev) vote += e.w * (n.dot(e.a) >= 0 ? 1.0 : -1.0);
  if (vote < 0) n = -n;
  std::vector<std::pair<double, double>> vw;
  vw.reserve(ev.size());
  for (const auto& e : ev) vw.emplace_back(n.dot(e.q), e.w);
  double d = -weighted_median(vw);

  const double floor_r = o.min_residual_scale_voxels * voxel_size;
  const double floor_t = o.min_angle_scale_deg * kPi / 180.0;
  PlaneFitStats stats;
  for (int it = 0; it <= o.irls_iterations; ++it) {
    std::vector<std::pair<double, double>> rr, tt;
    rr.reserve(ev.size());
    tt.reserve(ev.size());
    for (const auto& e : ev) {
      rr.emplace_back(std::abs(n.dot(e.q) + d), e.w);
      if (e.a.squaredNorm() > 0) tt.emplace_back(std::acos(std::min(1.0, std::abs(n.dot(e.a)))), e.w);
    }
    const double sr = std::max(1.4826 * weighted_median(rr), floor_r);
    const double st = std::max(tt.empty() ? 0.0 : 1.4826 * weighted_median(tt), floor_t);
    const double lambda = (sr * sr) / (st * st);
    PlaneFitStats s;
    for (const auto& e : ev) {
      s.add_point(e.q, e.w * tukey(n.dot(e.q) + d, o.tukey_c * sr));
      if (e.a.squaredNorm() > 0) {
        const double theta = std::acos(std::min(1.0, std::abs(n.dot(e.a))));
        s.add_normal(e.a, e.w * tukey(theta, o.tukey_c * st), lambda);
      }
    }
    if (s.empty()) break;  // cannot happen with the median inside the cut-off; keep the last fit
    const FittedPlane p = fit_plane(s, n, kCall);
    const double change = std::max((p.normal - n).norm(), std::abs(p.offset - d) / voxel_size);
    stats = s;
    n = p.normal;
    d = p.offset;
    if (change < 1e-7) break;  // radians and voxel sizes: far below any tolerance
  }
  FitResult r{n, d, stats, 0, 0};
  double sw = 0, sr2 = 0;
  // Inliers and RMS under the final fit, with the final IRLS weights' support.
  std::vector<std::pair<double, double>> rr;
  for (const auto& e : ev) rr.emplace_back(std::abs(n.dot(e.q) + d), e.w);
  const double cutoff = o.tukey_c * std::max(1.4826 * weighted_median(rr), floor_r);
  for (const auto& e : ev) {
    const double res = n.dot(e.q) + d;
    const double u = e.w * tukey(res, cutoff);
    if (u > 0) {
      ++r.inliers;
      sw += u;
      sr2 += u * res * res;
    }
  }
  r.rms = sw > 0 ? std::sqrt(sr2 / sw) : 0.0;
  return r;
}

FitResult pca_fit(const std::vector<VoxelEvidence>& ev) {
  PlaneFitStats s;
  Eigen::Vector3d orient = Eigen::Vector3d::Zero();
  for (const auto& e : ev) {
    s.add_point(e.x, e.w);
    orient += e.w * e.a;
  }
  const FittedPlane p = fit_plane(s, orient, kCall);
  double sw = 0, sr2 = 0;
  for (const auto& e : ev) {
    const double res = p.normal.dot(e.x) + p.offset;
    sw += e.w;
    sr2 += e.w * res * res;
  }
  return {p.normal, p.offset, s, int64_t(ev.size()), sw > 0 ? std::sqrt(sr2 / sw) : 0.0};
}

}  // namespace

FragmentPlanes planes_from_masks(const MaskPlaneInput& in, const PlanesFromMasksOptions& o) {
  validate(in, o);
  const size_t n = in.positions.size(), nq = in.plane_probability.size();
  const auto c = size_t(in.embedding_channels);
  FragmentPlanes out;
  out.voxel_plane.assign(n, -1);
  if (n == 0 || nq == 0) return out;

  // Claims: the highest logit among the candidates whose mask holds the voxel.
  const double logit_threshold =
      std::log(o.mask_probability_threshold / (1.0 - o.mask_probability_threshold));
  std::vector<int> owner(n, -1);
  std::vector<float> best(n, 0.0f);
  for (size_t q = 0; q < nq; ++q) {
    if (!(double(in.plane_probability[q]) > o.plane_probability_threshold)) continue;
    const float* row = in.mask_logits.data() + q * n;
    for (size_t j = 0; j < n; ++j)
      if (double(row[j]) > logit_threshold && (owner[j] < 0 || row[j] > best[j])) {
        owner[j] = int(q);
        best[j] = row[j];
      }
  }
  std::vector<std::vector<int64_t>> owned(nq);
  for (size_t j = 0; j < n; ++j)
    if (owner[j] >= 0) owned[size_t(owner[j])].push_back(int64_t(j));

  const double s = o.offset_scale_m;
  for (size_t q = 0; q < nq; ++q) {
    const auto& vox = owned[q];
    if (vox.empty() || int64_t(vox.size()) < o.min_voxels) continue;
    std::vector<VoxelEvidence> ev;
    ev.reserve(vox.size());
    double mask_prob = 0;
    for (int64_t j : vox) {
      const size_t k = size_t(j);
      VoxelEvidence e;
      e.x = in.positions[k];
      const Eigen::Vector3d a(in.normal[3 * k], in.normal[3 * k + 1], in.normal[3 * k + 2]);
      const double len = a.norm();
      e.a = len > 0 ? Eigen::Vector3d(a / len) : Eigen::Vector3d::Zero();
      e.q = e.x + s * double(in.offset[k]) * e.a;
      // A floor keeps planes of low-occupancy voxels fittable; occupancy still ranks them.
      e.w = std::max(double(in.occupancy[k]), 1e-6);
      ev.push_back(e);
      mask_prob += sigmoid(double(in.mask_logits[q * n + k]));
    }
    const FitResult f = o.method == PlaneFitMethod::robust ? robust_fit(ev, in.voxel_size_m, o) : pca_fit(ev);

    MaskPlane p;
    p.query = int(q);
    p.track_id = in.track_ids.empty() ? -1 : in.track_ids[q];
    p.normal = f.normal;
    p.offset = f.offset;
    p.fit = f.stats;
    p.inliers = f.inliers;
    p.residual_rms_m = f.rms;
    p.plane_probability = in.plane_probability[q];
    p.mean_mask_probability = mask_prob / double(vox.size());
    p.score = p.plane_probability * p.mean_mask_probability;
    Eigen::Vector3d centre;
    for (int axis = 0; axis < 3; ++axis) {
      std::vector<std::pair<double, double>> vw;
      vw.reserve(vox.size());
      for (size_t i = 0; i < vox.size(); ++i)
        vw.emplace_back(ev[i].x[axis] + double(in.center[3 * size_t(vox[i]) + size_t(axis)]), ev[i].w);
      centre[axis] = weighted_median(std::move(vw));
    }
    p.center = centre - (p.normal.dot(centre) + p.offset) * p.normal;
    p.voxels = vox;
    p.voxel_positions.reserve(vox.size());
    for (int64_t j : vox) p.voxel_positions.push_back(in.positions[size_t(j)]);
    p.embedding.assign(in.embeddings.begin() + ptrdiff_t(q * c),
                       in.embeddings.begin() + ptrdiff_t((q + 1) * c));
    for (int64_t j : vox) out.voxel_plane[size_t(j)] = int(out.planes.size());
    out.planes.push_back(std::move(p));
  }
  return out;
}

}  // namespace uniplane::host
