#include "host/refine/multiview_align.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <ostream>
#include <tuple>

#include "engine/ops/plane_raster.h"
#include "engine/vk/recorder.h"
#include "host/planes/polygon_triangulation.h"

namespace uniplane::host {

namespace {

std::vector<std::vector<int32_t>> split_views(const std::vector<int32_t>& all, size_t views, size_t per) {
  std::vector<std::vector<int32_t>> out(views);
  for (size_t k = 0; k < views; ++k)
    out[k].assign(all.begin() + std::ptrdiff_t(per * k), all.begin() + std::ptrdiff_t(per * (k + 1)));
  return out;
}

Eigen::Vector3d camera_centre(const RefineViews& views, int v) {
  const float* m = &views.poses[size_t(16 * v)];
  return {m[3], m[7], m[11]};
}

// The term over every training view and its partners: totals, per-plane losses and Gauss-Newton systems.
struct Sums {
  std::vector<double> jtj, jtr, plane_loss;
  std::vector<int64_t> plane_pixels;
  double loss = 0;
  int64_t pixels = 0;
};

Sums accumulate(const std::vector<int>& train, const std::vector<std::vector<int>>& partners,
                const MultiViewConsistency& mv, const std::vector<MultiViewConsistency::ViewIds>& ids,
                const PlaneParams& p, const std::vector<double>& frame) {
  const size_t P = size_t(p.planes());
  Sums s;
  s.jtj.assign(9 * P, 0.0);
  s.jtr.assign(3 * P, 0.0);
  s.plane_loss.assign(P, 0.0);
  s.plane_pixels.assign(P, 0);
  for (size_t a = 0; a < train.size(); ++a)
    for (int b : partners[a]) {
      const size_t bi = size_t(std::find(train.begin(), train.end(), b) - train.begin());
      const auto t = mv.evaluate(train[a], b, ids[a], p, &ids[bi], &frame);
      s.loss += t.loss * double(t.pixels);
      s.pixels += t.pixels;
      for (size_t k = 0; k < s.jtj.size(); ++k) s.jtj[k] += t.jtj[k];
      for (size_t k = 0; k < s.jtr.size(); ++k) s.jtr[k] += t.jtr[k];
      for (size_t k = 0; k < P; ++k)
        s.plane_loss[k] += t.plane_loss[k], s.plane_pixels[k] += t.plane_pixels[k];
    }
  return s;
}

// Front ids of views `which`, with the pixels whose ray hits their plane outside its footprint set to -1,
// marked for the term.
std::vector<MultiViewConsistency::ViewIds> masked_ids(vk::Context& ctx, const RefineViews& views,
                                                      const std::vector<int>& which, const PlaneParams& p,
                                                      float tau, const MultiViewConsistency& mv,
                                                      const std::vector<PlaneFootprint>* footprints) {
  const size_t per = size_t(views.height * views.width);
  auto ids = split_views(front_ids(ctx, views, which, p, tau), which.size(), per);
  const auto marked = [&] {
    std::vector<MultiViewConsistency::ViewIds> out;
    for (auto& id : ids) out.push_back(mv.view_ids(std::move(id)));
    return out;
  };
  if (!footprints) return marked();
  for (size_t k = 0; k < which.size(); ++k) {
    const float* K = &views.intrinsics[size_t(4 * which[k])];
    const float* m = &views.poses[size_t(16 * which[k])];
    Eigen::Matrix3d R;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R(r, c) = m[4 * r + c];
    const Eigen::Vector3d o(m[3], m[7], m[11]);
    for (int64_t y = 0; y < views.height; ++y)
      for (int64_t x = 0; x < views.width; ++x) {
        int32_t& id = ids[k][size_t(y * views.width + x)];
        if (id < 0 || id >= int32_t(p.planes()) || (*footprints)[size_t(id)].loops.empty()) continue;
        const PlaneFootprint& f = (*footprints)[size_t(id)];
        const size_t i = size_t(id);
        const Eigen::Vector3d n(p.normals[3 * i], p.normals[3 * i + 1], p.normals[3 * i + 2]);
        const Eigen::Vector3d dir =
            R * Eigen::Vector3d((double(x) - K[2]) / K[0], (double(y) - K[3]) / K[1], 1.0);
        const double den = n.dot(dir);
        if (std::abs(den) < 1e-9) continue;
        const Eigen::Vector3d X = o - (n.dot(o) + p.offsets[i]) / den * dir;
        const Eigen::Vector2d q(f.u.dot(X - f.origin), f.v.dot(X - f.origin));
        // The loops are a union: inside any one of them is inside the plane.
        if (std::none_of(f.loops.begin(), f.loops.end(), [&](const auto& l) { return inside_polygon(l, q); }))
          id = -1;
      }
  }
  return marked();
}

}  // namespace

std::vector<PlaneFootprint> plane_footprints(const PlaneSet& set, const PlaneParams& p) {
  std::vector<PlaneFootprint> out(size_t(p.planes()));
  for (size_t i = 0; i < out.size(); ++i) {
    PlaneFootprint& f = out[i];
    f.origin = Eigen::Vector3d(p.centres[3 * i], p.centres[3 * i + 1], p.centres[3 * i + 2]);
    const Eigen::Vector3d n(p.normals[3 * i], p.normals[3 * i + 1], p.normals[3 * i + 2]);
    f.u = Eigen::Vector3d(p.axes[3 * i], p.axes[3 * i + 1], p.axes[3 * i + 2]);
    f.v = n.cross(f.u);
    for (const Plane& q : set.planes) {
      if (q.id != p.ids[i]) continue;
      for (const auto& loop : q.polygons) {
        if (loop.size() < 3) continue;
        f.loops.emplace_back();
        for (const Eigen::Vector3d& X : loop)
          f.loops.back().push_back({f.u.dot(X - f.origin), f.v.dot(X - f.origin)});
      }
    }
  }
  return out;
}

std::vector<int32_t> front_ids(vk::Context& ctx, const RefineViews& views, const std::vector<int>& which,
                               const PlaneParams& p, float tau) {
  const ops::RasterPlanes planes = upload_plane_params(ctx, p);
  std::vector<int32_t> out;
  // Four views per dispatch bounds the colour buffer the rasterizer needs beside the ids.
  for (size_t first = 0; first < which.size(); first += 4) {
    const std::vector<int> part(which.begin() + std::ptrdiff_t(first),
                                which.begin() + std::ptrdiff_t(std::min(which.size(), first + 4)));
    const int64_t V = int64_t(part.size());
    const Tensor colour = Tensor::empty(ctx, {V, views.height, views.width, 3}, DType::f32, "align.colour");
    const Tensor id = Tensor::empty(ctx, {V, views.height, views.width}, DType::i32, "align.front_id");
    vk::Recorder rec(ctx);
    ops::plane_raster(rec, views.cameras(ctx, part), planes, {colour, {}, id}, {.tau = tau});
    rec.submit_and_wait();
    const auto ids = id.download<int32_t>();
    out.insert(out.end(), ids.begin(), ids.end());
  }
  return out;
}

std::vector<std::vector<int>> choose_partners(vk::Context& ctx, const RefineViews& views,
                                              const std::vector<int>& train, const PlaneParams& p,
                                              const MultiViewConsistency& mv, const MultiViewAlignOptions& o,
                                              const std::vector<PlaneFootprint>* footprints) {
  const size_t n = train.size();
  const auto id = masked_ids(ctx, views, train, p, o.tau, mv, footprints);
  std::vector<std::vector<int>> out(n);
  for (size_t a = 0; a < n; ++a) {
    std::vector<std::pair<double, int>> score;
    for (size_t b = 0; b < n; ++b) {
      if (b == a) continue;
      const double baseline =
          std::min((camera_centre(views, train[a]) - camera_centre(views, train[b])).norm(), o.max_baseline);
      const int64_t seen = mv.evaluate(train[a], train[b], id[a], p, &id[b]).pixels;
      score.push_back({-double(seen) * baseline, train[b]});
    }
    std::sort(score.begin(), score.end());
    for (size_t k = 0; k < score.size() && int(k) < std::max(1, o.partners); ++k)
      out[a].push_back(score[k].second);
  }
  return out;
}

MultiViewAlignResult align_planes_multiview(vk::Context& ctx, const RefineViews& views,
                                            const std::vector<int>& train,
                                            const std::vector<std::vector<int>>& partners,
                                            const MultiViewConsistency& mv, const MultiViewAlignOptions& o,
                                            PlaneParams& p, std::ostream& progress,
                                            const std::vector<PlaneFootprint>* footprints) {
  MultiViewAlignResult res;
  const size_t P = size_t(p.planes());
  const double max_turn = o.max_turn_deg * std::numbers::pi / 180;
  const double max_total_turn = o.max_total_turn_deg * std::numbers::pi / 180;
  // Each plane as θ = (α, β, γ) from its start: n = (n0 + α e1 + β e2) / |…|, h = h0 + γ about the
  // pivot c (its start centre), with a Gaussian prior on θ of the detector's accuracy.
  std::vector<Eigen::Vector3d> n0(P), e1(P), e2(P), c(P);
  std::vector<double> h0(P);
  std::vector<Eigen::Vector3d> theta(P, Eigen::Vector3d::Zero());
  for (size_t i = 0; i < P; ++i) {
    n0[i] = Eigen::Vector3d(p.normals[3 * i], p.normals[3 * i + 1], p.normals[3 * i + 2]);
    c[i] = Eigen::Vector3d(p.centres[3 * i], p.centres[3 * i + 1], p.centres[3 * i + 2]);
    std::tie(e1[i], e2[i]) = plane_basis(n0[i]);
    h0[i] = n0[i].dot(c[i]) + p.offsets[i];
  }
  const double prior_turn = o.prior_turn_deg * std::numbers::pi / 180;
  const Eigen::Vector3d prior(1 / (prior_turn * prior_turn), 1 / (prior_turn * prior_turn),
                              1 / (o.prior_shift * o.prior_shift));
  std::vector<double> frame(9 * P), lambda(P, o.damping);
  const auto set_plane = [&](size_t i) {
    const Eigen::Vector3d nv = (n0[i] + theta[i][0] * e1[i] + theta[i][1] * e2[i]).normalized();
    for (int j = 0; j < 3; ++j) p.normals[3 * i + size_t(j)] = float(nv[j]);
    p.offsets[i] = float(h0[i] + theta[i][2] - nv.dot(c[i]));
  };
  for (int it = 0; it < o.iterations; ++it) {
    for (size_t i = 0; i < P; ++i) {
      const Eigen::Vector3d m = n0[i] + theta[i][0] * e1[i] + theta[i][1] * e2[i];
      const double len = m.norm();
      const Eigen::Vector3d nv = m / len;
      const Eigen::Vector3d da = (e1[i] - nv * nv.dot(e1[i])) / len, db = (e2[i] - nv * nv.dot(e2[i])) / len;
      for (int j = 0; j < 3; ++j)
        frame[9 * i + size_t(j)] = c[i][j], frame[9 * i + 3 + size_t(j)] = da[j],
                      frame[9 * i + 6 + size_t(j)] = db[j];
    }
    const auto ids = masked_ids(ctx, views, train, p, o.tau, mv, footprints);
    const Sums now = accumulate(train, partners, mv, ids, p, frame);
    res.loss.push_back(now.loss / double(std::max<int64_t>(1, now.pixels)));
    // The data term as a likelihood: the residual variance is the plane's own mean loss (at least the
    // whole set's and a floor for 8-bit, resampled frames), so a plane whose pixels disagree whatever
    // the geometry (recesses behind a convex boundary, view-dependent light) trusts them less;
    // neighbouring pixels count as one per blurred footprint (they are not independent).
    const double global = std::max(res.loss.back() / 3, o.min_noise);
    std::vector<double> noise(P), energy(P);
    const std::vector<Eigen::Vector3d> theta_now = theta;
    for (size_t i = 0; i < P; ++i) {
      const double own =
          now.plane_pixels[i] > 0 ? now.plane_loss[i] / (3.0 * double(now.plane_pixels[i])) : 0;
      noise[i] = std::max(global, own) * o.correlated_pixels;
      energy[i] = 0.5 * now.plane_loss[i] / noise[i] + 0.5 * theta[i].dot(prior.cwiseProduct(theta[i]));
      Eigen::Matrix3d H =
          Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(&now.jtj[9 * i]) / noise[i];
      Eigen::Vector3d g = Eigen::Vector3d(now.jtr[3 * i], now.jtr[3 * i + 1], now.jtr[3 * i + 2]) / noise[i];
      H.diagonal() += prior;
      H.diagonal() *= 1 + lambda[i];
      g += prior.cwiseProduct(theta[i]);
      Eigen::Vector3d delta = -H.ldlt().solve(g);
      if (!delta.allFinite()) continue;
      // Trust region: the tilt and the shift capped, the direction kept.
      const double turn = delta.head<2>().norm();
      if (turn > max_turn) delta.head<2>() *= max_turn / turn;
      delta[2] = std::clamp(delta[2], -o.max_shift, o.max_shift);
      theta[i] += delta;
      set_plane(i);
    }
    // Levenberg-Marquardt: each plane's step is kept only where it lowers that plane's energy (its
    // pixels' robust loss, same front ids, plus the prior) and its tilt stays within the bound;
    // otherwise it is undone and damped harder. A pixel the step loses (its warp now falls on another
    // plane or off the partner) counts as a gross mismatch, or a plane could shed its hardest pixels.
    const Sums next = accumulate(train, partners, mv, ids, p, frame);
    const double lost =
        mv.options().robust_scale * std::log1p(o.lost_pixel_residual / mv.options().robust_scale);
    int moved = 0;
    for (size_t i = 0; i < P; ++i) {
      if (theta[i] == theta_now[i]) continue;
      const double data = next.plane_loss[i] +
                          lost * double(std::max<int64_t>(0, now.plane_pixels[i] - next.plane_pixels[i]));
      const double e = 0.5 * data / noise[i] + 0.5 * theta[i].dot(prior.cwiseProduct(theta[i]));
      const bool within = theta[i].head<2>().norm() <= max_total_turn;
      if (next.plane_pixels[i] > 0 && e < energy[i] && within) {
        lambda[i] = std::max(lambda[i] / 3, 1e-4);
        ++moved;
      } else {
        lambda[i] = std::min(lambda[i] * 10, 1e6);
        theta[i] = theta_now[i];
        set_plane(i);
      }
    }
    project_plane_params(p);
    ++res.iterations;
    progress << "refine: multi-view alignment " << it + 1 << "/" << o.iterations << "  robust loss "
             << res.loss.back() << "  (" << now.pixels << " pixel pairs, " << moved << " planes moved)\n";
  }
  return res;
}

}  // namespace uniplane::host
