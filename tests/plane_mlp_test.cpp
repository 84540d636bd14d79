// The plane model's neural fields (host/refine/plane_mlp.h): the device fields against the double
// reference (tests/reference/plane_mlp) on random weights with odd sizes; the gradient of a loss of the
// fields against central finite differences of the reference at every weight; the chain from the
// rasterizer's dL/dradii, dL/dcolours into every weight; and the fit to a plane's boundary and texture.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/nn/functional.h"
#include "engine/nn/functional_raster.h"
#include "engine/nn/rng.h"
#include "engine/vk/recorder.h"
#include "host/refine/plane_mlp.h"
#include "tests/reference/losses.h"
#include "tests/reference/plane_mlp.h"
#include "tests/support/random_vectors.h"
#include "tests/support/test_device.h"

namespace uniplane::host {
namespace {

class PlaneMlpTest : public test::VkTest {};

// Odd sizes everywhere: 3 planes, 13 bins, a 5 x 3 texture, 7-wide trunks of 2 layers, 5 basis functions.
const PlaneModelShape kModel{13, 5, 3};
const PlaneMlpShape kShape{
    .boundary_freqs = 4, .colour_freqs = 3, .radius_freqs = 2, .hidden = 7, .layers = 2, .basis = 5};

ref::MlpLayer layer_of(const nn::Linear& l) {
  ref::MlpLayer r;
  r.w = test::widen(l.weight().value.download<float>());
  r.b = test::widen(l.bias()->value.download<float>());
  r.in = l.in_features();
  r.out = l.out_features();
  r.act = l.activation();
  return r;
}

ref::PlaneMlpRef reference_of(const PlaneMlp& m) {
  ref::PlaneMlpRef r;
  r.planes = m.planes();
  r.bins = m.model().bins;
  r.tex_angles = m.model().tex_angles;
  r.tex_rings = m.model().tex_rings;
  r.boundary_freqs = m.shape().boundary_freqs;
  r.colour_freqs = m.shape().colour_freqs;
  r.radius_freqs = m.shape().radius_freqs;
  r.basis = m.shape().basis;
  for (const nn::Linear* l : m.boundary_trunk().layers()) r.boundary_trunk.push_back(layer_of(*l));
  for (const nn::Linear* l : m.colour_trunk().layers()) r.colour_trunk.push_back(layer_of(*l));
  r.boundary_head = test::widen(m.boundary_head().value.download<float>());
  r.colour_head = test::widen(m.colour_head().value.download<float>());
  return r;
}

// Every weight of the reference, in the order of every_parameter below.
std::vector<std::vector<double>*> reference_weights(ref::PlaneMlpRef& r) {
  std::vector<std::vector<double>*> w{&r.boundary_head, &r.colour_head};
  for (auto* trunk : {&r.boundary_trunk, &r.colour_trunk})
    for (auto& l : *trunk) {
      w.push_back(&l.w);
      w.push_back(&l.b);
    }
  return w;
}
std::vector<const nn::Parameter*> every_parameter(const PlaneMlp& m) {
  std::vector<const nn::Parameter*> p{&m.boundary_head(), &m.colour_head()};
  for (const nn::Mlp* trunk : {&m.boundary_trunk(), &m.colour_trunk()})
    for (const nn::Linear* l : trunk->layers()) {
      p.push_back(&l->weight());
      p.push_back(l->bias());
    }
  return p;
}

// A materialised MLP with random heads (the trunks keep their seeded initialisation).
std::unique_ptr<PlaneMlp> random_mlp(vk::Context& ctx, uint64_t seed) {
  auto m = std::make_unique<PlaneMlp>(ctx, 3, kModel, kShape);
  m->materialize(ctx, seed);
  nn::Rng rng(seed, "heads");
  m->boundary_head().value.upload(test::random_floats(rng, size_t(m->boundary_head().numel()), -0.5, 0.5));
  m->colour_head().value.upload(test::random_floats(rng, size_t(m->colour_head().numel()), -0.5, 0.5));
  m->arena().touch();
  return m;
}

TEST_F(PlaneMlpTest, FieldsMatchTheReference) {
  for (const uint64_t seed : {11u, 12u}) {
    const auto m = random_mlp(ctx(), seed);
    vk::Recorder rec(ctx());
    const PlaneMlp::Fields f = m->forward(rec, nullptr);
    rec.submit_and_wait();
    ASSERT_EQ(f.radii.shape(), (Shape{3, 13}));
    ASSERT_EQ(f.colours.shape(), (Shape{3, 5, 3, 3}));
    const ref::PlaneMlpFields want = ref::plane_mlp(reference_of(*m));
    const auto radii = f.radii.download<float>(), colours = f.colours.download<float>();
    for (size_t i = 0; i < radii.size(); ++i) EXPECT_NEAR(radii[i], want.radii[i], 2e-5) << "radius " << i;
    for (size_t i = 0; i < colours.size(); ++i)
      EXPECT_NEAR(colours[i], want.colours[i], 2e-5) << "colour " << i;
  }
}

// L = wr · mean((radii - a)^2) + mean((colours - b)^2), on the device through the tape and in double.
TEST_F(PlaneMlpTest, GradientOfEveryWeightMatchesCentralDifferences) {
  const auto m = random_mlp(ctx(), 21);
  nn::Rng rng(21, "targets");
  const auto a = test::random_floats(rng, 3 * 13, -1, 1), b = test::random_floats(rng, 3 * 5 * 3 * 3, 0, 1);
  const float wr = 0.7f;
  nn::Tape tape(ctx());
  tape.track(m->arena());
  vk::Recorder rec(ctx());
  m->zero_grad(rec);
  const PlaneMlp::Fields f = m->forward(rec, &tape);
  const Tensor lr = nn::mse_loss(rec, &tape, f.radii, Tensor::from(ctx(), {3, 13}, a, "a"));
  const Tensor lc = nn::mse_loss(rec, &tape, f.colours, Tensor::from(ctx(), {3, 5, 3, 3}, b, "b"));
  const Tensor loss = nn::weighted_sum(rec, &tape, lr, wr, lc, 1.0f);
  tape.backward(rec, loss);
  rec.submit_and_wait();

  ref::PlaneMlpRef r = reference_of(*m);
  const auto ref_loss = [&]() {
    const ref::PlaneMlpFields x = ref::plane_mlp(r);
    double sr = 0, sc = 0;
    for (size_t i = 0; i < a.size(); ++i) sr += (x.radii[i] - a[i]) * (x.radii[i] - a[i]);
    for (size_t i = 0; i < b.size(); ++i) sc += (x.colours[i] - b[i]) * (x.colours[i] - b[i]);
    return wr * sr / double(a.size()) + sc / double(b.size());
  };
  EXPECT_NEAR(loss.download<float>()[0], ref_loss(), 1e-5);
  const auto weights = reference_weights(r);
  const auto params = every_parameter(*m);
  ASSERT_EQ(weights.size(), params.size());
  size_t checked = 0;
  for (size_t p = 0; p < params.size(); ++p) {
    const auto g = params[p]->grad.download<float>();
    ASSERT_EQ(g.size(), weights[p]->size()) << params[p]->name;
    const std::vector<double> fd = ref::central_difference_in_place(*weights[p], 1e-6, ref_loss);
    const double scale = test::max_abs(fd);
    for (size_t i = 0; i < g.size(); ++i, ++checked)
      EXPECT_NEAR(g[i], fd[i], 1e-4 * scale + 1e-6) << params[p]->name << "[" << i << "]";
  }
  EXPECT_GT(checked, 400u);
}

// The rasterizer's dL/dradii and dL/dcolours (a render of two planes against a random image) reach every
// MLP weight as the vector-Jacobian product of the reference fields.
TEST_F(PlaneMlpTest, RasterGradientsChainIntoEveryWeight) {
  const PlaneModelShape model{16, 7, 3};
  const PlaneMlpShape shape{
      .boundary_freqs = 3, .colour_freqs = 2, .radius_freqs = 1, .hidden = 5, .layers = 1, .basis = 3};
  PlaneMlp m(ctx(), 2, model, shape);
  m.materialize(ctx(), 5);
  // Two facing discs (radius ~0.6 m) at z = 2 and 2.5 and a grey-ish texture.
  PlaneParams p;
  p.shape = model;
  p.ids = {0, 1};
  p.normals = {0, 0, -1, 0, 0, -1};
  p.offsets = {2, 2.5};
  p.centres = {0.1f, 0, 2, -0.2f, 0.1f, 2.5};
  p.axes = {1, 0, 0, 0, 1, 0};
  p.texture_radius = {0.8f, 0.8f};
  for (int64_t k = 0; k < 2 * model.bins; ++k)
    p.radii.push_back(float(0.5 + 0.1 * std::cos(0.7 * double(k))));
  nn::Rng rng(5, "texture");
  p.texture = test::random_floats(rng, size_t(2 * 7 * 3 * 3), 0.2, 0.8);
  fit_plane_mlp(ctx(), m, p, {.steps = 0});

  const int64_t H = 19, W = 23;
  const Tensor intr = Tensor::from(ctx(), {1, 4}, std::vector<float>{20, 20, 11, 9}, "intr");
  const Tensor pose = Tensor::from(
      ctx(), {1, 4, 4}, std::vector<float>{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}, "pose");
  const ops::RasterCameras cam{intr, pose, H, W};
  const ops::RasterPlanes geo = upload_plane_params(ctx(), p);
  const Tensor target =
      Tensor::from(ctx(), {1, H, W, 3}, test::random_floats(rng, size_t(H * W * 3), 0, 1), "target");
  nn::Tape tape(ctx());
  tape.track(m.arena());
  vk::Recorder rec(ctx());
  m.zero_grad(rec);
  const PlaneMlp::Fields f = m.forward(rec, &tape);
  ops::RasterPlanes planes = geo;
  planes.radii = f.radii;
  planes.colours = f.colours;
  const nn::RasterRender out = nn::plane_raster(rec, &tape, cam, planes, {.tau = 0.05f});
  const Tensor loss = nn::mse_loss(rec, &tape, out.colour, target);
  tape.backward(rec, loss);
  rec.submit_and_wait();
  const auto dr = tape.find_grad(f.radii)->download<float>();
  const auto dc = tape.find_grad(f.colours)->download<float>();
  ASSERT_GT(test::max_abs(test::widen(dr)), 0.0);

  ref::PlaneMlpRef r = reference_of(m);
  const auto vjp = [&]() {
    const ref::PlaneMlpFields x = ref::plane_mlp(r);
    double s = 0;
    for (size_t i = 0; i < dr.size(); ++i) s += dr[i] * x.radii[i];
    for (size_t i = 0; i < dc.size(); ++i) s += dc[i] * x.colours[i];
    return s;
  };
  const auto weights = reference_weights(r);
  const auto params = every_parameter(m);
  for (size_t q = 0; q < params.size(); ++q) {
    const auto g = params[q]->grad.download<float>();
    const std::vector<double> fd = ref::central_difference_in_place(*weights[q], 1e-6, vjp);
    const double scale = test::max_abs(fd);
    EXPECT_GT(scale, 0.0) << params[q]->name << " gets no gradient";
    for (size_t i = 0; i < g.size(); ++i)
      EXPECT_NEAR(g[i], fd[i], 1e-4 * scale + 1e-7) << params[q]->name << "[" << i << "]";
  }
}

// A 2 m x 1 m rectangle's radii about its centre and a two-colour texture: least squares alone gets the
// band-limited part, Adam on every weight brings the radius error down further.
TEST_F(PlaneMlpTest, FitsABoundaryAndATexture) {
  const PlaneModelShape model{64, 16, 4};
  PlaneParams p;
  p.shape = model;
  p.ids = {0};
  for (int64_t k = 0; k < model.bins; ++k) {
    const double t = 2 * std::numbers::pi * double(k) / double(model.bins);
    p.radii.push_back(float(
        std::min(1.0 / std::max(std::abs(std::cos(t)), 1e-9), 0.5 / std::max(std::abs(std::sin(t)), 1e-9))));
  }
  for (int64_t t = 0; t < model.tex_angles; ++t)
    for (int64_t j = 0; j < model.tex_rings; ++j)
      for (int c = 0; c < 3; ++c)
        p.texture.push_back(t < model.tex_angles / 2 ? (c == 0 ? 0.9f : 0.1f) : 0.5f);
  PlaneMlp m(ctx(), 1, model, {});
  m.materialize(ctx(), 3);
  const PlaneMlpFit fit = fit_plane_mlp(ctx(), m, p, {.steps = 200});
  EXPECT_LT(fit.radius_rms_lsq, 0.08);
  EXPECT_LT(fit.radius_rms, fit.radius_rms_lsq);
  EXPECT_LT(fit.colour_rms, 0.12);
  PlaneParams q = p;
  read_plane_mlp(ctx(), m, q);
  ASSERT_EQ(q.radii.size(), p.radii.size());
  EXPECT_NEAR(q.radii[0], 1.0, 0.1);   // θ = 0: the short side's middle, 1 m out
  EXPECT_NEAR(q.radii[16], 0.5, 0.1);  // θ = π/2: the long side's middle
}

}  // namespace
}  // namespace uniplane::host
