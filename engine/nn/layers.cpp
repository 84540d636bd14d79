#include "engine/nn/layers.h"

#include <string>

#include "engine/nn/functional_linear.h"
#include "engine/util/error.h"

namespace uniplane::nn {

Linear::Linear(int64_t in, int64_t out, ops::Activation act, bool bias) : act_(act) {
  if (in < 1 || out < 1) throw Error("linear: in and out features must be >= 1");
  const bool relu_like = act == ops::Activation::relu || act == ops::Activation::relu6;
  weight_ = &add_parameter("weight", {out, in}, relu_like ? Init::kaiming_uniform() : Init::xavier_uniform());
  if (bias) bias_ = &add_parameter("bias", {out}, Init::zeros(), /*decay=*/false);
}

Tensor Linear::forward(vk::Recorder& rec, const Tensor& x, Tape* tape) const {
  return linear(rec, training() ? tape : nullptr, x, *weight_, bias_, act_);
}

Mlp::Mlp(const std::vector<int64_t>& widths, ops::Activation hidden, ops::Activation output) {
  if (widths.size() < 2) throw Error("mlp: needs at least an input and an output width");
  for (size_t i = 0; i + 1 < widths.size(); ++i)
    layers_.push_back(&add_module<Linear>("fc" + std::to_string(i), widths[i], widths[i + 1],
                                          i + 2 == widths.size() ? output : hidden));
}

Tensor Mlp::forward(vk::Recorder& rec, const Tensor& x, Tape* tape) const {
  Tensor h = x;
  for (const Linear* l : layers_) h = l->forward(rec, h, tape);
  return h;
}

double Mlp::forward_flops(int64_t rows) const {
  double f = 0;
  for (const Linear* l : layers_)
    f += 2.0 * double(rows) * double(l->in_features()) * double(l->out_features());
  return f;
}

}  // namespace uniplane::nn
