#include "host/refine/plane_mlp.h"

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <string>

#include "engine/nn/functional.h"
#include "engine/nn/functional_rows.h"
#include "engine/nn/functional_sparse.h"
#include "engine/nn/optimizer.h"
#include "engine/util/error.h"
#include "engine/vk/recorder.h"

namespace uniplane::host {

namespace {

std::vector<int64_t> trunk_widths(int64_t in, const PlaneMlpShape& s, int64_t out) {
  std::vector<int64_t> w{in};
  for (int64_t l = 0; l < s.layers; ++l) w.push_back(s.hidden);
  w.push_back(out);
  return w;
}

int64_t colour_inputs(const PlaneMlpShape& s) {
  return 2 * s.colour_freqs + s.radius_freqs;
}

void push_angle_features(std::vector<float>& out, double theta, int64_t freqs) {
  for (int64_t k = 1; k <= freqs; ++k) {
    out.push_back(float(std::cos(double(k) * theta)));
    out.push_back(float(std::sin(double(k) * theta)));
  }
}

double rms(const std::vector<float>& a, const std::vector<float>& b, size_t begin, size_t end) {
  double s = 0;
  for (size_t i = begin; i < end; ++i) s += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
  return std::sqrt(s / double(std::max<size_t>(1, end - begin)));
}

// Ridge least squares of every plane's head: rows x (n, d) shared, targets y (planes, n).
std::vector<float> ridge_heads(const std::vector<float>& x, int64_t n, int64_t d, const std::vector<float>& y,
                               int64_t planes, double ridge) {
  Eigen::MatrixXd X(n, d);
  for (int64_t i = 0; i < n; ++i)
    for (int64_t j = 0; j < d; ++j) X(i, j) = x[size_t(i * d + j)];
  Eigen::MatrixXd A = X.transpose() * X;
  const double lambda = ridge * std::max(A.diagonal().mean(), 1e-12);
  A.diagonal().array() += lambda;
  const Eigen::LDLT<Eigen::MatrixXd> solver(A);
  std::vector<float> heads;
  for (int64_t p = 0; p < planes; ++p) {
    Eigen::VectorXd t(n);
    for (int64_t i = 0; i < n; ++i) t[i] = y[size_t(p * n + i)];
    const Eigen::VectorXd w = solver.solve(X.transpose() * t);
    for (int64_t j = 0; j < d; ++j) heads.push_back(float(w[j]));
  }
  return heads;
}

}  // namespace

std::vector<float> boundary_features(int64_t bins, int64_t freqs) {
  std::vector<float> f;
  for (int64_t k = 0; k < bins; ++k)
    push_angle_features(f, 2 * std::numbers::pi * double(k) / double(bins), freqs);
  return f;
}

std::vector<float> texel_features(int64_t angles, int64_t rings, int64_t freqs, int64_t radius_freqs) {
  std::vector<float> f;
  for (int64_t t = 0; t < angles; ++t)
    for (int64_t j = 0; j < rings; ++j) {
      push_angle_features(f, 2 * std::numbers::pi * double(t) / double(angles), freqs);
      const double s = rings > 1 ? double(j) / double(rings - 1) : 0.0;
      for (int64_t k = 1; k <= radius_freqs; ++k)
        f.push_back(float(std::cos(double(k) * std::numbers::pi * s)));
    }
  return f;
}

PlaneMlp::PlaneMlp(vk::Context& ctx, int64_t planes, const PlaneModelShape& model, const PlaneMlpShape& shape)
    : planes_(planes), model_(model), shape_(shape) {
  if (planes < 1 || shape.boundary_freqs < 1 || shape.colour_freqs < 1 || shape.radius_freqs < 0 ||
      shape.hidden < 1 || shape.layers < 0 || shape.basis < 1)
    throw Error("plane MLP: planes, frequencies (F >= 1, F_r >= 0), width and basis must be positive");
  const int64_t K = model.bins, TR = model.tex_angles * model.tex_rings;
  const int64_t fb = 2 * shape.boundary_freqs, fc = colour_inputs(shape);
  boundary_trunk_ = &add_module<nn::Mlp>("boundary_trunk", trunk_widths(fb, shape, shape.basis),
                                         ops::Activation::tanh, ops::Activation::tanh);
  colour_trunk_ = &add_module<nn::Mlp>("colour_trunk", trunk_widths(fc, shape, 3 * shape.basis),
                                       ops::Activation::tanh, ops::Activation::tanh);
  boundary_head_ = &add_parameter("boundary_head", {planes, shape.basis + fb + 1}, nn::Init::zeros(), false);
  colour_head_ =
      &add_parameter("colour_head", {planes, shape.basis + 3 * (fc + 1)}, nn::Init::zeros(), false);
  const std::vector<float> theta = boundary_features(K, shape.boundary_freqs);
  const std::vector<float> texel =
      texel_features(model.tex_angles, model.tex_rings, shape.colour_freqs, shape.radius_freqs);
  theta_in_ = Tensor::from(ctx, {K, fb}, theta, "plane_mlp.theta_features");
  texel_in_ = Tensor::from(ctx, {TR, fc}, texel, "plane_mlp.texel_features");
  std::vector<float> bskip;
  for (int64_t k = 0; k < K; ++k) {
    bskip.insert(bskip.end(), theta.begin() + k * fb, theta.begin() + (k + 1) * fb);
    bskip.push_back(1.0f);
  }
  boundary_skip_ = Tensor::from(ctx, {K, fb + 1}, bskip, "plane_mlp.boundary_skip");
  std::vector<float> cskip(size_t(TR * 3 * 3 * (fc + 1)), 0.0f);
  for (int64_t t = 0; t < TR; ++t)
    for (int64_t ch = 0; ch < 3; ++ch) {
      float* row = &cskip[size_t((t * 3 + ch) * 3 * (fc + 1) + ch * (fc + 1))];
      for (int64_t j = 0; j < fc; ++j) row[j] = texel[size_t(t * fc + j)];
      row[fc] = 1.0f;
    }
  colour_skip_ = Tensor::from(ctx, {TR * 3, 3 * (fc + 1)}, cskip, "plane_mlp.colour_skip");
}

PlaneMlp::HeadInputs PlaneMlp::head_inputs(vk::Recorder& rec, nn::Tape* tape) const {
  const int64_t TR = model_.tex_angles * model_.tex_rings;
  const Tensor gb = boundary_trunk_->forward(rec, theta_in_, tape);
  const Tensor gc = colour_trunk_->forward(rec, texel_in_, tape).reshape({TR * 3, shape_.basis});
  return {nn::concat_columns(rec, tape, gb, boundary_skip_), nn::concat_columns(rec, tape, gc, colour_skip_)};
}

PlaneMlp::Fields PlaneMlp::forward(vk::Recorder& rec, nn::Tape* tape) const {
  const HeadInputs x = head_inputs(rec, tape);
  const Tensor radii = nn::matmul_nt(rec, tape, boundary_head_->value, x.boundary);
  const Tensor colours = nn::matmul_nt(rec, tape, colour_head_->value, x.colour);
  return {radii, colours.reshape({planes_, model_.tex_angles, model_.tex_rings, 3})};
}

void read_plane_mlp(vk::Context& ctx, const PlaneMlp& mlp, PlaneParams& p) {
  vk::Recorder rec(ctx);
  const PlaneMlp::Fields f = mlp.forward(rec, nullptr);
  rec.submit_and_wait();
  p.radii = f.radii.download<float>();
  p.texture = f.colours.download<float>();
}

PlaneMlpFit fit_plane_mlp(vk::Context& ctx, PlaneMlp& mlp, const PlaneParams& p,
                          const PlaneMlpFitOptions& o) {
  if (p.planes() != mlp.planes() || p.shape.bins != mlp.model().bins ||
      p.shape.tex_angles != mlp.model().tex_angles || p.shape.tex_rings != mlp.model().tex_rings)
    throw Error("plane MLP fit: the parameters' plane count or sampling differs from the MLP's");
  const int64_t P = p.planes(), K = p.shape.bins, TR3 = p.shape.tex_angles * p.shape.tex_rings * 3;
  const int64_t Db = mlp.boundary_head().shape[1], Dc = mlp.colour_head().shape[1];
  PlaneMlpFit fit;
  const auto measure = [&](double& r_rms, double& c_rms) {
    PlaneParams q = p;
    read_plane_mlp(ctx, mlp, q);
    r_rms = rms(q.radii, p.radii, 0, p.radii.size());
    c_rms = rms(q.texture, p.texture, 0, p.texture.size());
  };
  // The heads by least squares on the trunks' features as they are.
  {
    vk::Recorder rec(ctx);
    const PlaneMlp::HeadInputs x = mlp.head_inputs(rec, nullptr);
    rec.submit_and_wait();
    mlp.boundary_head().value.upload(ridge_heads(x.boundary.download<float>(), K, Db, p.radii, P, o.ridge));
    mlp.colour_head().value.upload(ridge_heads(x.colour.download<float>(), TR3, Dc, p.texture, P, o.ridge));
    mlp.arena().touch();
  }
  measure(fit.radius_rms_lsq, fit.colour_rms_lsq);
  if (o.steps > 0) {
    // Radii relative to their mean size, so both terms weigh alike whatever the room's scale.
    double mean_r = 0;
    for (float r : p.radii) mean_r += r;
    mean_r = std::max(mean_r / double(p.radii.size()), 1e-3);
    const Tensor target_r = Tensor::from(ctx, {P, K}, p.radii, "plane_mlp.target_radii");
    const Tensor target_c = Tensor::from(ctx, {P, p.shape.tex_angles, p.shape.tex_rings, 3}, p.texture,
                                         "plane_mlp.target_texture");
    nn::AdamW adam(mlp.arena(), {.weight_decay = 0});
    for (int step = 0; step < o.steps; ++step) {
      nn::Tape tape(ctx);
      tape.track(mlp.arena());
      vk::Recorder rec(ctx);
      mlp.zero_grad(rec);
      const PlaneMlp::Fields f = mlp.forward(rec, &tape);
      const Tensor loss_r = nn::mse_loss(rec, &tape, f.radii, target_r);
      const Tensor lc = nn::mse_loss(rec, &tape, f.colours, target_c);
      const Tensor loss = nn::weighted_sum(rec, &tape, loss_r, float(1.0 / (mean_r * mean_r)), lc, 1.0f);
      tape.backward(rec, loss);
      // Cosine decay to a tenth.
      const double decay = 0.1 + 0.45 * (1 + std::cos(std::numbers::pi * double(step) / double(o.steps)));
      adam.step(rec, o.lr * decay);
      rec.submit_and_wait();
    }
  }
  measure(fit.radius_rms, fit.colour_rms);
  return fit;
}

}  // namespace uniplane::host
