// The plane rasterizer (engine/ops/plane_raster.h; its tape wrapper nn::plane_raster) in the op harness,
// on the scenes of tests/support/raster_scenes.h (drawn by `prepare`; the inputs' ranges are unused): odd
// image sizes, 1 and 3 views, 1, 5, 6 and 17 planes, plain colours and polar textures (angular and radial
// texels), the hard depth order and the soft one (γ = 0.1 m, on scenes whose tilted planes cross one
// another in view).
//  - forward: the colour (τ = 0.05, so the sigmoid is smooth on the step scale) against the double
//    reference, atol 1e-4: float rays and polar coordinates err by ~1e-6 of the scene scale (metres),
//    amplified by dα/dr <= 1/(4τ) over a few hits. The front ids and depths, which a float evaluation may
//    get wrong at ambiguous pixels, are tests/plane_raster_test.cpp's;
//  - gradients of every plane tensor (normals, offsets, centres, axes, radii, colours; the cameras and the
//    texture radius are constants) through the op's backward and through the tape wrapper, against central
//    differences with step 2e-6 of the double reference (the grazing floor's normal has large third
//    derivatives, t ∝ 1/(n·dir), so a larger step's truncation error shows); the float gradient, a sum over
//    every pixel, within 3e-4 max|g| + 1e-4 |g|.
// The costs are not checked: the forward packs the planes in a dispatch of its own and the backward's
// dispatches follow its record budget's chunking of the pixels.
#include <string>

#include "engine/nn/functional_raster.h"
#include "engine/ops/plane_raster.h"
#include "tests/ops/families.h"
#include "tests/reference/plane_raster.h"
#include "tests/support/raster_scenes.h"

namespace uniplane::test {

namespace {

OpCase raster_case(const RasterSceneShape& s, uint64_t seed, float tau, float depth_softness,
                   OpCase::Backward via) {
  OpCase k;
  k.name = std::to_string(s.views) + "v_" + std::to_string(s.width) + "x" + std::to_string(s.height) + "_p" +
           std::to_string(s.planes) + "_k" + std::to_string(s.bins) +
           (s.textured() ? "_t" + std::to_string(s.tex_t) + "x" + std::to_string(s.tex_r) : "") +
           (depth_softness > 0 ? "_soft" : "") + (via == OpCase::Backward::tape ? "_tape" : "");
  k.seed = seed;
  for (const auto& [name, shape] : raster_tensor_shapes(s)) {
    const bool plane_tensor = name != "intrinsics" && name != "cam_to_world" && name != "texture_radius";
    k.inputs.push_back({name, shape, 0, 1, plane_tensor});
  }
  RasterSceneValues scene = make_raster_scene(s, seed, tau);
  scene.options.depth_softness = depth_softness;
  const ops::PlaneRasterOptions options = scene.options;
  k.prepare = [scene](std::vector<std::vector<float>>& values) { values = scene.tensors(); };
  k.forward = [s, options](vk::Recorder& rec, nn::Tape* tape, const std::vector<Tensor>& in) {
    const RasterDeviceScene d = raster_device_scene(s, in);
    if (tape) return std::vector<Tensor>{nn::plane_raster(rec, tape, d.cameras, d.planes, options).colour};
    const Tensor colour =
        Tensor::empty(in[0].context(), {s.views, s.height, s.width, 3}, DType::f32, "colour");
    ops::plane_raster(rec, d.cameras, d.planes, {colour, {}, {}}, options);
    return std::vector<Tensor>{colour};
  };
  k.reference = [s, options](const HostInputs& in) {
    return std::vector<std::vector<double>>{ref::plane_raster(raster_reference(s, options, in)).colour};
  };
  k.forward_tol = {1e-4, 0};
  k.check_cost = false;
  k.backward_via = via;
  k.backward = [s, options](vk::Recorder& rec, const std::vector<Tensor>& x, const std::vector<Tensor>&,
                            const Tensor& dy) {
    const RasterDeviceScene d = raster_device_scene(s, x);
    std::vector<Tensor> dx(x.size());
    ops::PlaneRasterGrads g;
    for (size_t p = 0; p < std::size(kRasterParams); ++p) {
      dx[2 + p] = Tensor::empty(x[0].context(), x[2 + p].shape(), DType::f32,
                                std::string("d") + kRasterParams[p].name);
      g.*kRasterParams[p].grad = {dx[2 + p], false};
    }
    ops::plane_raster_backward(rec, d.cameras, d.planes, dy, g, options);
    return dx;
  };
  k.fd_step = 2e-6;
  k.grad_tol = {0, 1e-4, 3e-4};
  return k;
}

std::vector<OpCase> test_cases() {
  using B = OpCase::Backward;
  std::vector<OpCase> out;
  // 3 views of 17x23: 1173 pixels, two blocks of the backward's reduction.
  uint64_t seed = 21;
  for (const RasterSceneShape& s :
       {RasterSceneShape{1, 23, 37, 1, 5}, RasterSceneShape{3, 23, 17, 5, 8},
        RasterSceneShape{1, 23, 37, 17, 6}, RasterSceneShape{3, 23, 17, 5, 8, 7, 4},
        RasterSceneShape{1, 23, 37, 6, 6, 5, 3}})
    out.push_back(raster_case(s, seed++, 0.05f, 0, B::explicit_op));
  out.push_back(raster_case({3, 11, 13, 5, 7}, 31, 0.05f, 0, B::tape));
  for (const RasterSceneSpec& c : raster_crossing_scenes())
    out.push_back(raster_case(c.shape, c.seed, 0.05f, 0.1f, B::explicit_op));
  return out;
}

// A fragment's views of random planes (the CLI's `uniplane bench raster` sweeps more).
std::vector<OpCase> bench_cases() {
  return {raster_case({9, 240, 320, 50, 32}, 1, 0.02f, 0, OpCase::Backward::explicit_op)};
}

}  // namespace

OpFamily plane_raster_family() {
  return {"plane_raster", test_cases, bench_cases};
}

}  // namespace uniplane::test
