#include "engine/nn/functional_raster.h"

#include "engine/nn/tape_grads.h"
#include "engine/util/error.h"

namespace uniplane::nn {

RasterRender plane_raster(vk::Recorder& rec, Tape* tape, const ops::RasterCameras& cameras,
                          const ops::RasterPlanes& planes, const ops::PlaneRasterOptions& options) {
  if (!cameras.intrinsics.defined() || cameras.intrinsics.rank() != 2)
    throw Error("plane_raster: the intrinsics must be (V, 4)");
  vk::Context& ctx = cameras.intrinsics.context();
  const int64_t v = cameras.intrinsics.dim(0), h = cameras.height, w = cameras.width;
  if (v < 1 || h < 1 || w < 1) throw Error("plane_raster: views and image size must be positive");
  RasterRender out{Tensor::empty(ctx, {v, h, w, 3}, DType::f32, "plane_raster.colour"),
                   Tensor::empty(ctx, {v, h, w}, DType::f32, "plane_raster.depth"),
                   Tensor::empty(ctx, {v, h, w}, DType::i32, "plane_raster.front_id")};
  ops::plane_raster(rec, cameras, planes, {out.colour, out.depth, out.front_id}, options);
  if (!tape) return out;
  const bool wn = tape->requires_grad(planes.normals), wd = tape->requires_grad(planes.offsets),
             wc = tape->requires_grad(planes.centres), wa = tape->requires_grad(planes.axes),
             wr = tape->requires_grad(planes.radii), wk = tape->requires_grad(planes.colours);
  if (!(wn || wd || wc || wa || wr || wk)) return out;
  const Tensor y = out.colour;
  tape->record("plane_raster", {y}, [=](vk::Recorder& r, Tape& t) {
    const Tensor dy = upstream(t, y, "plane_raster");
    ops::PlaneRasterGrads g;
    if (wn) g.dnormals = target_of(r, t, planes.normals);
    if (wd) g.doffsets = target_of(r, t, planes.offsets);
    if (wc) g.dcentres = target_of(r, t, planes.centres);
    if (wa) g.daxes = target_of(r, t, planes.axes);
    if (wr) g.dradii = target_of(r, t, planes.radii);
    if (wk) g.dcolours = target_of(r, t, planes.colours);
    ops::plane_raster_backward(r, cameras, planes, dy, g, options);
  });
  return out;
}

}  // namespace uniplane::nn
