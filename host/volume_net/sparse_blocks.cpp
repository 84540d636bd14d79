#include "host/volume_net/sparse_blocks.h"

#include <string>

#include "engine/nn/functional_linear.h"
#include "engine/nn/functional_sparse.h"
#include "engine/util/error.h"

namespace uniplane::volume_net {

namespace {

using ops::Activation;

}  // namespace

SparseConv::SparseConv(int kernel_volume, int64_t cin, int64_t cout) {
  kernel_ =
      &add_parameter("kernel", {kernel_volume, cin, cout}, nn::Init::kaiming_normal(kernel_volume * cin));
}

Tensor SparseConv::forward(vk::Recorder& rec, nn::Tape* tape, const Tensor& x,
                           const ops::KernelMap& map) const {
  if (map.kernel_volume != kernel_volume())
    throw Error("sparse conv '" + kernel_->name + "': a kernel of " + std::to_string(kernel_volume()) +
                " offsets given a map of " + std::to_string(map.kernel_volume));
  if (x.rank() != 2 || x.dim(0) != map.n_in || x.dim(1) != cin())
    throw Error("sparse conv '" + kernel_->name + "': input is " + shape_string(x.shape()) + ", expected (" +
                std::to_string(map.n_in) + ", " + std::to_string(cin()) + ")");
  return nn::sparse_conv(rec, tape, x, kernel_->value, Tensor(), map.nbr, map.nbr_t, Activation::none);
}

SparseNorm::SparseNorm(int64_t channels, int groups, double eps) : groups_(groups), eps_(eps) {
  if (groups < 1 || channels % groups != 0)
    throw Error("sparse norm: " + std::to_string(channels) + " channels do not split into " +
                std::to_string(groups) + " groups");
  gamma_ = &add_parameter("weight", {channels}, nn::Init::constant(1), false);
  beta_ = &add_parameter("bias", {channels}, nn::Init::zeros(), false);
}

Tensor SparseNorm::forward(vk::Recorder& rec, nn::Tape* tape, const Tensor& x) const {
  return nn::group_norm(rec, tape, x, gamma_->value, beta_->value, groups_, float(eps_));
}

Tensor SparseNorm::forward(vk::Recorder& rec, nn::Tape* tape, const Tensor& x, const Tensor& residual,
                           bool relu) const {
  return nn::group_norm_act(rec, tape, x, gamma_->value, beta_->value, groups_, float(eps_), residual, relu);
}

ConvBlock::ConvBlock(int kernel_volume, int64_t cin, int64_t cout, const NormOptions& norm, bool nested) {
  nn::Module& net = nested ? add_module<nn::Module>("net") : *this;
  conv_ = &net.add_module<SparseConv>("0", kernel_volume, cin, cout);
  norm_ = &net.add_module<SparseNorm>("1", cout, norm.groups, norm.eps);
}

Tensor ConvBlock::forward(vk::Recorder& rec, nn::Tape* tape, const Tensor& x,
                          const ops::KernelMap& map) const {
  return norm_->forward(rec, tape, conv_->forward(rec, tape, x, map), Tensor(), true);
}

ResidualBlock::ResidualBlock(int64_t cin, int64_t cout, const NormOptions& norm) {
  auto& net = add_module<nn::Module>("net");
  conv1_ = &net.add_module<SparseConv>("0", 27, cin, cout);
  norm1_ = &net.add_module<SparseNorm>("1", cout, norm.groups, norm.eps);
  conv2_ = &net.add_module<SparseConv>("3", 27, cout, cout);
  norm2_ = &net.add_module<SparseNorm>("4", cout, norm.groups, norm.eps);
  if (cin != cout) {
    auto& down = add_module<nn::Module>("downsample");
    proj_ = &down.add_module<SparseConv>("0", 1, cin, cout);
    proj_norm_ = &down.add_module<SparseNorm>("1", cout, norm.groups, norm.eps);
  }
}

Tensor ResidualBlock::forward(vk::Recorder& rec, nn::Tape* tape, const Tensor& x, const ops::KernelMap& subm,
                              const ops::KernelMap& identity) const {
  // The ReLUs and the residual add run in the norms' apply passes.
  const Tensor h = norm1_->forward(rec, tape, conv1_->forward(rec, tape, x, subm), Tensor(), true);
  const Tensor main = conv2_->forward(rec, tape, h, subm);
  const Tensor shortcut = proj_ ? proj_norm_->forward(rec, tape, proj_->forward(rec, tape, x, identity)) : x;
  return norm2_->forward(rec, tape, main, shortcut, true);
}

PointTransform::PointTransform(int64_t cin, int64_t cout, const NormOptions& norm) {
  auto& linear = add_module<nn::Module>("0");
  weight_ = &linear.add_parameter("weight", {cout, cin}, nn::Init::kaiming_normal(cin));
  bias_ = &linear.add_parameter("bias", {cout}, nn::Init::zeros(), false);
  norm_ = &add_module<SparseNorm>("1", cout, norm.groups, norm.eps);
}

Tensor PointTransform::forward(vk::Recorder& rec, nn::Tape* tape, const Tensor& x) const {
  const Tensor h = nn::linear(rec, tape, x, *weight_, bias_, Activation::none);
  return norm_->forward(rec, tape, h, Tensor(), true);
}

}  // namespace uniplane::volume_net
