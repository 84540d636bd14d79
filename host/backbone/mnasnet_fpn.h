// PlanarRecon's 2D backbone (models/backbone.py MnasMulti), assembled from engine modules: the stem and
// layers 0-10 of torchvision's mnasnet<alpha> and a three-level FPN. Channels-last images N x H x W x 3
// (already normalised with the ImageNet mean and std, as PlanarRecon does before the backbone).
//
//   conv0 = layers 0-8 : 3x3 s2 conv 3->d0, ReLU; 3x3 depthwise d0, ReLU; 1x1 d0->d1;
//                         stack(d1 -> d2, k3, s2, expansion 3, 3 blocks)            -> d2 @ 1/4
//   conv1 = layer 9    : stack(d2 -> d3, k5, s2, expansion 3, 3 blocks)             -> d3 @ 1/8
//   conv2 = layer 10   : stack(d3 -> d4, k5, s2, expansion 6, 3 blocks)             -> d4 @ 1/16
//   (d = MnasFpnConfig::depths(): 32, 16, 24, 40, 80 at alpha 1.) An inverted-residual block is
//   1x1 expand + ReLU, k x k depthwise (stride on the first block of a stack) + ReLU, 1x1 project, plus
//   the input when stride 1 and in == out.
//   FPN: coarse = out1(conv2) (1x1 d4->d4, no bias)
//        t = up2(conv2) + inner1(conv1) (1x1 d3->d4, bias);   mid  = out2(t) (3x3 d4->d3, no bias)
//        t = up2(t) + inner2(conv0)     (1x1 d2->d4, bias);   fine = out3(t) (3x3 d4->d2, no bias)
//
// Batch norm: every conv of the MNASNet part is followed by a BatchNorm2d in torchvision, and here too
// (ConvBnAct: conv without bias -> nn::BatchNorm, activation fused). train(): the norms use the batch
// statistics over N H W and update their running statistics (torch's momentum rule; momentum from the
// config); eval(): the running statistics are folded into the convs (ops::batch_norm_fold), so
// inference runs one fused conv per layer. The folded weights are cached and refolded when the arena's
// version() moves (optimizer steps, checkpoint loads, training forwards); after writing parameter or
// buffer values directly, call arena().touch() or prepare_inference(). Eval mode has no backward.
// Parameter and buffer names (safetensors, nn::save_checkpoint / load_checkpoint) are PlanarRecon's state
// dict without the "backbone2d." prefix (with it when this module is a child named "backbone2d"):
//   conv0.0.weight, conv0.1.{weight,bias,running_mean,running_var,num_batches_tracked},
//   conv0.3 / conv0.4, conv0.6 / conv0.7 (conv / norm), and per inverted residual
//   conv0.8.<b>.layers.{0,3,6}.weight with norms layers.{1,4,7}.*, conv1.<b>.layers..., conv2.<b>.layers...
//   inner1.{weight,bias}  inner2.{weight,bias}  out1.weight  out2.weight  out3.weight  (no norms)
// Weights are Cout x k x k x Cin/groups (torch's OIHW with the channel axis last).
// Init (training from scratch): He/Kaiming normal over fan_in = k k Cin/groups, biases zero; norms
// gamma 1, beta 0, running mean 0, running var 1.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <deque>

#include "engine/nn/functional_batch_norm.h"
#include "engine/nn/module.h"
#include "engine/nn/tape.h"
#include "engine/ops/conv2d.h"
#include "host/backbone/mnasnet_fpn_config.h"

namespace uniplane::backbone {

// Which kernel family a convolution is, for the profiler split and FLOP tables.
enum class ConvKind { dense3x3, pointwise1x1, depthwise3x3, depthwise5x5 };
const char* conv_kind_name(ConvKind k);

// One convolution with optional bias and fused activation.
class ConvUnit : public nn::Module {
 public:
  ConvUnit(int64_t cin, int64_t cout, int64_t kernel, int64_t stride, int64_t groups, bool bias,
           ops::Activation act);
  Tensor forward(vk::Recorder& rec, const Tensor& x, nn::Tape* tape) const;

  int64_t cin() const { return cin_; }
  int64_t cout() const { return weight_->shape[0]; }
  const ops::Conv2dParams& params() const { return params_; }
  nn::Parameter& weight() const { return *weight_; }
  nn::Parameter* bias() const { return bias_; }
  ConvKind kind() const;

 private:
  int64_t cin_;
  ops::Conv2dParams params_;
  nn::Parameter* weight_;
  nn::Parameter* bias_ = nullptr;
};

// torchvision's Conv2d(bias=False), BatchNorm2d, activation: the conv and the norm are sibling modules of
// `parent` (named e.g. "0" and "1"). Training: conv -> batch norm (batch statistics) with the activation
// fused into the norm's passes, on the tape. Eval: one conv with the folded weights and the activation
// fused; refolds (recorded into the forward's recorder) when the arena's version() differs from the one
// last folded at.
class ConvBnAct {
 public:
  ConvBnAct(nn::Module& parent, const std::string& conv_name, const std::string& bn_name, int64_t cin,
            int64_t cout, int64_t kernel, int64_t stride, int64_t groups, ops::Activation act,
            const ops::BatchNormParams& bn);
  ConvBnAct(const ConvBnAct&) = delete;
  ConvBnAct& operator=(const ConvBnAct&) = delete;

  Tensor forward(vk::Recorder& rec, const Tensor& x, nn::Tape* tape) const;
  // Records the fold of the current running statistics now (the eval forward does it when stale). The
  // cache counts a recorded fold as done: if that recorder is dropped unsubmitted, fold again (or call
  // MnasFpn::prepare_inference).
  void fold(vk::Recorder& rec) const;

  const ConvUnit& conv() const { return *conv_; }
  const nn::BatchNorm& bn() const { return *bn_; }
  ops::Activation activation() const { return act_; }
  const Tensor& folded_weight() const { return folded_weight_; }  // undefined before the first fold
  const Tensor& folded_bias() const { return folded_bias_; }

 private:
  ConvUnit* conv_;
  nn::BatchNorm* bn_;
  ops::Activation act_;
  // Derived from the parameters (a cache, hence mutable): valid while folded_version_ is current.
  mutable Tensor folded_weight_, folded_bias_;
  mutable bool folded_ = false;
  mutable uint64_t folded_version_ = 0;
};

class InvertedResidual : public nn::Module {
 public:
  InvertedResidual(int64_t cin, int64_t cout, int64_t kernel, int64_t stride, int64_t expansion,
                   const ops::BatchNormParams& bn);
  Tensor forward(vk::Recorder& rec, const Tensor& x, nn::Tape* tape) const;
  bool residual() const { return residual_; }
  const ConvBnAct& expand() const { return units_[0]; }
  const ConvBnAct& depthwise() const { return units_[1]; }
  const ConvBnAct& project() const { return units_[2]; }

 private:
  std::deque<ConvBnAct> units_;  // expand (layers.0/1), depthwise (3/4), project (6/7)
  bool residual_;
};

struct FpnOutputs {
  Tensor fine;    // N x H/4  x W/4  x d2   (24 at alpha 1)
  Tensor mid;     // N x H/8  x W/8  x d3   (40)
  Tensor coarse;  // N x H/16 x W/16 x d4   (80)
};

// A convolution as it runs at the configured input size: for FLOP tables and the benchmark.
struct ConvLayerInfo {
  std::string name;  // the parameter prefix, e.g. "conv1.0.layers.3"
  ConvKind kind;
  const ConvUnit* unit;
  const ConvBnAct* conv_bn;  // with its norm (the MNASNet part), null in the FPN
  std::string bn_name;       // the norm's prefix, e.g. "conv1.0.layers.4"; empty in the FPN
  int64_t hin, win, hout, wout;
  double flops;  // per image: 2 Hout Wout Cout k k Cin/groups
};

class MnasFpn : public nn::Module {
 public:
  explicit MnasFpn(const MnasFpnConfig& config);
  // x N x height x width x 3 (the config's size). In training mode, with a tape, records the backward.
  FpnOutputs forward(vk::Recorder& rec, const Tensor& x, nn::Tape* tape = nullptr) const;
  // Records the fold of every batch norm into its conv now, so the next eval forwards need none.
  void prepare_inference(vk::Recorder& rec) const;

  const MnasFpnConfig& config() const { return config_; }
  // Every convolution in forward order, with its sizes at the config's input size.
  std::vector<ConvLayerInfo> conv_layers() const;
  double forward_flops_per_image() const;  // convolutions only (the adds and upsamples are < 0.5 %)

  // The building blocks, for tests and the reference.
  const std::deque<ConvBnAct>& stem() const { return stem_; }  // conv0.0/1, conv0.3/4, conv0.6/7
  const std::vector<std::vector<const InvertedResidual*>>& stacks() const { return stacks_; }  // 3 stacks
  const ConvUnit& inner1() const { return *inner1_; }
  const ConvUnit& inner2() const { return *inner2_; }
  const ConvUnit& out1() const { return *out1_; }
  const ConvUnit& out2() const { return *out2_; }
  const ConvUnit& out3() const { return *out3_; }

 private:
  MnasFpnConfig config_;
  std::deque<ConvBnAct> stem_;
  std::vector<std::vector<const InvertedResidual*>> stacks_;
  std::vector<std::string> stack_names_;  // "conv0.8", "conv1", "conv2"
  ConvUnit *inner1_, *inner2_, *out1_, *out2_, *out3_;
};

}  // namespace uniplane::backbone
