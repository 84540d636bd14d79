// ops::plane_raster against the double reference (tests/reference/plane_raster.h) where a declaration in
// the op harness cannot say it (the colour and the gradients of every plane tensor, through the op and the
// tape wrapper, are tests/ops/plane_raster.cpp's), on the scenes of tests/support/raster_scenes.h: the
// forward's front ids and depths on odd image sizes, 1 and 3 views, 1, 5 and 17 planes, with the pixels
// where a float evaluation may pick another front hit left out, and that the scenes exercise what they
// claim (background, occlusion, grazing rays, planes crossing in view); the gradients of 131 planes' first
// four against central differences; bit-identical repeats and chunkings, accumulation, a one-texel texture,
// and refused shapes. The reference applies the coverage floor but culls nothing, so the comparisons also
// check the op's culling of hits beyond reach.
//
// Tolerances. Forward (τ = 0.02): colour atol 1e-4 — float rays and polar coordinates err by ~1e-6 of the
// scene scale (metres), amplified by dα/dr <= 1/(4τ) = 12.5 over a few hits; ids and depths exact / 1e-4
// relative except at pixels the reference marks ambiguous (some α within 1e-3 of 0.5 before the front hit, or
// two hits within 2e-5 relative depth), which must be under 2%. Backward (τ = 0.05): as the harness's,
// central differences with step 2e-6, within 3e-4 · max|g| + 1e-4 relative.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "engine/nn/rng.h"
#include "engine/ops/plane_raster.h"
#include "engine/tensor.h"
#include "engine/util/error.h"
#include "engine/vk/recorder.h"
#include "tests/reference/compare.h"
#include "tests/reference/losses.h"
#include "tests/reference/plane_raster.h"
#include "tests/support/random_vectors.h"
#include "tests/support/raster_scenes.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using test::random_floats;
using test::widen;

using SceneShape = test::RasterSceneShape;
using Scene = test::RasterSceneValues;
using DeviceScene = test::RasterDeviceScene;
using test::kRasterParams;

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
    const Scene sc = test::make_raster_scene(s, seed++, 0.02f);
    const DeviceScene d = test::upload_raster_scene(ctx(), sc);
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

// Whose tilted planes cross one another in view: the soft depth order (γ = 0.1 m) changes the colour of
// more than a few pixels, so the harness's soft-order cases on these scenes test it.
TEST(PlaneRasterScenes, SoftDepthScenesCross) {
  for (const test::RasterSceneSpec& c : test::raster_crossing_scenes()) {
    ref::RasterScene soft = test::make_raster_scene(c.shape, c.seed, 0.05f).reference();
    soft.depth_softness = 0.1;
    ref::RasterScene hard = soft;
    hard.depth_softness = 0;
    const auto a = ref::plane_raster(soft).colour, b = ref::plane_raster(hard).colour;
    size_t crossing = 0;
    for (size_t i = 0; i < a.size(); ++i) crossing += std::abs(a[i] - b[i]) > 1e-3;
    EXPECT_GT(crossing, 10u) << "seed " << c.seed;
  }
}

std::vector<std::vector<float>> run_backward(vk::Context& ctx, const DeviceScene& d, const Tensor& w,
                                             ops::PlaneRasterOptions options, bool accumulate,
                                             const std::vector<std::vector<float>>& initial) {
  ops::PlaneRasterGrads g;
  std::vector<Tensor> grads;
  for (size_t k = 0; k < std::size(kRasterParams); ++k) {
    const Tensor& p = d.planes.*kRasterParams[k].device;
    grads.push_back(initial.empty() ? Tensor::empty(ctx, p.shape(), DType::f32, "grad")
                                    : Tensor::from(ctx, p.shape(), initial[k], "grad"));
    (g.*kRasterParams[k].grad) = {grads.back(), accumulate};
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
TEST_F(PlaneRaster, BackwardIsDeterministicAndAccumulates) {
  const SceneShape s{3, 23, 37, 17, 9, 6, 3};  // 2553 pixels: three blocks, the last partial; textured
  const Scene sc = test::make_raster_scene(s, 41, 0.05f);
  nn::Rng rng(42);
  const DeviceScene d = test::upload_raster_scene(ctx(), sc);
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
    SCOPED_TRACE(kRasterParams[k].name);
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
  Scene sc = test::make_raster_scene(s, 61, 0.05f);
  nn::Rng rng(62);
  const auto wv = random_floats(rng, size_t(s.views * s.height * s.width * 3));
  const DeviceScene d = test::upload_raster_scene(ctx(), sc);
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
  for (size_t k = 0; k < std::size(kRasterParams); ++k) {
    SCOPED_TRACE(kRasterParams[k].name);
    EXPECT_TRUE(bit_identical(got[k], again[k]));
    // Planes 0-3: the wall, the floor, the plane behind the cameras (zero gradient) and a random one.
    const size_t first = 4 * got[k].size() / size_t(s.planes);
    std::vector<double>& v = rs.*kRasterParams[k].ref;
    const std::vector<double> all = v;
    const std::vector<double> head_values(all.begin(), all.begin() + std::ptrdiff_t(first));
    const auto want = ref::central_difference(head_values, 2e-6, [&](const std::vector<double>& h) {
      std::copy(h.begin(), h.end(), v.begin());
      return loss(ref::plane_raster(rs));
    });
    v = all;
    EXPECT_GT(test::max_abs(want), 1e-2);
    const std::vector<float> head(got[k].begin(), got[k].begin() + std::ptrdiff_t(first));
    EXPECT_TRUE(ref::all_close(head, want, 3e-4 * test::max_abs(want), 1e-4));
  }
}

// A texture of one texel per plane, (P, 1, 1, 3), renders and differentiates exactly as (P, 3) colours.
TEST_F(PlaneRaster, OneTexelTextureIsOneColour) {
  const SceneShape s{2, 13, 19, 7, 5};
  const Scene sc = test::make_raster_scene(s, 71, 0.05f);
  nn::Rng rng(72);
  const DeviceScene flat = test::upload_raster_scene(ctx(), sc);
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
    SCOPED_TRACE(kRasterParams[k].name);
    EXPECT_TRUE(ref::all_close(b[k], widen(a[k]), 1e-6, 1e-6));
  }
}

TEST_F(PlaneRaster, BadInputsThrow) {
  const SceneShape s{1, 5, 7, 3, 4};
  const Scene sc = test::make_raster_scene(s, 51, 0.05f);
  const DeviceScene d = test::upload_raster_scene(ctx(), sc);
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
