// Trainable parameters and the flat arena that stores them.
//
// A Parameter is declared by a Module (name, shape, init) and materialised by the root module into a
// ParameterArena: all values live in one flat f32 buffer and all gradients in another, each parameter a
// view at an offset aligned to kArenaAlign elements (zero padding between). Optimizers therefore update
// every parameter in one dispatch over the flat buffers, with a small table giving each block of
// kArenaAlign elements its parameter (for per-parameter weight decay).
//
// Buffers (batch norm's running statistics) are non-trainable state: declared like parameters, saved and
// loaded with them (checkpoint.h), but stored in a third flat buffer with no gradient, so optimizers and
// gradient clipping, which work on the value and gradient buffers, never see them.
//
// version() counts writes that may change values or buffers (optimizer steps, checkpoint loads,
// training-mode batch norms updating their running statistics, and touch() by anyone uploading into a
// view directly), so derived data such as batch norm folded into a convolution knows when to refresh.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/nn/init.h"
#include "engine/tensor.h"

namespace uniplane::nn {

constexpr int64_t kArenaAlign = 256;  // elements; = the optimizers' block and workgroup size

struct Parameter {
  std::string name;  // dotted path from the root module ("encoder.fc1.weight") once materialised
  Shape shape;
  Init init;
  bool decay = true;  // weight decay applies (biases and norms usually opt out)
  Tensor value;       // views into the arena (undefined before materialisation)
  Tensor grad;
  int64_t offset = 0;  // element offset in the arena's flat buffers

  int64_t numel() const { return shape_numel(shape); }
};

// Non-trainable state: filled with `fill` at materialisation, no gradient, no optimizer update.
struct Buffer {
  std::string name;  // dotted path from the root module once materialised
  Shape shape;
  float fill = 0;
  Tensor value;        // view into the arena's buffer storage
  int64_t offset = 0;  // element offset in that flat storage

  int64_t numel() const { return shape_numel(shape); }
};

class ParameterArena {
 public:
  // Lays out `params` in order, allocates the flat value and gradient buffers, initialises each value
  // from Rng(seed, parameter name) (so one parameter's init does not depend on the others), zeroes the
  // gradients, and points every Parameter's value/grad at its view. `buffers` get their own flat storage
  // (same alignment), filled with their fill values; names must be unique across parameters and buffers.
  ParameterArena(vk::Context& ctx, std::vector<Parameter*> params, uint64_t seed,
                 std::vector<Buffer*> buffers = {});
  ParameterArena(const ParameterArena&) = delete;
  ParameterArena& operator=(const ParameterArena&) = delete;

  vk::Context& context() const { return *ctx_; }
  const std::vector<Parameter*>& parameters() const { return params_; }
  Parameter* find(const std::string& name) const;  // null if absent
  Parameter& at(const std::string& name) const;    // throws naming the parameter
  const std::vector<Buffer*>& buffers() const { return buffers_; }
  Buffer* find_buffer(const std::string& name) const;             // null if absent
  Buffer& buffer(const std::string& name) const;                  // throws naming the buffer
  const Tensor& buffer_values() const { return buffer_values_; }  // flat, buffer_padded_numel() elements
  int64_t buffer_padded_numel() const { return buffer_padded_; }

  uint64_t version() const { return version_; }
  void touch() { ++version_; }  // values or buffers were (or will be, in recorded work) rewritten

  const Tensor& values() const { return values_; }  // flat, padded_numel() elements
  const Tensor& grads() const { return grads_; }
  int64_t padded_numel() const { return padded_; }
  int64_t numel() const;  // sum of parameter sizes (no padding)
  int64_t blocks() const { return padded_ / kArenaAlign; }

  // GPU tables for the optimizers: u32 parameter index per block, and per parameter a vec4
  // (x: weight-decay multiplier 0/1, y: learning-rate multiplier, z, w: unused).
  const Tensor& block_table() const { return block_table_; }
  const Tensor& param_table() const { return param_table_; }

  void zero_grad(vk::Recorder& rec) const;  // one vkCmdFillBuffer over the flat gradients

 private:
  vk::Context* ctx_;
  std::vector<Parameter*> params_;
  std::vector<Buffer*> buffers_;
  int64_t padded_ = 0, buffer_padded_ = 0;
  uint64_t version_ = 0;
  Tensor values_, grads_, block_table_, param_table_, buffer_values_;
};

}  // namespace uniplane::nn
