// The building blocks of the per-level sparse U-Net (sparse_unet.h), named as torchsparse / PlanarRecon
// name them (models/modules.py) so a state dict maps one to one:
//   SparseConv      "kernel" (K, Cin, Cout): torchsparse's Conv3d weight layout; no bias (a norm follows).
//                   The offset order is the engine's (engine/ops/kernel_map.h): an import from torchsparse
//                   must permute K. A 1x1x1 conv keeps K = 1 (torchsparse stores it as (Cin, Cout)).
//   SparseNorm      "weight", "bias" (C): group norm's gamma and beta, where PlanarRecon has BatchNorm
//                   (no running statistics: see sparse_unet_config.h for why group norm).
//   ConvBlock       "net.0" conv, "net.1" norm, then ReLU: BasicConvolutionBlock (2x2x2 stride 2) and
//                   BasicDeconvolutionBlock (2x2x2 transposed).
//   ResidualBlock   "net.0" conv3, "net.1" norm, ReLU, "net.3" conv3, "net.4" norm; "downsample.0" 1x1 conv
//                   + "downsample.1" norm when Cin != Cout (else the identity); ReLU of the sum.
//   PointTransform  "0" Linear (weight (out, in), bias), "1" norm, then ReLU: SPVCNN's point_transforms.
// Weights: Kaiming (He) normal over fan_in = K · Cin, as for ReLU networks; norms start at gamma 1, beta 0.
#pragma once

#include <cstdint>

#include "engine/nn/module.h"
#include "engine/nn/tape.h"
#include "engine/ops/kernel_map.h"
#include "engine/tensor.h"

namespace uniplane::volume_net {

class SparseConv : public nn::Module {
 public:
  SparseConv(int kernel_volume, int64_t cin, int64_t cout);
  // (map.n_out, Cout) = conv(x (map.n_in, Cin)) through the kernel map.
  Tensor forward(vk::Recorder& rec, nn::Tape* tape, const Tensor& x, const ops::KernelMap& map) const;
  nn::Parameter& kernel() const { return *kernel_; }
  int kernel_volume() const { return int(kernel_->shape[0]); }
  int64_t cin() const { return kernel_->shape[1]; }
  int64_t cout() const { return kernel_->shape[2]; }

 private:
  nn::Parameter* kernel_;
};

class SparseNorm : public nn::Module {
 public:
  SparseNorm(int64_t channels, int groups, double eps);
  Tensor forward(vk::Recorder& rec, nn::Tape* tape, const Tensor& x) const;
  // relu?(norm(x) + residual) in the norm's apply pass; residual may be undefined.
  Tensor forward(vk::Recorder& rec, nn::Tape* tape, const Tensor& x, const Tensor& residual, bool relu) const;
  nn::Parameter& gamma() const { return *gamma_; }
  nn::Parameter& beta() const { return *beta_; }
  int groups() const { return groups_; }
  double eps() const { return eps_; }

 private:
  nn::Parameter* gamma_;
  nn::Parameter* beta_;
  int groups_;
  double eps_;
};

struct NormOptions {
  int groups = 8;
  double eps = 1e-5;
};

// relu(norm(conv(x))). Layers "net.0" and "net.1", or "0" and "1" with nested = false (PlanarRecon's stem
// is a plain Sequential(conv, bn, relu)).
class ConvBlock : public nn::Module {
 public:
  ConvBlock(int kernel_volume, int64_t cin, int64_t cout, const NormOptions& norm, bool nested = true);
  Tensor forward(vk::Recorder& rec, nn::Tape* tape, const Tensor& x, const ops::KernelMap& map) const;
  const SparseConv& conv() const { return *conv_; }
  const SparseNorm& norm() const { return *norm_; }

 private:
  SparseConv* conv_;
  SparseNorm* norm_;
};

class ResidualBlock : public nn::Module {
 public:
  ResidualBlock(int64_t cin, int64_t cout, const NormOptions& norm);
  // subm: the 3x3x3 map of the block's set; identity: its 1x1x1 map (used only with a projection).
  Tensor forward(vk::Recorder& rec, nn::Tape* tape, const Tensor& x, const ops::KernelMap& subm,
                 const ops::KernelMap& identity) const;
  const SparseConv& conv1() const { return *conv1_; }
  const SparseNorm& norm1() const { return *norm1_; }
  const SparseConv& conv2() const { return *conv2_; }
  const SparseNorm& norm2() const { return *norm2_; }
  const SparseConv* projection() const { return proj_; }  // null: identity shortcut
  const SparseNorm* projection_norm() const { return proj_norm_; }

 private:
  SparseConv *conv1_, *conv2_, *proj_ = nullptr;
  SparseNorm *norm1_, *norm2_, *proj_norm_ = nullptr;
};

class PointTransform : public nn::Module {
 public:
  PointTransform(int64_t cin, int64_t cout, const NormOptions& norm);
  Tensor forward(vk::Recorder& rec, nn::Tape* tape, const Tensor& x) const;
  nn::Parameter& weight() const { return *weight_; }
  nn::Parameter& bias() const { return *bias_; }
  const SparseNorm& norm() const { return *norm_; }

 private:
  nn::Parameter* weight_;
  nn::Parameter* bias_;
  SparseNorm* norm_;
};

}  // namespace uniplane::volume_net
