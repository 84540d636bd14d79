// Tape-aware wrapper (see functional.h) for the differentiable plane rasterizer
// (engine/ops/plane_raster.h): gradients of the rendered colour flow to every tracked plane tensor
// (normals, offsets, centres, axes, radii, colours); the cameras are constants.
#pragma once

#include "engine/nn/tape.h"
#include "engine/ops/plane_raster.h"
#include "engine/tensor.h"

namespace uniplane::nn {

struct RasterRender {
  Tensor colour;    // (V, H, W, 3), differentiable
  Tensor depth;     // (V, H, W) front-hit depth, constant
  Tensor front_id;  // (V, H, W) i32, constant
};

RasterRender plane_raster(vk::Recorder& rec, Tape* tape, const ops::RasterCameras& cameras,
                          const ops::RasterPlanes& planes, const ops::PlaneRasterOptions& options = {});

}  // namespace uniplane::nn
