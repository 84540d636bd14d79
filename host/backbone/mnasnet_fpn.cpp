#include "host/backbone/mnasnet_fpn.h"

#include "engine/nn/functional_conv2d.h"
#include "engine/nn/functional_elementwise.h"
#include "engine/nn/functional_upsample.h"
#include "engine/util/error.h"

#include <string>
#include <tuple>
#include <utility>

namespace uniplane::backbone {

namespace {

using ops::Activation;

// The norm applies the unit's activation in its own pass (training; eval fuses it into the conv).
ops::BatchNormParams with_activation(ops::BatchNormParams bn, Activation act) {
  bn.activation = act;
  return bn;
}

}  // namespace

const char* conv_kind_name(ConvKind k) {
  switch (k) {
    case ConvKind::dense3x3:
      return "dense 3x3";
    case ConvKind::pointwise1x1:
      return "1x1";
    case ConvKind::depthwise3x3:
      return "depthwise 3x3";
    case ConvKind::depthwise5x5:
      return "depthwise 5x5";
  }
  return "?";
}

ConvUnit::ConvUnit(int64_t cin, int64_t cout, int64_t kernel, int64_t stride, int64_t groups, bool bias,
                   Activation act)
    : cin_(cin) {
  params_.kernel = kernel;
  params_.stride = stride;
  params_.padding = kernel / 2;
  params_.groups = groups;
  params_.activation = act;
  weight_ = &add_parameter("weight", {cout, kernel, kernel, cin / groups},
                           nn::Init::kaiming_normal(kernel * kernel * cin / groups));
  if (bias) bias_ = &add_parameter("bias", {cout}, nn::Init::zeros(), false);
}

Tensor ConvUnit::forward(vk::Recorder& rec, const Tensor& x, nn::Tape* tape) const {
  return nn::conv2d(rec, tape, x, *weight_, bias_, params_);
}

ConvKind ConvUnit::kind() const {
  if (params_.groups > 1) return params_.kernel == 5 ? ConvKind::depthwise5x5 : ConvKind::depthwise3x3;
  return params_.kernel == 1 ? ConvKind::pointwise1x1 : ConvKind::dense3x3;
}

ConvBnAct::ConvBnAct(nn::Module& parent, const std::string& conv_name, const std::string& bn_name,
                     int64_t cin, int64_t cout, int64_t kernel, int64_t stride, int64_t groups,
                     Activation act, const ops::BatchNormParams& bn)
    : conv_(&parent.add_module<ConvUnit>(conv_name, cin, cout, kernel, stride, groups, false,
                                         Activation::none)),
      bn_(&parent.add_module<nn::BatchNorm>(bn_name, cout, with_activation(bn, act))),
      act_(act) {}

void ConvBnAct::fold(vk::Recorder& rec) const {
  const nn::ParameterArena& arena = conv_->arena();
  vk::Context& ctx = arena.context();
  const Tensor& w = conv_->weight().value;
  if (!folded_weight_.defined()) {
    folded_weight_ = Tensor::empty(ctx, w.shape(), DType::f32, conv_->weight().name + ".folded");
    folded_bias_ = Tensor::empty(ctx, {w.dim(0)}, DType::f32, bn_->bias().name + ".folded");
  }
  ops::batch_norm_fold(rec, w, Tensor(), bn_->weight().value, bn_->bias().value, bn_->running_mean().value,
                       bn_->running_var().value, bn_->params().eps, folded_weight_, folded_bias_);
  folded_ = true;
  folded_version_ = arena.version();
}

Tensor ConvBnAct::forward(vk::Recorder& rec, const Tensor& x, nn::Tape* tape) const {
  if (bn_->training()) return bn_->forward(rec, conv_->forward(rec, x, tape), tape);
  if (tape && (tape->requires_grad(x) || tape->requires_grad(conv_->weight().value)))
    throw Error("backbone: '" + conv_->weight().name +
                "' is in eval mode (batch norm folded into the conv), which has no backward; call train()");
  if (!folded_ || folded_version_ != conv_->arena().version()) fold(rec);
  ops::Conv2dParams p = conv_->params();
  p.activation = act_;
  const Tensor y = Tensor::empty(
      x.context(),
      {x.dim(0), ops::conv2d_output_size(x.dim(1), p), ops::conv2d_output_size(x.dim(2), p), conv_->cout()},
      DType::f32, conv_->weight().name + ".out");
  ops::conv2d_forward(rec, x, folded_weight_, folded_bias_, p, y);
  return y;
}

InvertedResidual::InvertedResidual(int64_t cin, int64_t cout, int64_t kernel, int64_t stride,
                                   int64_t expansion, const ops::BatchNormParams& bn)
    : residual_(cin == cout && stride == 1) {
  const int64_t mid = cin * expansion;
  auto& layers = add_module<nn::Module>("layers");
  units_.emplace_back(layers, "0", "1", cin, mid, 1, 1, 1, Activation::relu, bn);
  units_.emplace_back(layers, "3", "4", mid, mid, kernel, stride, mid, Activation::relu, bn);
  units_.emplace_back(layers, "6", "7", mid, cout, 1, 1, 1, Activation::none, bn);
}

Tensor InvertedResidual::forward(vk::Recorder& rec, const Tensor& x, nn::Tape* tape) const {
  const Tensor h =
      project().forward(rec, depthwise().forward(rec, expand().forward(rec, x, tape), tape), tape);
  return residual_ ? nn::add(rec, tape, h, x) : h;
}

MnasFpn::MnasFpn(const MnasFpnConfig& config) : config_(config) {
  config_.validate("backbone config");
  const auto d = config_.depths();
  ops::BatchNormParams bn;
  bn.eps = 1e-5f;  // torch's default, as torchvision's MNASNet
  bn.momentum = float(config_.bn_momentum);
  auto& conv0 = add_module<nn::Module>("conv0");
  stem_.emplace_back(conv0, "0", "1", 3, d[0], 3, 2, 1, Activation::relu, bn);
  stem_.emplace_back(conv0, "3", "4", d[0], d[0], 3, 1, d[0], Activation::relu, bn);
  stem_.emplace_back(conv0, "6", "7", d[0], d[1], 1, 1, 1, Activation::none, bn);
  struct StackSpec {
    nn::Module* parent;
    const char* full;
    int64_t cin, cout, kernel, expansion;
  };
  auto& conv1 = add_module<nn::Module>("conv1");
  auto& conv2 = add_module<nn::Module>("conv2");
  // torchvision _stack(in, out, kernel, stride 2, expansion, repeats 3); conv1 and conv2 are a stack each.
  nn::Module& stack0 = conv0.add_module<nn::Module>("8");
  const StackSpec specs[3] = {{&stack0, "conv0.8", d[1], d[2], 3, 3},
                              {&conv1, "conv1", d[2], d[3], 5, 3},
                              {&conv2, "conv2", d[3], d[4], 5, 6}};
  for (const StackSpec& s : specs) {
    std::vector<const InvertedResidual*> blocks;
    for (int b = 0; b < 3; ++b)
      blocks.push_back(&s.parent->add_module<InvertedResidual>(
          std::to_string(b), b == 0 ? s.cin : s.cout, s.cout, s.kernel, b == 0 ? 2 : 1, s.expansion, bn));
    stacks_.push_back(std::move(blocks));
    stack_names_.push_back(s.full);
  }
  inner1_ = &add_module<ConvUnit>("inner1", d[3], d[4], 1, 1, 1, true, Activation::none);
  inner2_ = &add_module<ConvUnit>("inner2", d[2], d[4], 1, 1, 1, true, Activation::none);
  out1_ = &add_module<ConvUnit>("out1", d[4], d[4], 1, 1, 1, false, Activation::none);
  out2_ = &add_module<ConvUnit>("out2", d[4], d[3], 3, 1, 1, false, Activation::none);
  out3_ = &add_module<ConvUnit>("out3", d[4], d[2], 3, 1, 1, false, Activation::none);
}

FpnOutputs MnasFpn::forward(vk::Recorder& rec, const Tensor& x, nn::Tape* tape) const {
  if (x.rank() != 4 || x.dim(1) != config_.height || x.dim(2) != config_.width || x.dim(3) != 3)
    throw Error("backbone: input '" + x.name() + "' is " + shape_string(x.shape()) + ", expected N x " +
                std::to_string(config_.height) + " x " + std::to_string(config_.width) + " x 3");
  Tensor h = x;
  for (const ConvBnAct& u : stem_) h = u.forward(rec, h, tape);
  Tensor levels[3];
  for (size_t s = 0; s < 3; ++s) {
    for (const InvertedResidual* b : stacks_[s]) h = b->forward(rec, h, tape);
    levels[s] = h;
  }
  FpnOutputs out;
  out.coarse = out1_->forward(rec, levels[2], tape);
  Tensor t = nn::upsample_nearest2x(rec, tape, levels[2], inner1_->forward(rec, levels[1], tape));
  out.mid = out2_->forward(rec, t, tape);
  t = nn::upsample_nearest2x(rec, tape, t, inner2_->forward(rec, levels[0], tape));
  out.fine = out3_->forward(rec, t, tape);
  return out;
}

void MnasFpn::prepare_inference(vk::Recorder& rec) const {
  for (const ConvBnAct& u : stem_) u.fold(rec);
  for (const auto& stack : stacks_)
    for (const InvertedResidual* b : stack)
      for (const ConvBnAct* u : {&b->expand(), &b->depthwise(), &b->project()}) u->fold(rec);
}

std::vector<ConvLayerInfo> MnasFpn::conv_layers() const {
  std::vector<ConvLayerInfo> layers;
  int64_t h = config_.height, w = config_.width;
  auto add_unit = [&](const std::string& name, const ConvUnit& u, const ConvBnAct* cb, const std::string& bn,
                      int64_t hin, int64_t win) {
    const ops::Conv2dParams& p = u.params();
    const int64_t ho = ops::conv2d_output_size(hin, p), wo = ops::conv2d_output_size(win, p);
    const double flops = 2.0 * double(ho * wo * u.cout()) * double(p.kernel * p.kernel * u.cin() / p.groups);
    layers.push_back({name, u.kind(), &u, cb, bn, hin, win, ho, wo, flops});
    return std::pair{ho, wo};
  };
  auto add = [&](const std::string& name, const ConvUnit& u, int64_t hin, int64_t win) {
    return add_unit(name, u, nullptr, "", hin, win);
  };
  // "conv0.8.1.layers.3" -> "conv0.8.1.layers.4": torchvision puts each BatchNorm2d right after its conv.
  auto add_bn = [&](const std::string& name, const ConvBnAct& cb, int64_t hin, int64_t win) {
    const size_t dot = name.rfind('.');
    const std::string bn = name.substr(0, dot + 1) + std::to_string(std::stoi(name.substr(dot + 1)) + 1);
    return add_unit(name, cb.conv(), &cb, bn, hin, win);
  };
  const char* stem_names[3] = {"conv0.0", "conv0.3", "conv0.6"};
  for (size_t i = 0; i < 3; ++i) std::tie(h, w) = add_bn(stem_names[i], stem_[i], h, w);
  int64_t level_h[3], level_w[3];
  for (size_t s = 0; s < 3; ++s) {
    for (size_t b = 0; b < 3; ++b) {
      const std::string prefix = stack_names_[s] + "." + std::to_string(b) + ".layers.";
      const InvertedResidual& blk = *stacks_[s][b];
      std::tie(h, w) = add_bn(prefix + "0", blk.expand(), h, w);
      std::tie(h, w) = add_bn(prefix + "3", blk.depthwise(), h, w);
      std::tie(h, w) = add_bn(prefix + "6", blk.project(), h, w);
    }
    level_h[s] = h;
    level_w[s] = w;
  }
  add("out1", *out1_, level_h[2], level_w[2]);
  add("inner1", *inner1_, level_h[1], level_w[1]);
  add("out2", *out2_, level_h[1], level_w[1]);
  add("inner2", *inner2_, level_h[0], level_w[0]);
  add("out3", *out3_, level_h[0], level_w[0]);
  return layers;
}

double MnasFpn::forward_flops_per_image() const {
  double total = 0;
  for (const ConvLayerInfo& l : conv_layers()) total += l.flops;
  return total;
}

}  // namespace uniplane::backbone
