#include "engine/nn/functional_positional_encoding.h"

#include <string>

#include "engine/util/error.h"

namespace uniplane::nn {

Tensor sine_encoding_3d(vk::Recorder& rec, const Tensor& points, const SineEncoding3dOptions& options) {
  if (!points.defined() || points.rank() != 2)
    throw Error("nn::sine_encoding_3d: points must be an (N, 3) tensor");
  if (options.channels <= 0 || options.channels % 6 != 0)
    throw Error("nn::sine_encoding_3d: options.channels = " + std::to_string(options.channels) +
                " must be a positive multiple of 6");
  Tensor out = Tensor::empty(points.context(), {points.dim(0), options.channels}, DType::f32,
                             points.name() + ".pos_enc");
  ops::sine_encoding_3d(rec, points, options, out);
  return out;
}

}  // namespace uniplane::nn
