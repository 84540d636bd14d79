#include "engine/nn/functional_bilinear_sample.h"

#include "engine/nn/tape_grads.h"
#include "engine/util/error.h"

namespace uniplane::nn {

Tensor bilinear_sample(vk::Recorder& rec, Tape* tape, const Tensor& image, const Tensor& points,
                       const ops::BilinearSampleOptions& options) {
  if (!image.defined() || image.rank() != 4) throw Error("bilinear_sample: the image must be (N, H, W, C)");
  if (!points.defined() || points.rank() != 3) throw Error("bilinear_sample: the points must be (N, P, 2)");
  Tensor y = Tensor::empty(image.context(), {image.dim(0), points.dim(1), image.dim(3)}, DType::f32,
                           "bilinear_sample.out");
  ops::bilinear_sample(rec, image, points, y, Tensor(), options);
  if (!tape) return y;
  const bool wants_image = tape->requires_grad(image), wants_points = tape->requires_grad(points);
  if (!wants_image && !wants_points) return y;
  tape->record("bilinear_sample", {y}, [=](vk::Recorder& r, Tape& t) {
    const Tensor dy = upstream(t, y, "bilinear_sample");
    ops::BilinearSampleGrads g;
    if (wants_image) g.dimage = target_of(r, t, image);
    if (wants_points) g.dpoints = target_of(r, t, points);
    ops::bilinear_sample_backward(r, image, points, dy, g, options);
  });
  return y;
}

}  // namespace uniplane::nn
