// The plane rasterizer's test scenes (tests/plane_raster_test.cpp, tests/ops/plane_raster.cpp): plane 0 a
// wall facing the cameras, 1 a floor below them (grazing rays near the horizon), 2 a plane behind them
// (every hit before near), the rest random tilted planes in front with centres up to 5 cm off the plane,
// so that they occlude one another and leave background pixels. Views side by side with small yaw and
// pitch; pinhole with an off-centre principal point.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "engine/ops/plane_raster.h"
#include "engine/tensor.h"
#include "engine/vk/context.h"
#include "tests/reference/plane_raster.h"

namespace uniplane::test {

struct RasterSceneShape {
  int64_t views, height, width, planes, bins;
  int64_t tex_t = 1, tex_r = 1;  // colour texture texels (1, 1: colours (P, 3))
  bool textured() const { return tex_t * tex_r > 1; }
};

// Host copies (float, as uploaded) of one scene.
struct RasterSceneValues {
  RasterSceneShape s;
  std::vector<float> intrinsics, poses, normals, offsets, centres, axes, radii, colours, texture_radius;
  ops::PlaneRasterOptions options;
  // The scene's tensors in one order: intrinsics, cam_to_world, the plane tensors of kRasterParams, and
  // texture_radius where the texture is radial (tex_r > 1).
  std::vector<std::vector<float>> tensors() const;
  ref::RasterScene reference() const;
};

// Those tensors' shapes and names.
std::vector<std::pair<std::string, Shape>> raster_tensor_shapes(const RasterSceneShape& s);
// The reference scene and the device scene of the tensors in that order.
ref::RasterScene raster_reference(const RasterSceneShape& s, const ops::PlaneRasterOptions& options,
                                  const std::vector<std::vector<double>>& tensors);

RasterSceneValues make_raster_scene(const RasterSceneShape& s, uint64_t seed, float tau);

// Scenes (shape and seed) whose tilted planes cross one another in view, for the soft depth order.
struct RasterSceneSpec {
  RasterSceneShape shape;
  uint64_t seed;
};
std::vector<RasterSceneSpec> raster_crossing_scenes();

struct RasterDeviceScene {
  ops::RasterCameras cameras;
  ops::RasterPlanes planes;
};

RasterDeviceScene raster_device_scene(const RasterSceneShape& s, const std::vector<Tensor>& tensors);
RasterDeviceScene upload_raster_scene(vk::Context& ctx, const RasterSceneValues& sc);

// The differentiable plane tensors, in one order: their names, reference values, device tensors and
// gradient outputs.
struct RasterParam {
  const char* name;
  std::vector<double> ref::RasterScene::*ref;
  Tensor ops::RasterPlanes::*device;
  ops::GradOut ops::PlaneRasterGrads::*grad;
};
extern const RasterParam kRasterParams[6];

}  // namespace uniplane::test
