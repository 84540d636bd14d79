#include "host/tracking/plane_map.h"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <sstream>
#include <string>

#include "engine/util/error.h"
#include "host/planes/plane_boundary.h"
#include "host/planes/polygon_triangulation.h"

namespace uniplane::host {
namespace {

constexpr double kPi = 3.14159265358979323846;

size_t shared_cells(const std::vector<VoxelCell>& a, const std::vector<VoxelCell>& b) {
  size_t n = 0;
  for (auto i = a.begin(), j = b.begin(); i != a.end() && j != b.end();) {
    if (*i < *j) {
      ++i;
    } else if (*j < *i) {
      ++j;
    } else {
      ++n;
      ++i;
      ++j;
    }
  }
  return n;
}

}  // namespace

PlaneMap::PlaneMap(const PlaneMapOptions& o) : options_(o) {
  auto bad = [](const char* name, double v, const char* rule) {
    std::ostringstream s;
    s << "PlaneMap: option " << name << " = " << v << " " << rule;
    throw Error(s.str());
  };
  if (!(o.voxel_size_m > 0) || !std::isfinite(o.voxel_size_m))
    bad("voxel_size_m", o.voxel_size_m, "must be > 0");
  if (!o.grid_origin_m.allFinite()) bad("grid_origin_m", 0, "must be finite");
  if (o.max_track_age < 1) bad("max_track_age", o.max_track_age, "must be >= 1");
  if (!(o.merge_max_angle_deg >= 0 && o.merge_max_angle_deg <= 90))
    bad("merge_max_angle_deg", o.merge_max_angle_deg, "must be in [0, 90]");
  if (!(o.merge_max_distance_m >= 0)) bad("merge_max_distance_m", o.merge_max_distance_m, "must be >= 0");
  if (!(o.merge_min_overlap > 0 && o.merge_min_overlap <= 1))
    bad("merge_min_overlap", o.merge_min_overlap, "must be in (0, 1]");
}

VoxelCell PlaneMap::cell_of(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d c = ((x - options_.grid_origin_m) / options_.voxel_size_m).array().round();
  return {int32_t(c.x()), int32_t(c.y()), int32_t(c.z())};
}

Eigen::Vector3d PlaneMap::position_of(const VoxelCell& c) const {
  return options_.grid_origin_m + options_.voxel_size_m * Eigen::Vector3d(c[0], c[1], c[2]);
}

const MapPlane* PlaneMap::find(int id) const {
  return id >= 0 && size_t(id) < planes_.size() ? &planes_[size_t(id)] : nullptr;
}

void PlaneMap::merge_into(MapPlane& p, const MaskPlane& det, const std::vector<VoxelCell>& cells,
                          int fragment) {
  const bool fresh = p.detections == 0;
  p.fit.merge(det.fit);
  const std::string what = "PlaneMap plane " + std::to_string(p.id);
  const FittedPlane f = fit_plane(p.fit, fresh ? det.normal : p.normal, what.c_str());
  p.normal = f.normal;
  p.offset = f.offset;
  std::vector<VoxelCell> merged;
  merged.reserve(p.voxels.size() + cells.size());
  std::set_union(p.voxels.begin(), p.voxels.end(), cells.begin(), cells.end(), std::back_inserter(merged));
  p.voxels = std::move(merged);
  const double w = double(det.voxels.size());
  p.sums.center_sum += w * det.center;
  p.sums.center_weight += w;
  const Eigen::Vector3d c = p.sums.center_sum / p.sums.center_weight;
  p.center = c - (p.normal.dot(c) + p.offset) * p.normal;
  if (p.last_fragment != fragment)
    p.sums.embedding_score = -1;  // a new fragment: its embedding replaces the old
  if (det.score > p.sums.embedding_score) {
    p.embedding = det.embedding;
    p.sums.embedding_score = det.score;
  }
  if (fresh) p.first_fragment = fragment;
  if (p.fragments.empty() || p.fragments.back() != fragment) p.fragments.push_back(fragment);
  p.last_fragment = fragment;
  ++p.detections;
  p.sums.score_sum += det.score;
  p.score = p.sums.score_sum / p.detections;
}

int PlaneMap::geometric_match(const MaskPlane& det, const std::vector<VoxelCell>& cells) const {
  const double cos_max = std::cos(options_.merge_max_angle_deg * kPi / 180.0);
  const Eigen::Vector3d q_det = det.fit.mean_point();
  int best = -1;
  double best_overlap = 0;
  for (const auto& p : planes_) {
    if (std::abs(p.normal.dot(det.normal)) < cos_max) continue;
    const Eigen::Vector3d q_map = p.fit.mean_point();
    if (std::abs(p.normal.dot(q_det) + p.offset) > options_.merge_max_distance_m) continue;
    if (std::abs(det.normal.dot(q_map) + det.offset) > options_.merge_max_distance_m) continue;
    const double overlap = double(shared_cells(p.voxels, cells)) /
                           double(std::max<size_t>(1, std::min(p.voxels.size(), cells.size())));
    if (overlap >= options_.merge_min_overlap && overlap > best_overlap) {
      best = p.id;
      best_overlap = overlap;
    }
  }
  return best;
}

PlaneMapUpdate PlaneMap::update(int fragment, const std::vector<MaskPlane>& planes) {
  auto fail = [&](size_t i, const std::string& rule) {
    std::ostringstream s;
    s << "PlaneMap::update(fragment " << fragment << "): plane " << i << " (query " << planes[i].query << ") "
      << rule;
    throw Error(s.str());
  };
  if (fragment <= last_fragment_) {
    std::ostringstream s;
    s << "PlaneMap::update(fragment " << fragment << "): fragment indices must increase (last was "
      << last_fragment_ << ")";
    throw Error(s.str());
  }
  if (fragment < 0)
    throw Error("PlaneMap::update: fragment index " + std::to_string(fragment) + " is negative");
  // Validate everything before changing the map.
  std::vector<std::vector<VoxelCell>> cells(planes.size());
  for (size_t i = 0; i < planes.size(); ++i) {
    const auto& d = planes[i];
    if (d.voxel_positions.empty()) fail(i, "has no voxel positions");
    if (d.fit.empty()) fail(i, "has an empty fit (no point weight)");
    if (!d.normal.allFinite() || !std::isfinite(d.offset) || !d.center.allFinite() || !std::isfinite(d.score))
      fail(i, "has a non-finite normal, offset, centre or score");
    if (d.track_id >= 0 && !find(d.track_id))
      fail(i, "tracks id " + std::to_string(d.track_id) + ", which is not in the map (" +
                  std::to_string(planes_.size()) + " planes)");
    if (d.track_id < -1) fail(i, "has track id " + std::to_string(d.track_id) + " (must be -1 or an id)");
    for (const auto& x : d.voxel_positions) {
      if (!x.allFinite()) fail(i, "has a non-finite voxel position");
      cells[i].push_back(cell_of(x));
    }
    std::sort(cells[i].begin(), cells[i].end());
    cells[i].erase(std::unique(cells[i].begin(), cells[i].end()), cells[i].end());
  }
  PlaneMapUpdate r;
  r.ids.assign(planes.size(), -1);
  r.match.assign(planes.size(), PlaneMatch::created);
  for (size_t i = 0; i < planes.size(); ++i)
    if (planes[i].track_id >= 0) {
      merge_into(planes_[size_t(planes[i].track_id)], planes[i], cells[i], fragment);
      r.ids[i] = planes[i].track_id;
      r.match[i] = PlaneMatch::tracked;
    }
  for (size_t i = 0; i < planes.size(); ++i) {
    if (planes[i].track_id >= 0) continue;
    const int match = options_.geometric_merge ? geometric_match(planes[i], cells[i]) : -1;
    if (match >= 0) {
      merge_into(planes_[size_t(match)], planes[i], cells[i], fragment);
      r.ids[i] = match;
      r.match[i] = PlaneMatch::geometric;
    } else {
      MapPlane p;
      p.id = int(planes_.size());
      planes_.push_back(p);
      merge_into(planes_.back(), planes[i], cells[i], fragment);
      r.ids[i] = planes_.back().id;
    }
  }
  last_fragment_ = fragment;
  return r;
}

std::vector<TrackQuery> PlaneMap::track_queries() const {
  std::vector<TrackQuery> q;
  if (last_fragment_ < 0) return q;
  for (const auto& p : planes_)
    if (last_fragment_ - p.last_fragment < options_.max_track_age) q.push_back({p.id, p.embedding});
  return q;
}

PlaneSet PlaneMap::to_plane_set(const PlaneMapExportOptions& o, std::vector<int>* left_out) const {
  const Eigen::Matrix3d rot = o.output_from_map.topLeftCorner<3, 3>();
  const Eigen::Vector3d shift = o.output_from_map.topRightCorner<3, 1>();
  if (!o.output_from_map.allFinite() || (rot.transpose() * rot - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
      rot.determinant() < 0 || (o.output_from_map.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-12)
    throw Error(
        "PlaneMap::to_plane_set: output_from_map is not a rigid transform (rotation and translation)");
  PlaneSet set;
  for (const auto& p : planes_) {
    std::vector<Eigen::Vector3d> pts;
    if (int64_t(p.voxels.size()) >= o.min_voxels) {
      pts.reserve(p.voxels.size());
      for (const auto& c : p.voxels) pts.push_back(position_of(c));
    }
    std::vector<Eigen::Vector3d> loop;
    if (!pts.empty())
      loop = o.boundary == PlaneBoundary::convex_hull
                 ? convex_boundary(p.normal, p.offset, pts)
                 : outline_boundary(p.normal, p.offset, pts, options_.voxel_size_m);
    if (loop.empty()) {
      if (left_out) left_out->push_back(p.id);
      continue;
    }
    for (auto& x : loop) x = rot * x + shift;
    Plane out;
    out.id = p.id;
    out.normal = (rot * p.normal).normalized();
    out.offset = p.offset - out.normal.dot(shift);  // n'·(R x + t) + d' = n·x + d
    out.polygons = {std::move(loop)};
    out.color = instance_color(p.id);
    out.score = p.score;
    out.fragments = p.fragments;
    mesh_from_polygons(out);
    set.planes.push_back(std::move(out));
  }
  return set;
}

}  // namespace uniplane::host
