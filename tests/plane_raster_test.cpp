// ops::plane_raster and its backward against the double reference (tests/reference/plane_raster.h) on
// random scenes with fixed seeds: odd image sizes, 1 and 3 views, 1, 5 and 17 planes; a wall, a floor seen
// at grazing angles, a plane behind the cameras, tilted random planes with off-plane centres that occlude
// one another, and background pixels that hit no plane. Gradients of every parameter kind against central
// finite differences of the double reference (ops path and tape path), bit-identical repeats and chunkings,
// accumulation, and refused shapes. The reference applies the coverage floor but culls nothing, so the
// comparisons also check the op's culling of hits beyond reach.
//
// Tolerances. Forward (τ = 0.02): colour atol 1e-4 — float rays and polar coordinates err by ~1e-6 of the
// scene scale (metres), amplified by dα/dr <= 1/(4τ) = 12.5 over a few hits; ids and depths exact / 1e-4
// relative except at pixels the reference marks ambiguous (some α within 1e-3 of 0.5 before the front hit, or
// two hits within 2e-5 relative depth), which must be under 2%. Backward (τ = 0.05, so the sigmoid is smooth
// on the step scale): central differences of the double loss with step 2e-6 (the grazing floor's normal
// has large third derivatives, t ∝ 1/(n·dir), so a larger step's truncation error shows); the float
// gradient, a sum over every pixel, within 3e-4 · max|g| + 1e-4 relative.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "engine/nn/functional_losses.h"
#include "engine/nn/functional_raster.h"
#include "engine/nn/rng.h"
#include "engine/ops/plane_raster.h"
#include "engine/tensor.h"
#include "engine/util/error.h"
#include "engine/vk/recorder.h"
#include "tests/reference/compare.h"
#include "tests/reference/losses.h"
#include "tests/reference/plane_raster.h"
#include "tests/support/random_vectors.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using test::random_floats;
using test::widen;

struct SceneShape {
  int64_t views, height, width, planes, bins;
  int64_t tex_t = 1, tex_r = 1;  // colour texture texels (1, 1: colours (P, 3))
};

struct V3 {
  double x, y, z;
};
V3 operator*(double s, V3 a) {
  return {s * a.x, s * a.y, s * a.z};
}
V3 operator+(V3 a, V3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
double dot(V3 a, V3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
V3 cross(V3 a, V3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
V3 unit(V3 a) {
  return (1.0 / std::sqrt(dot(a, a))) * a;
}

// Host copies (float, as uploaded) of one scene.
struct Scene {
  SceneShape s;
  std::vector<float> intrinsics, poses, normals, offsets, centres, axes, radii, colours, texture_radius;
  ops::PlaneRasterOptions options;
  bool textured() const { return s.tex_t * s.tex_r > 1; }

  ref::RasterScene reference() const {
    ref::RasterScene r;
    r.views = s.views, r.height = s.height, r.width = s.width, r.planes = s.planes, r.bins = s.bins;
    r.intrinsics = widen(intrinsics), r.poses = widen(poses), r.normals = widen(normals);
    r.offsets = widen(offsets), r.centres = widen(centres), r.axes = widen(axes), r.radii = widen(radii);
    r.colours = widen(colours);
    r.tex_t = s.tex_t, r.tex_r = s.tex_r, r.texture_radius = widen(texture_radius);
    r.tau = options.tau, r.near = options.near, r.parallel_eps = options.parallel_eps;
    r.depth_softness = options.depth_softness;
    for (int j = 0; j < 3; ++j) r.background[size_t(j)] = options.background[size_t(j)];
    return r;
  }
};

void push3(std::vector<float>& v, V3 a) {
  v.insert(v.end(), {float(a.x), float(a.y), float(a.z)});
}

// Plane 0 a wall facing the cameras, 1 a floor below them (grazing rays near the horizon), 2 a plane
// behind them (every hit before near), the rest random tilted planes in front with centres up to 5 cm off
// the plane. Views side by side with small yaw and pitch; pinhole with an off-centre principal point.
Scene make_scene(const SceneShape& s, uint64_t seed, float tau) {
  nn::Rng rng(seed);
  Scene sc;
  sc.s = s;
  sc.options.tau = tau;
  sc.options.background = {0.2f, 0.3f, 0.4f};
  for (int64_t v = 0; v < s.views; ++v) {
    const double f = 0.9 * double(s.width);
    sc.intrinsics.insert(sc.intrinsics.end(),
                         {float(f * rng.uniform(0.95, 1.05)), float(f * rng.uniform(0.95, 1.05)),
                          float(0.5 * double(s.width - 1) + 0.3), float(0.5 * double(s.height - 1) - 0.2)});
    const double yaw = rng.uniform(-0.15, 0.15), pitch = rng.uniform(-0.08, 0.08);
    const double cy = std::cos(yaw), sy = std::sin(yaw), cp = std::cos(pitch), sp = std::sin(pitch);
    // R = Ry(yaw) · Rx(pitch)
    const double r[9] = {cy, sy * sp, sy * cp, 0, cp, -sp, -sy, cy * sp, cy * cp};
    const V3 t{0.25 * double(v) - 0.25, rng.uniform(-0.1, 0.1), rng.uniform(-0.2, 0.2)};
    sc.poses.insert(sc.poses.end(),
                    {float(r[0]), float(r[1]), float(r[2]), float(t.x), float(r[3]), float(r[4]), float(r[5]),
                     float(t.y), float(r[6]), float(r[7]), float(r[8]), float(t.z), 0, 0, 0, 1});
  }
  for (int64_t i = 0; i < s.planes; ++i) {
    V3 n, c;
    double base;
    if (i == 0) {
      n = unit({rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), -1});
      c = {rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), 4.0};
      base = 1.3;
    } else if (i == 1) {
      n = unit({0, -1, 0.05});
      c = {0, 0.6, 3.0};
      base = 1.6;
    } else if (i == 2) {
      n = {0, 0, 1};
      c = {0, 0, -2};
      base = 1.0;
    } else {
      n = unit({rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), -1});
      c = {rng.uniform(-1, 1), rng.uniform(-0.6, 0.6), rng.uniform(2, 3.8)};
      base = rng.uniform(0.2, 0.6);
    }
    const V3 on_plane = c;
    if (i >= 3) c = c + rng.uniform(-0.05, 0.05) * n;
    const V3 u = unit(cross(n, unit({rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)})));
    push3(sc.normals, n);
    sc.offsets.push_back(float(-dot(n, on_plane)));
    push3(sc.centres, c);
    push3(sc.axes, u);
    for (int64_t k = 0; k < s.bins; ++k) sc.radii.push_back(float(base * rng.uniform(0.75, 1.25)));
    for (int64_t t = 0; t < s.tex_t * s.tex_r; ++t)
      push3(sc.colours, {rng.uniform(0, 1), rng.uniform(0, 1), rng.uniform(0, 1)});
    // The texture ends inside the boundary's largest radius, so some hits see the clamped last ring.
    sc.texture_radius.push_back(float(base * rng.uniform(0.8, 1.1)));
  }
  return sc;
}

struct DeviceScene {
  ops::RasterCameras cameras;
  ops::RasterPlanes planes;
};

DeviceScene upload(vk::Context& ctx, const Scene& sc) {
  const auto& s = sc.s;
  const uniplane::Shape colour_shape =
      sc.textured() ? uniplane::Shape{s.planes, s.tex_t, s.tex_r, 3} : uniplane::Shape{s.planes, 3};
  return {{Tensor::from(ctx, {s.views, 4}, sc.intrinsics, "intrinsics"),
           Tensor::from(ctx, {s.views, 4, 4}, sc.poses, "cam_to_world"), s.height, s.width},
          {Tensor::from(ctx, {s.planes, 3}, sc.normals, "normals"),
           Tensor::from(ctx, {s.planes}, sc.offsets, "offsets"),
           Tensor::from(ctx, {s.planes, 3}, sc.centres, "centres"),
           Tensor::from(ctx, {s.planes, 3}, sc.axes, "axes"),
           Tensor::from(ctx, {s.planes, s.bins}, sc.radii, "radii"),
           Tensor::from(ctx, colour_shape, sc.colours, "colours"),
           s.tex_r > 1 ? Tensor::from(ctx, {s.planes}, sc.texture_radius, "texture_radius") : Tensor()}};
}

class PlaneRaster : public test::VkTest {};

const std::vector<SceneShape> kForwardShapes = {
    {1, 23, 37, 1, 1}, {3, 23, 37, 5, 8},       {1, 17, 29, 17, 12},        {3, 23, 37, 17, 16},
    {3, 1, 1, 5, 3},   {3, 23, 37, 5, 8, 7, 5}, {1, 17, 29, 17, 12, 16, 1}, {1, 23, 37, 3, 4, 1, 6}};

TEST_F(PlaneRaster, ForwardMatchesReference) {
  uint64_t seed = 1;
  size_t background = 0, occluded = 0, grazing = 0, front = 0;
  for (const auto& s : kForwardShapes) {
    SCOPED_TRACE(::testing::Message()
                 << s.views << " views " << s.width << "x" << s.height << " P" << s.planes << " K" << s.bins);
    const Scene sc = make_scene(s, seed++, 0.02f);
    const DeviceScene d = upload(ctx(), sc);
    const ops::RasterOutputs out{Tensor::empty(ctx(), {s.views, s.height, s.width, 3}, DType::f32, "colour"),
                                 Tensor::empty(ctx(), {s.views, s.height, s.width}, DType::f32, "depth"),
                                 Tensor::empty(ctx(), {s.views, s.height, s.width}, DType::i32, "front_id")};
    vk::Recorder rec(ctx());
    ops::plane_raster(rec, d.cameras, d.planes, out, sc.options);
    rec.submit_and_wait();
    const auto want = ref::plane_raster(sc.reference());
    const auto colour = out.colour.download<float>();
    const auto depth = out.depth.download<float>();
    const auto id = out.front_id.download<int32_t>();
    const size_t pixels = want.depth.size();
    size_t ambiguous = 0;
    std::vector<float> got_c, got_d;
    std::vector<double> want_c, want_d;
    for (size_t i = 0; i < pixels; ++i) {
      if (want.ambiguous[i]) {
        ++ambiguous;
        continue;
      }
      for (size_t j = 0; j < 3; ++j) {
        got_c.push_back(colour[3 * i + j]);
        want_c.push_back(want.colour[3 * i + j]);
      }
      got_d.push_back(depth[i]);
      want_d.push_back(want.depth[i]);
      EXPECT_EQ(id[i], want.front_id[i]) << "pixel " << i;
      background += want.front_id[i] < 0;
      front += want.front_id[i] >= 0;
      occluded += want.covering[i] >= 2;
      grazing += want.front_cos[i] < 0.15;
    }
    EXPECT_LE(double(ambiguous), 0.02 * double(pixels) + 1);
    EXPECT_TRUE(ref::all_close(got_c, want_c, 1e-4, 0));
    EXPECT_TRUE(ref::all_close(got_d, want_d, 0, 1e-4));
  }
  // The scenes exercise what they claim to.
  EXPECT_GT(background, 50u);
  EXPECT_GT(front, 500u);
  EXPECT_GT(occluded, 100u);
  EXPECT_GT(grazing, 20u);
}

// Which tensors of the scene a gradient test perturbs, with their host values.
struct ParamRef {
  const char* name;
  std::vector<float> Scene::*host;
  std::vector<double> ref::RasterScene::*ref;
  Tensor ops::RasterPlanes::*device;
  ops::GradOut ops::PlaneRasterGrads::*grad;
};

const ParamRef kParams[] = {
    {"normals", &Scene::normals, &ref::RasterScene::normals, &ops::RasterPlanes::normals,
     &ops::PlaneRasterGrads::dnormals},
    {"offsets", &Scene::offsets, &ref::RasterScene::offsets, &ops::RasterPlanes::offsets,
     &ops::PlaneRasterGrads::doffsets},
    {"centres", &Scene::centres, &ref::RasterScene::centres, &ops::RasterPlanes::centres,
     &ops::PlaneRasterGrads::dcentres},
    {"axes", &Scene::axes, &ref::RasterScene::axes, &ops::RasterPlanes::axes, &ops::PlaneRasterGrads::daxes},
    {"radii", &Scene::radii, &ref::RasterScene::radii, &ops::RasterPlanes::radii,
     &ops::PlaneRasterGrads::dradii},
    {"colours", &Scene::colours, &ref::RasterScene::colours, &ops::RasterPlanes::colours,
     &ops::PlaneRasterGrads::dcolours},
};

// Central differences of the first `first` entries of v (all by default).
std::vector<double> central_differences(ref::RasterScene& rs, std::vector<double>& v,
                                        const std::function<double(const ref::RasterImage&)>& loss,
                                        size_t first = SIZE_MAX) {
  std::vector<double> g(std::min(first, v.size()));
  for (size_t i = 0; i < g.size(); ++i) {
    const double keep = v[i], step = 2e-6;
    v[i] = keep + step;
    const double lp = loss(ref::plane_raster(rs));
    v[i] = keep - step;
    const double lm = loss(ref::plane_raster(rs));
    v[i] = keep;
    g[i] = (lp - lm) / (2 * step);
  }
  return g;
}

// 3 views of 17x23: 1173 pixels, two blocks of the backward's reduction. The last two: polar colour
// textures (angular and radial texels), whose colour moves with θ and r.
const std::vector<SceneShape> kGradShapes = {{1, 23, 37, 1, 5},
                                             {3, 23, 17, 5, 8},
                                             {1, 23, 37, 17, 6},
                                             {3, 23, 17, 5, 8, 7, 4},
                                             {1, 23, 37, 6, 6, 5, 3}};

TEST_F(PlaneRaster, BackwardMatchesFiniteDifferences) {
  uint64_t seed = 21;
  for (const auto& s : kGradShapes) {
    SCOPED_TRACE(::testing::Message()
                 << s.views << " views " << s.width << "x" << s.height << " P" << s.planes << " K" << s.bins);
    Scene sc = make_scene(s, seed, 0.05f);
    nn::Rng rng(seed++);
    const auto wv = random_floats(rng, size_t(s.views * s.height * s.width * 3));
    const DeviceScene d = upload(ctx(), sc);
    const Tensor w = Tensor::from(ctx(), {s.views, s.height, s.width, 3}, wv, "grad_colour");
    ops::PlaneRasterGrads g;
    std::vector<Tensor> grads;
    for (const auto& p : kParams) {
      grads.push_back(
          Tensor::empty(ctx(), (d.planes.*p.device).shape(), DType::f32, std::string("d") + p.name));
      (g.*p.grad) = {grads.back(), false};
    }
    vk::Recorder rec(ctx());
    ops::plane_raster_backward(rec, d.cameras, d.planes, w, g, sc.options);
    rec.submit_and_wait();
    ref::RasterScene rs = sc.reference();
    const auto wd = widen(wv);
    const auto loss = [&](const ref::RasterImage& im) {
      double l = 0;
      for (size_t i = 0; i < wd.size(); ++i) l += wd[i] * im.colour[i];
      return l;
    };
    for (size_t k = 0; k < std::size(kParams); ++k) {
      SCOPED_TRACE(kParams[k].name);
      const auto want = central_differences(rs, rs.*kParams[k].ref, loss);
      EXPECT_GT(test::max_abs(want), 1e-2);  // the check is not vacuous
      EXPECT_TRUE(ref::all_close(grads[k].download<float>(), want, 3e-4 * test::max_abs(want), 1e-4));
    }
  }
}

// The tape wrapper: MSE to a target, gradients of every plane tensor against central differences.
TEST_F(PlaneRaster, TapeGradientsMatchFiniteDifferences) {
  const SceneShape s{3, 11, 13, 5, 7};
  Scene sc = make_scene(s, 31, 0.05f);
  nn::Rng rng(32);
  const auto tv = random_floats(rng, size_t(s.views * s.height * s.width * 3), 0, 1);
  const DeviceScene d = upload(ctx(), sc);
  const Tensor target = Tensor::from(ctx(), {s.views, s.height, s.width, 3}, tv, "target");
  nn::Tape tape(ctx());
  for (const auto& p : kParams) tape.track(d.planes.*p.device);
  vk::Recorder rec(ctx());
  const nn::RasterRender out = nn::plane_raster(rec, &tape, d.cameras, d.planes, sc.options);
  const Tensor loss = nn::mse_loss(rec, &tape, out.colour, target);
  tape.backward(rec, loss);
  rec.submit_and_wait();
  ref::RasterScene rs = sc.reference();
  const auto td = widen(tv);
  const auto ref_loss = [&](const ref::RasterImage& im) { return ref::mse(im.colour, td); };
  EXPECT_NEAR(loss.download<float>()[0], ref_loss(ref::plane_raster(rs)), 1e-5);
  for (const auto& p : kParams) {
    SCOPED_TRACE(p.name);
    const Tensor* grad = tape.find_grad(d.planes.*p.device);
    ASSERT_NE(grad, nullptr);
    const auto want = central_differences(rs, rs.*p.ref, ref_loss);
    EXPECT_GT(test::max_abs(want), 1e-4);
    EXPECT_TRUE(ref::all_close(grad->download<float>(), want, 3e-4 * test::max_abs(want), 1e-4));
  }
}

std::vector<std::vector<float>> run_backward(vk::Context& ctx, const DeviceScene& d, const Tensor& w,
                                             ops::PlaneRasterOptions options, bool accumulate,
                                             const std::vector<std::vector<float>>& initial) {
  ops::PlaneRasterGrads g;
  std::vector<Tensor> grads;
  for (size_t k = 0; k < std::size(kParams); ++k) {
    const Tensor& p = d.planes.*kParams[k].device;
    grads.push_back(initial.empty() ? Tensor::empty(ctx, p.shape(), DType::f32, "grad")
                                    : Tensor::from(ctx, p.shape(), initial[k], "grad"));
    (g.*kParams[k].grad) = {grads.back(), accumulate};
  }
  vk::Recorder rec(ctx);
  ops::plane_raster_backward(rec, d.cameras, d.planes, w, g, options);
  rec.submit_and_wait();
  std::vector<std::vector<float>> out;
  for (const auto& t : grads) out.push_back(t.download<float>());
  return out;
}

bool bit_identical(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// Repeats are bit-identical, and so is any chunking of the pixels (chunks hold whole 1024-pixel blocks,
// so the summation order does not change); accumulation adds onto the given values.
// The soft depth order (depth_softness γ = 0.1 m): the colour against the reference everywhere (it is
// continuous in depth, so no pixel is ambiguous), and every gradient against central differences on
// scenes whose tilted planes cross one another in view.
TEST_F(PlaneRaster, SoftDepthOrderMatchesReferenceAndFiniteDifferences) {
  uint64_t seed = 71;
  for (const SceneShape& s :
       {SceneShape{3, 23, 17, 5, 8}, SceneShape{1, 23, 37, 6, 6, 5, 3}, SceneShape{1, 17, 29, 17, 12}}) {
    SCOPED_TRACE(::testing::Message()
                 << s.views << " views " << s.width << "x" << s.height << " P" << s.planes << " K" << s.bins);
    Scene sc = make_scene(s, seed++, 0.05f);
    sc.options.depth_softness = 0.1f;
    const DeviceScene d = upload(ctx(), sc);
    const ops::RasterOutputs out{
        Tensor::empty(ctx(), {s.views, s.height, s.width, 3}, DType::f32, "colour"), {}, {}};
    nn::Rng rng(seed);
    const auto wv = random_floats(rng, size_t(s.views * s.height * s.width * 3));
    const Tensor w = Tensor::from(ctx(), {s.views, s.height, s.width, 3}, wv, "grad_colour");
    ops::PlaneRasterGrads g;
    std::vector<Tensor> grads;
    for (const auto& p : kParams) {
      grads.push_back(
          Tensor::empty(ctx(), (d.planes.*p.device).shape(), DType::f32, std::string("d") + p.name));
      (g.*p.grad) = {grads.back(), false};
    }
    vk::Recorder rec(ctx());
    ops::plane_raster(rec, d.cameras, d.planes, out, sc.options);
    ops::plane_raster_backward(rec, d.cameras, d.planes, w, g, sc.options);
    rec.submit_and_wait();
    ref::RasterScene rs = sc.reference();
    const auto want = ref::plane_raster(rs);
    EXPECT_TRUE(ref::all_close(out.colour.download<float>(), want.colour, 1e-4, 0));
    size_t crossing = 0;  // pixels with two covering hits within 2γ in depth: the soft order is at work
    ref::RasterScene hard = rs;
    hard.depth_softness = 0;
    const auto hard_image = ref::plane_raster(hard);
    for (size_t i = 0; i < want.colour.size(); ++i)
      crossing += std::abs(want.colour[i] - hard_image.colour[i]) > 1e-3;
    EXPECT_GT(crossing, 10u);
    const auto wd = widen(wv);
    const auto loss = [&](const ref::RasterImage& im) {
      double l = 0;
      for (size_t i = 0; i < wd.size(); ++i) l += wd[i] * im.colour[i];
      return l;
    };
    for (size_t k = 0; k < std::size(kParams); ++k) {
      SCOPED_TRACE(kParams[k].name);
      const auto fd = central_differences(rs, rs.*kParams[k].ref, loss);
      EXPECT_GT(test::max_abs(fd), 1e-2);
      EXPECT_TRUE(ref::all_close(grads[k].download<float>(), fd, 3e-4 * test::max_abs(fd), 1e-4));
    }
  }
}

TEST_F(PlaneRaster, BackwardIsDeterministicAndAccumulates) {
  const SceneShape s{3, 23, 37, 17, 9, 6, 3};  // 2553 pixels: three blocks, the last partial; textured
  const Scene sc = make_scene(s, 41, 0.05f);
  nn::Rng rng(42);
  const DeviceScene d = upload(ctx(), sc);
  const Tensor w = Tensor::from(ctx(), {s.views, s.height, s.width, 3},
                                random_floats(rng, size_t(s.views * s.height * s.width * 3)), "w");
  const auto first = run_backward(ctx(), d, w, sc.options, false, {});
  const auto second = run_backward(ctx(), d, w, sc.options, false, {});
  ops::PlaneRasterOptions chunked = sc.options;
  chunked.record_budget_bytes = 1;  // one block per chunk
  const auto third = run_backward(ctx(), d, w, chunked, false, {});
  std::vector<std::vector<float>> initial;
  for (const auto& v : first) initial.push_back(random_floats(rng, v.size()));
  const auto summed = run_backward(ctx(), d, w, sc.options, true, initial);
  for (size_t k = 0; k < first.size(); ++k) {
    SCOPED_TRACE(kParams[k].name);
    EXPECT_TRUE(bit_identical(first[k], second[k]));
    EXPECT_TRUE(bit_identical(first[k], third[k]));
    std::vector<double> want(first[k].size());
    for (size_t i = 0; i < want.size(); ++i) want[i] = double(first[k][i]) + double(initial[k][i]);
    EXPECT_TRUE(ref::all_close(summed[k], want, 1e-6, 1e-6));
  }
}

// 131 planes (deep per-pixel sorts, many covering hits per pixel): the first planes' gradients against
// central differences, and a one-block-per-chunk run bit-identical.
TEST_F(PlaneRaster, ManyPlanesMatchFiniteDifferences) {
  const SceneShape s{2, 17, 23, 131, 3};
  Scene sc = make_scene(s, 61, 0.05f);
  nn::Rng rng(62);
  const auto wv = random_floats(rng, size_t(s.views * s.height * s.width * 3));
  const DeviceScene d = upload(ctx(), sc);
  const Tensor w = Tensor::from(ctx(), {s.views, s.height, s.width, 3}, wv, "grad_colour");
  const auto got = run_backward(ctx(), d, w, sc.options, false, {});
  ops::PlaneRasterOptions chunked = sc.options;
  chunked.record_budget_bytes = 1;
  const auto again = run_backward(ctx(), d, w, chunked, false, {});
  ref::RasterScene rs = sc.reference();
  const auto wd = widen(wv);
  const auto loss = [&](const ref::RasterImage& im) {
    double l = 0;
    for (size_t i = 0; i < wd.size(); ++i) l += wd[i] * im.colour[i];
    return l;
  };
  for (size_t k = 0; k < std::size(kParams); ++k) {
    SCOPED_TRACE(kParams[k].name);
    EXPECT_TRUE(bit_identical(got[k], again[k]));
    // Planes 0-3: the wall, the floor, the plane behind the cameras (zero gradient) and a random one.
    const size_t first = 4 * got[k].size() / size_t(s.planes);
    const auto want = central_differences(rs, rs.*kParams[k].ref, loss, first);
    EXPECT_GT(test::max_abs(want), 1e-2);
    const std::vector<float> head(got[k].begin(), got[k].begin() + std::ptrdiff_t(first));
    EXPECT_TRUE(ref::all_close(head, want, 3e-4 * test::max_abs(want), 1e-4));
  }
}

// A texture of one texel per plane, (P, 1, 1, 3), renders and differentiates exactly as (P, 3) colours.
TEST_F(PlaneRaster, OneTexelTextureIsOneColour) {
  const SceneShape s{2, 13, 19, 7, 5};
  const Scene sc = make_scene(s, 71, 0.05f);
  nn::Rng rng(72);
  const DeviceScene flat = upload(ctx(), sc);
  DeviceScene tex = flat;
  tex.planes.colours = Tensor::from(ctx(), {s.planes, 1, 1, 3}, sc.colours, "colours");
  const Tensor w = Tensor::from(ctx(), {s.views, s.height, s.width, 3},
                                random_floats(rng, size_t(s.views * s.height * s.width * 3)), "w");
  std::vector<std::vector<float>> colour;
  for (const DeviceScene* d : {&flat, static_cast<const DeviceScene*>(&tex)}) {
    const Tensor c = Tensor::empty(ctx(), {s.views, s.height, s.width, 3}, DType::f32, "colour");
    vk::Recorder rec(ctx());
    ops::plane_raster(rec, d->cameras, d->planes, {c, {}, {}}, sc.options);
    rec.submit_and_wait();
    colour.push_back(c.download<float>());
  }
  EXPECT_TRUE(bit_identical(colour[0], colour[1]));
  const auto a = run_backward(ctx(), flat, w, sc.options, false, {});
  const auto b = run_backward(ctx(), tex, w, sc.options, false, {});
  for (size_t k = 0; k < a.size(); ++k) {
    SCOPED_TRACE(kParams[k].name);
    EXPECT_TRUE(ref::all_close(b[k], widen(a[k]), 1e-6, 1e-6));
  }
}

TEST_F(PlaneRaster, BadInputsThrow) {
  const SceneShape s{1, 5, 7, 3, 4};
  const Scene sc = make_scene(s, 51, 0.05f);
  const DeviceScene d = upload(ctx(), sc);
  const Tensor colour = Tensor::empty(ctx(), {1, 5, 7, 3}, DType::f32, "colour");
  const auto forward = [&](const DeviceScene& x, const ops::RasterOutputs& o, ops::PlaneRasterOptions opt) {
    vk::Recorder rec(ctx());
    ops::plane_raster(rec, x.cameras, x.planes, o, opt);
  };
  EXPECT_NO_THROW(forward(d, {colour, {}, {}}, sc.options));
  DeviceScene bad = d;
  bad.planes.normals = Tensor::empty(ctx(), {3, 4}, DType::f32, "normals");
  EXPECT_THROW(forward(bad, {colour, {}, {}}, sc.options), Error);
  bad = d;
  bad.planes.offsets = Tensor::empty(ctx(), {2}, DType::f32, "offsets");
  EXPECT_THROW(forward(bad, {colour, {}, {}}, sc.options), Error);
  bad = d;
  bad.planes.radii = Tensor::empty(ctx(), {3, 0}, DType::f32, "radii");
  EXPECT_THROW(forward(bad, {colour, {}, {}}, sc.options), Error);
  bad = d;
  bad.planes.colours = Tensor::empty(ctx(), {3, 3}, DType::i32, "colours");
  EXPECT_THROW(forward(bad, {colour, {}, {}}, sc.options), Error);
  bad = d;
  bad.cameras.cam_to_world = Tensor::empty(ctx(), {2, 4, 4}, DType::f32, "cam_to_world");
  EXPECT_THROW(forward(bad, {colour, {}, {}}, sc.options), Error);
  bad = d;
  bad.cameras.width = 0;
  EXPECT_THROW(forward(bad, {colour, {}, {}}, sc.options), Error);
  bad = d;
  bad.planes = {Tensor::empty(ctx(), {0, 3}), Tensor::empty(ctx(), {0}),    Tensor::empty(ctx(), {0, 3}),
                Tensor::empty(ctx(), {0, 3}), Tensor::empty(ctx(), {0, 4}), Tensor::empty(ctx(), {0, 3})};
  EXPECT_THROW(forward(bad, {colour, {}, {}}, sc.options), Error);
  EXPECT_THROW(forward(d, {Tensor::empty(ctx(), {1, 7, 5, 3}, DType::f32, "colour"), {}, {}}, sc.options),
               Error);
  EXPECT_THROW(forward(d, {colour, {}, Tensor::empty(ctx(), {1, 5, 7}, DType::f32, "id")}, sc.options),
               Error);
  bad = d;  // a radial texture without its radius
  bad.planes.colours = Tensor::empty(ctx(), {3, 4, 2, 3}, DType::f32, "colours");
  EXPECT_THROW(forward(bad, {colour, {}, {}}, sc.options), Error);
  bad.planes.texture_radius = Tensor::empty(ctx(), {3}, DType::f32, "texture_radius");
  EXPECT_NO_THROW(forward(bad, {colour, {}, {}}, sc.options));
  bad.planes.texture_radius = Tensor::empty(ctx(), {2}, DType::f32, "texture_radius");
  EXPECT_THROW(forward(bad, {colour, {}, {}}, sc.options), Error);
  bad = d;  // too many texels, and a texture without RGB
  bad.planes.colours = Tensor::empty(ctx(), {3, 64, 17, 3}, DType::f32, "colours");
  bad.planes.texture_radius = Tensor::empty(ctx(), {3}, DType::f32, "texture_radius");
  EXPECT_THROW(forward(bad, {colour, {}, {}}, sc.options), Error);
  bad.planes.colours = Tensor::empty(ctx(), {3, 4, 2, 2}, DType::f32, "colours");
  EXPECT_THROW(forward(bad, {colour, {}, {}}, sc.options), Error);
  EXPECT_THROW(forward(d, {colour, {}, {}}, {.tau = 0.0f}), Error);
  EXPECT_THROW(forward(d, {colour, {}, {}}, {.parallel_eps = 1.0f}), Error);
  const auto backward = [&](const Tensor& grad_colour, const ops::PlaneRasterGrads& g) {
    vk::Recorder rec(ctx());
    ops::plane_raster_backward(rec, d.cameras, d.planes, grad_colour, g, sc.options);
  };
  const Tensor dradii = Tensor::empty(ctx(), {3, 4}, DType::f32, "dradii");
  EXPECT_NO_THROW(backward(colour, {.dradii = {dradii, false}}));
  EXPECT_THROW(backward(Tensor::empty(ctx(), {1, 5, 7, 2}, DType::f32, "g"), {.dradii = {dradii, false}}),
               Error);
  EXPECT_THROW(backward(colour, {.dradii = {Tensor::empty(ctx(), {3, 5}, DType::f32, "dradii"), false}}),
               Error);
  // A gradient written over an input.
  EXPECT_THROW(backward(colour, {.dradii = {d.planes.radii, false}}), Error);
}

}  // namespace
}  // namespace uniplane
