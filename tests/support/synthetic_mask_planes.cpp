#include "tests/support/synthetic_mask_planes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include "engine/nn/rng.h"

namespace uniplane::test {
namespace {

Eigen::Vector3d random_unit(nn::Rng& rng) {
  Eigen::Vector3d v;
  do {
    v = Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
  } while (v.norm() < 1e-3);
  return v.normalized();
}

}  // namespace

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 /
         3.14159265358979323846;
}

void add_query(host::MaskPlaneInput& in, float prob, const std::vector<float>& logits,
               const std::vector<float>& embedding, int track_id) {
  in.plane_probability.push_back(prob);
  in.mask_logits.insert(in.mask_logits.end(), logits.begin(), logits.end());
  in.embeddings.insert(in.embeddings.end(), embedding.begin(), embedding.end());
  const size_t nq = in.plane_probability.size();
  if (in.track_ids.size() + 1 < nq) in.track_ids.resize(nq - 1, -1);
  in.track_ids.push_back(track_id);
}

SyntheticMaskFragment make_synthetic_mask_fragment(const std::vector<SyntheticPlane>& planes,
                                                   const SyntheticMaskOptions& o) {
  nn::Rng rng(o.seed, "synthetic_mask_planes");
  const double v = o.voxel_size_m;
  std::map<std::array<int, 3>, size_t> index;
  std::vector<Eigen::Vector3d> pos;
  std::vector<int> label;
  std::vector<double> label_dist;
  std::vector<std::vector<size_t>> members(planes.size());

  for (size_t k = 0; k < planes.size(); ++k) {
    const auto& p = planes[k];
    const Eigen::Vector3d n = p.normal.normalized();
    const Eigen::Vector3d u = (p.u_axis - p.u_axis.dot(n) * n).normalized(), w = n.cross(u);
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e30), hi = -lo;
    for (double su : {-1.0, 1.0})
      for (double sw : {-1.0, 1.0})
        for (double sn : {-o.band_below_voxels, o.band_above_voxels}) {
          const Eigen::Vector3d c = p.centre + su * p.half_u * u + sw * p.half_v * w + sn * v * n;
          lo = lo.cwiseMin(c);
          hi = hi.cwiseMax(c);
        }
    const Eigen::Vector3i a = ((lo - o.grid_origin_m) / v).array().floor().cast<int>() - 1;
    const Eigen::Vector3i b = ((hi - o.grid_origin_m) / v).array().ceil().cast<int>() + 1;
    for (int i = a.x(); i <= b.x(); ++i)
      for (int j = a.y(); j <= b.y(); ++j)
        for (int l = a.z(); l <= b.z(); ++l) {
          const Eigen::Vector3d x = o.grid_origin_m + v * Eigen::Vector3d(i, j, l);
          const double dist = n.dot(x) + p.offset;
          if (dist < -o.band_below_voxels * v || dist >= o.band_above_voxels * v) continue;
          const Eigen::Vector3d r = x - p.centre;
          if (std::abs(r.dot(u)) > p.half_u || std::abs(r.dot(w)) > p.half_v) continue;
          const std::array<int, 3> key{i, j, l};
          auto it = index.find(key);
          if (it == index.end()) {
            it = index.emplace(key, pos.size()).first;
            pos.push_back(x);
            label.push_back(int(k));
            label_dist.push_back(std::abs(dist));
          } else if (std::abs(dist) < label_dist[it->second]) {
            label[it->second] = int(k);
            label_dist[it->second] = std::abs(dist);
          }
          members[k].push_back(it->second);
        }
  }
  // Mask leaks: off-plane voxels inside each plane's mask.
  for (size_t k = 0; k < planes.size() && o.clutter_fraction > 0; ++k) {
    const size_t want = size_t(std::round(o.clutter_fraction * double(members[k].size())));
    const auto& p = planes[k];
    const Eigen::Vector3d n = p.normal.normalized();
    const Eigen::Vector3d u = (p.u_axis - p.u_axis.dot(n) * n).normalized(), w = n.cross(u);
    for (size_t added = 0; added < want;) {
      const Eigen::Vector3d x = p.centre + rng.uniform(-p.half_u, p.half_u) * u +
                                rng.uniform(-p.half_v, p.half_v) * w + rng.uniform(0.15, 0.5) * n;
      const Eigen::Vector3i c = ((x - o.grid_origin_m) / v).array().round().cast<int>();
      const std::array<int, 3> key{c.x(), c.y(), c.z()};
      if (index.count(key)) continue;
      index.emplace(key, pos.size());
      pos.push_back(o.grid_origin_m + v * c.cast<double>());
      label.push_back(-1);
      label_dist.push_back(0);
      members[k].push_back(pos.size() - 1);
      ++added;
    }
  }

  SyntheticMaskFragment f;
  auto& in = f.input;
  const size_t nv = pos.size();
  in.voxel_size_m = v;
  in.positions = pos;
  in.embedding_channels = o.embedding_channels;
  f.voxel_label = label;
  std::vector<Eigen::Vector3d> centroid(planes.size(), Eigen::Vector3d::Zero());
  std::vector<double> count(planes.size(), 0);
  for (size_t i = 0; i < nv; ++i)
    if (label[i] >= 0) {
      centroid[size_t(label[i])] += pos[i];
      count[size_t(label[i])] += 1;
    }
  for (size_t k = 0; k < planes.size(); ++k) {
    const Eigen::Vector3d c = centroid[k] / std::max(count[k], 1.0), n = planes[k].normal.normalized();
    f.centroids.push_back(c - (n.dot(c) + planes[k].offset) * n);
  }
  const double s = host::PlanesFromMasksOptions{}.offset_scale_m;
  for (size_t i = 0; i < nv; ++i) {
    const int k = label[i];
    Eigen::Vector3d a, c;
    double off;
    in.occupancy.push_back(float(rng.uniform(0.6, 1.0)));
    if (k < 0 || rng.uniform() < o.outlier_fraction) {
      a = random_unit(rng) * rng.uniform(0.5, 2.0);
      off = rng.uniform(-3.0, 3.0);
      c = Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    } else {
      const Eigen::Vector3d n = planes[size_t(k)].normal.normalized();
      const Eigen::Vector3d an =
          (n + o.normal_noise * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal())).normalized();
      // The surface point along the predicted normal: x + s·o·an with n·(x + s·o·an) + d = noise.
      const double dist = n.dot(pos[i]) + planes[size_t(k)].offset;
      off = (-dist + o.offset_noise_m * rng.normal()) / (s * n.dot(an));
      a = an * rng.uniform(0.5, 2.0);
      if (rng.uniform() < o.flip_fraction) {
        a = -a;
        off = -off;
      }
      c = f.centroids[size_t(k)] - pos[i] +
          o.centre_noise_m * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
    }
    for (int d = 0; d < 3; ++d) {
      in.normal.push_back(float(a[d]));
      in.center.push_back(float(c[d]));
    }
    in.offset.push_back(float(off));
  }
  for (size_t k = 0; k < planes.size(); ++k) {
    std::vector<float> logits(nv, -4.0f);
    for (size_t i : members[k]) logits[i] = float(4.0 + 0.5 * rng.normal());
    std::vector<float> emb(size_t(o.embedding_channels));
    for (auto& e : emb) e = float(rng.normal());
    add_query(in, 0.9f, logits, emb, -1);
  }
  return f;
}

}  // namespace uniplane::test
