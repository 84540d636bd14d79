#include "host/refine/refine_planes.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <ostream>
#include <string>

#include "engine/nn/functional.h"
#include "engine/nn/functional_raster.h"
#include "engine/nn/optimizer.h"
#include "engine/nn/tape.h"
#include "engine/util/error.h"
#include "engine/vk/recorder.h"

namespace uniplane::host {

namespace {

// Adam on one host vector (the parameters are a few thousand floats: the update is cheaper on the host
// than a round trip through an arena, and the projection after it needs the host anyway).
struct AdamState {
  std::vector<double> m, v;
  void step(std::vector<float>& x, const std::vector<float>& g, double lr, double b1, double b2, int t) {
    if (m.empty()) m.assign(x.size(), 0.0), v.assign(x.size(), 0.0);
    const double c1 = 1 - std::pow(b1, t), c2 = 1 - std::pow(b2, t);
    for (size_t i = 0; i < x.size(); ++i) {
      m[i] = b1 * m[i] + (1 - b1) * g[i];
      v[i] = b2 * v[i] + (1 - b2) * double(g[i]) * g[i];
      x[i] = float(x[i] - lr * (m[i] / c1) / (std::sqrt(v[i] / c2) + 1e-12));
    }
  }
};

double mean_sq(const std::vector<float>& a, const std::vector<float>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
  return s / double(std::max<size_t>(1, a.size()));
}

// Each texel the mean of the pixels whose front hit falls nearest to it.
void texture_from_frames(vk::Context& ctx, const RefineViews& views, const std::vector<int>& which,
                         PlaneParams& p, float tau) {
  const ops::RasterPlanes planes = upload_plane_params(ctx, p);
  const ops::RasterCameras cam = views.cameras(ctx, which);
  const int64_t V = int64_t(which.size()), H = views.height, W = views.width;
  const Tensor colour = Tensor::empty(ctx, {V, H, W, 3}, DType::f32, "refine.init_colour");
  const Tensor depth = Tensor::empty(ctx, {V, H, W}, DType::f32, "refine.init_depth");
  const Tensor id = Tensor::empty(ctx, {V, H, W}, DType::i32, "refine.init_id");
  vk::Recorder rec(ctx);
  ops::plane_raster(rec, cam, planes, {colour, depth, id}, {.tau = tau});
  rec.submit_and_wait();
  const auto d = depth.download<float>();
  const auto ids = id.download<int32_t>();
  const auto img = views.images_of(which);
  const int64_t T = p.shape.tex_angles, R = p.shape.tex_rings, texels = T * R;
  std::vector<double> sum(size_t(p.planes() * texels * 3), 0.0), count(size_t(p.planes() * texels), 0.0);
  const double two_pi = 2 * std::numbers::pi;
  for (int64_t v = 0; v < V; ++v) {
    const float* k = &views.intrinsics[size_t(4 * which[size_t(v)])];
    const float* m = &views.poses[size_t(16 * which[size_t(v)])];
    for (int64_t y = 0; y < H; ++y)
      for (int64_t x = 0; x < W; ++x) {
        const size_t pix = size_t((v * H + y) * W + x);
        const int i = ids[pix];
        if (i < 0) continue;
        const Eigen::Vector3d dc((double(x) - k[2]) / k[0], (double(y) - k[3]) / k[1], 1.0);
        const Eigen::Vector3d dir(m[0] * dc.x() + m[1] * dc.y() + m[2] * dc.z(),
                                  m[4] * dc.x() + m[5] * dc.y() + m[6] * dc.z(),
                                  m[8] * dc.x() + m[9] * dc.y() + m[10] * dc.z());
        const Eigen::Vector3d pt = Eigen::Vector3d(m[3], m[7], m[11]) + double(d[pix]) * dir;
        const Eigen::Vector3d n(p.normals[size_t(3 * i)], p.normals[size_t(3 * i + 1)],
                                p.normals[size_t(3 * i + 2)]);
        const Eigen::Vector3d u(p.axes[size_t(3 * i)], p.axes[size_t(3 * i + 1)], p.axes[size_t(3 * i + 2)]);
        const Eigen::Vector3d c(p.centres[size_t(3 * i)], p.centres[size_t(3 * i + 1)],
                                p.centres[size_t(3 * i + 2)]);
        const Eigen::Vector3d q = pt - c;
        const double a = q.dot(u), b = q.dot(n.cross(u));
        double th = std::atan2(b, a);
        if (th < 0) th += two_pi;
        const int64_t t = int64_t(std::lround(th * double(T) / two_pi)) % T;
        const int64_t j = std::clamp<int64_t>(
            std::lround(std::hypot(a, b) * double(R - 1) / double(p.texture_radius[size_t(i)])), 0, R - 1);
        const size_t e = size_t(i * texels + t * R + j);
        count[e] += 1;
        for (int ch = 0; ch < 3; ++ch) sum[3 * e + size_t(ch)] += img[3 * pix + size_t(ch)];
      }
  }
  for (int64_t i = 0; i < p.planes(); ++i) {
    double plane_sum[3] = {0, 0, 0}, plane_count = 0;
    for (int64_t t = 0; t < texels; ++t) {
      const size_t e = size_t(i * texels + t);
      plane_count += count[e];
      for (int ch = 0; ch < 3; ++ch) plane_sum[ch] += sum[3 * e + size_t(ch)];
    }
    for (int64_t t = 0; t < texels; ++t) {
      const size_t e = size_t(i * texels + t);
      for (int ch = 0; ch < 3; ++ch) {
        float& out = p.texture[3 * e + size_t(ch)];
        if (count[e] > 0)
          out = float(sum[3 * e + size_t(ch)] / count[e]);
        else if (plane_count > 0)
          out = float(plane_sum[ch] / plane_count);
      }
    }
  }
}

}  // namespace

double psnr(const std::vector<float>& a, const std::vector<float>& b) {
  return 10.0 * std::log10(1.0 / std::max(mean_sq(a, b), 1e-12));
}

std::vector<float> render_views(vk::Context& ctx, const RefineViews& views, const std::vector<int>& which,
                                const PlaneParams& params, const std::array<float, 3>& background, float tau,
                                float depth_softness) {
  const ops::RasterPlanes planes = upload_plane_params(ctx, params);
  std::vector<float> out;
  for (size_t first = 0; first < which.size(); first += 4) {
    const std::vector<int> part(which.begin() + std::ptrdiff_t(first),
                                which.begin() + std::ptrdiff_t(std::min(which.size(), first + 4)));
    const Tensor colour =
        Tensor::empty(ctx, {int64_t(part.size()), views.height, views.width, 3}, DType::f32, "refine.render");
    vk::Recorder rec(ctx);
    ops::plane_raster(rec, views.cameras(ctx, part), planes, {colour, {}, {}},
                      {.tau = tau, .background = background, .depth_softness = depth_softness});
    rec.submit_and_wait();
    const auto c = colour.download<float>();
    out.insert(out.end(), c.begin(), c.end());
  }
  return out;
}

void validate_refine_options(const RefineOptions& o, const std::string& what) {
  if (o.width < 1 || o.frames < 1 || o.holdout_every < 2 || o.batch_views < 1 || o.max_steps < 0 ||
      o.eval_every < 1 || o.patience < 1 || !(o.tau > 0))
    throw Error(
        what +
        ": refine options: width >= 1, frames >= 1, holdout_every >= 2, batch_views >= 1, eval_every >= 1, "
        "patience >= 1 and tau > 0 are required");
  const MultiViewAlignOptions& al = o.multiview_align;
  const MultiViewOptions& mo = o.multiview_options;
  if (al.iterations < 0 || al.partners < 1 || !(al.max_baseline > 0) || !(al.prior_turn_deg > 0) ||
      !(al.prior_shift > 0) || !(al.correlated_pixels > 0) || !(al.min_noise > 0) || !(mo.robust_scale > 0) ||
      mo.edge_margin_px < 0 || !(mo.blur_px >= 0) || !(o.multiview >= 0) || !(o.depth_softness >= 0))
    throw Error(what +
                ": refine options: align iterations >= 0, partners >= 1, a positive baseline cap, prior, "
                "correlated pixels and noise floor, robust scale > 0, edge margin >= 0, blur >= 0 and "
                "multiview weight and depth softness >= 0 are required");
}

RefineResult refine_planes(vk::Context& ctx, const Scene& scene, const PlaneSet& aligned,
                           const RefineOptions& o, std::ostream& progress) {
  validate_refine_options(o, scene.root);
  RefineResult res;
  res.views = load_refine_views(scene, o.frames, o.width);
  const RefineViews& views = res.views;
  for (int v = 0; v < int(views.views()); ++v)
    (v % o.holdout_every == o.holdout_every - 1 ? res.val_views : res.train_views).push_back(v);
  if (res.train_views.empty() || res.val_views.empty())
    throw Error(scene.root + ": refinement needs training and held-out frames (use more frames)");
  PlaneParams p = plane_params_from_set(aligned, o.model, scene.root + " planes");
  // Background: the mean colour of the training frames (what pixels that hit no plane are compared with).
  const auto train_images = views.images_of(res.train_views);
  for (size_t i = 0; i < train_images.size(); ++i) res.background[i % 3] += train_images[i];
  for (float& b : res.background) b /= float(train_images.size() / 3);
  if (o.init_texture_from_frames) texture_from_frames(ctx, views, res.train_views, p, o.tau);
  res.initial = p;
  std::unique_ptr<MultiViewConsistency> multiview;
  std::vector<std::vector<int>> partners_of;
  std::vector<PlaneFootprint> footprints;
  const bool align = o.refine_geometry && o.multiview_align.iterations > 0;
  if ((o.multiview > 0 || align) && res.train_views.size() > 1) {
    multiview = std::make_unique<MultiViewConsistency>(views, o.multiview_options);
    footprints = plane_footprints(aligned, p);
    partners_of = choose_partners(ctx, views, res.train_views, p, *multiview, o.multiview_align, &footprints);
  }
  const auto val_images = views.images_of(res.val_views);
  const auto val_psnr = [&](const PlaneParams& q) {
    return psnr(render_views(ctx, views, res.val_views, q, res.background, o.tau, o.depth_softness),
                val_images);
  };
  res.psnr_before = val_psnr(p);
  res.train_loss_before = mean_sq(
      render_views(ctx, views, res.train_views, p, res.background, o.tau, o.depth_softness), train_images);
  progress << "refine: " << p.planes() << " planes, " << res.train_views.size() << " training + "
           << res.val_views.size() << " held-out frames at " << views.width << "x" << views.height
           << ", held-out PSNR " << res.psnr_before << " dB\n";
  if (multiview && align) {
    res.alignment = align_planes_multiview(ctx, views, res.train_views, partners_of, *multiview,
                                           o.multiview_align, p, progress, &footprints);
    // The texture again, from the frames through the aligned planes.
    if (o.init_texture_from_frames) texture_from_frames(ctx, views, res.train_views, p, o.tau);
    res.psnr_aligned = val_psnr(p);
    progress << "refine: held-out PSNR after the multi-view alignment " << res.psnr_aligned << " dB\n";
  }
  const bool fit_geometry = o.refine_geometry && (o.photometric_geometry || !(multiview && align));
  std::unique_ptr<PlaneMlp> mlp;
  std::unique_ptr<nn::AdamW> mlp_adam;
  if (o.mlp) {
    mlp = std::make_unique<PlaneMlp>(ctx, p.planes(), o.model, o.mlp_shape);
    mlp->materialize(ctx, 1);
    res.mlp_fit = fit_plane_mlp(ctx, *mlp, p, o.mlp_fit);
    read_plane_mlp(ctx, *mlp, p);
    project_plane_params(p);
    res.psnr_mlp_init = val_psnr(p);
    mlp_adam = std::make_unique<nn::AdamW>(mlp->arena(), nn::AdamWOptions{.weight_decay = 0});
    progress << "refine: MLPs fitted to the initial boundary (RMS " << res.mlp_fit.radius_rms
             << " m) and texture (RMS " << res.mlp_fit.colour_rms << "), held-out PSNR " << res.psnr_mlp_init
             << " dB\n";
  }
  double best = o.mlp ? res.psnr_mlp_init : multiview && align ? res.psnr_aligned : res.psnr_before;
  PlaneParams best_p = p;
  int since_best = 0;
  AdamState an, ad, ac, ar, at;
  const std::vector<float> anchor = p.centres;  // the initial centres, about which the planes turn
  const auto start = std::chrono::steady_clock::now();
  size_t cursor = 0;
  int step = 0;
  for (step = 1; step <= o.max_steps; ++step) {
    std::vector<int> batch, partners;
    for (int b = 0; b < o.batch_views; ++b) {
      const size_t at = cursor++ % res.train_views.size();
      batch.push_back(res.train_views[at]);
      if (multiview && o.multiview > 0) {
        const std::vector<int>& mine = partners_of[at];
        partners.push_back(mine[size_t(step / int(res.train_views.size())) % mine.size()]);
      }
    }
    ops::RasterPlanes planes = upload_plane_params(ctx, p);
    const Tensor target = Tensor::from(ctx, {int64_t(batch.size()), views.height, views.width, 3},
                                       views.images_of(batch), "refine.target");
    nn::Tape tape(ctx);
    if (fit_geometry) {
      tape.track(planes.normals);
      tape.track(planes.offsets);
      tape.track(planes.centres);
    }
    vk::Recorder rec(ctx);
    if (mlp) {
      tape.track(mlp->arena());
      mlp->zero_grad(rec);
      const PlaneMlp::Fields f = mlp->forward(rec, &tape);
      planes.radii = f.radii;
      planes.colours = f.colours;
    } else {
      if (o.refine_boundary) tape.track(planes.radii);
      tape.track(planes.colours);
    }
    const nn::RasterRender out =
        nn::plane_raster(rec, &tape, views.cameras(ctx, batch), planes,
                         {.tau = o.tau, .background = res.background, .depth_softness = o.depth_softness});
    const Tensor loss = nn::mse_loss(rec, &tape, out.colour, target);
    tape.backward(rec, loss);
    // Cosine decay of every step size to final_lr_fraction of it over max_steps.
    const double decay =
        o.final_lr_fraction +
        (1 - o.final_lr_fraction) * 0.5 *
            (1 + std::cos(std::numbers::pi * double(step - 1) / double(std::max(1, o.max_steps - 1))));
    if (mlp) mlp_adam->step(rec, decay * o.lr_mlp);
    rec.submit_and_wait();
    const auto grad = [&](const Tensor& t) { return tape.find_grad(t)->download<float>(); };
    if (fit_geometry) {
      // The plane as (n, h) about its initial centre c0: n·(x - c0) + h = 0, h = d + n·c0, so a step of n
      // turns the plane about its own centre instead of about the point nearest the world origin
      // (dL/dn at fixed h = dL/dn - c0 dL/dd).
      std::vector<float> gn = grad(planes.normals), gd = grad(planes.offsets), h(size_t(p.planes()));
      if (multiview && o.multiview > 0) {
        const auto ids = out.front_id.download<int32_t>();
        const auto partner_ids = front_ids(ctx, views, partners, p, o.tau);
        const size_t per = size_t(views.height * views.width);
        const auto slice = [per](const std::vector<int32_t>& all, size_t b) {
          return std::vector<int32_t>(all.begin() + std::ptrdiff_t(per * b),
                                      all.begin() + std::ptrdiff_t(per * (b + 1)));
        };
        for (size_t b = 0; b < batch.size(); ++b) {
          const std::vector<int32_t> id = slice(ids, b), partner_id = slice(partner_ids, b);
          const auto term = multiview->evaluate(batch[b], partners[b], id, p, &partner_id);
          const double w = o.multiview / double(batch.size());
          for (size_t k = 0; k < gn.size(); ++k) gn[k] += float(w * term.dnormals[k]);
          for (size_t k = 0; k < gd.size(); ++k) gd[k] += float(w * term.doffsets[k]);
        }
      }
      for (int64_t i = 0; i < p.planes(); ++i) {
        double nc = 0;
        for (int j = 0; j < 3; ++j) {
          const size_t e = size_t(3 * i + j);
          gn[e] -= anchor[e] * gd[size_t(i)];
          nc += double(p.normals[e]) * anchor[e];
        }
        h[size_t(i)] = float(p.offsets[size_t(i)] + nc);
      }
      an.step(p.normals, gn, decay * o.lr_normal, o.beta1, o.beta2, step);
      ad.step(h, gd, decay * o.lr_offset, o.beta1, o.beta2, step);
      for (int64_t i = 0; i < p.planes(); ++i) {
        double nc = 0;
        for (int j = 0; j < 3; ++j) nc += double(p.normals[size_t(3 * i + j)]) * anchor[size_t(3 * i + j)];
        p.offsets[size_t(i)] = float(h[size_t(i)] - nc);
      }
      ac.step(p.centres, grad(planes.centres), decay * o.lr_centre, o.beta1, o.beta2, step);
    }
    if (o.refine_boundary && !mlp) {
      // The area prior: an inward pull on every radius, area_prior times the radii's mean photometric
      // gradient magnitude, so boundaries that no pixel supports (hidden behind nearer planes, or
      // explained by a texture that copies the neighbour's colour) shrink instead of drifting.
      std::vector<float> g = grad(planes.radii);
      double mean_abs = 0;
      for (float x : g) mean_abs += std::abs(x);
      mean_abs /= double(std::max<size_t>(1, g.size()));
      for (float& x : g) x += float(o.area_prior * mean_abs);
      ar.step(p.radii, g, decay * o.lr_radii, o.beta1, o.beta2, step);
    }
    if (!mlp) at.step(p.texture, grad(planes.colours), decay * o.lr_texture, o.beta1, o.beta2, step);
    const bool eval = step % o.eval_every == 0 || step == o.max_steps;
    if (mlp && eval) read_plane_mlp(ctx, *mlp, p);  // the fields' samples, for the render and the export
    project_plane_params(p);
    if (eval) {
      const double v = val_psnr(p);
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      progress << "refine: step " << step << "/" << o.max_steps << "  train MSE " << loss.download<float>()[0]
               << "  held-out PSNR " << v << " dB (best " << std::max(best, v) << ")  " << secs << " s\n";
      if (v > best) {
        best = v;
        best_p = p;
        res.best_step = step;
        since_best = 0;
      } else if (++since_best >= o.patience) {
        progress << "refine: stopping, no held-out improvement in " << o.patience << " evaluations\n";
        break;
      }
    }
  }
  res.steps = std::min(step, o.max_steps);
  res.refined = best_p;
  res.psnr_after = best;
  res.train_loss_after =
      mean_sq(render_views(ctx, views, res.train_views, best_p, res.background, o.tau, o.depth_softness),
              train_images);
  return res;
}

}  // namespace uniplane::host
