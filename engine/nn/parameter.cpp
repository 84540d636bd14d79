#include "engine/nn/parameter.h"

#include <algorithm>
#include <set>

#include "engine/util/error.h"

namespace uniplane::nn {

namespace {
int64_t align_up(int64_t n, int64_t a) {
  return (n + a - 1) / a * a;
}
}  // namespace

ParameterArena::ParameterArena(vk::Context& ctx, std::vector<Parameter*> params, uint64_t seed,
                               std::vector<Buffer*> buffers)
    : ctx_(&ctx), params_(std::move(params)), buffers_(std::move(buffers)) {
  std::set<std::string> names;
  for (Parameter* p : params_) {
    if (!names.insert(p->name).second)
      throw Error("parameter arena: duplicate parameter name '" + p->name + "'");
    if (p->value.defined()) throw Error("parameter arena: '" + p->name + "' is already materialised");
    p->offset = padded_;
    padded_ += align_up(std::max<int64_t>(p->numel(), 1), kArenaAlign);
  }
  if (padded_ == 0) padded_ = kArenaAlign;  // a valid (empty) arena still binds
  if (padded_ > int64_t(UINT32_MAX)) throw Error("parameter arena: more than 2^32 elements");

  std::vector<float> init(size_t(padded_), 0.0f);
  std::vector<uint32_t> block_param(size_t(padded_ / kArenaAlign), 0);
  std::vector<float> param_info(std::max<size_t>(params_.size(), 1) * 4, 0.0f);
  for (size_t i = 0; i < params_.size(); ++i) {
    Parameter& p = *params_[i];
    Rng rng(seed, p.name);
    const std::vector<float> v = init_values(p.shape, p.init, rng);
    std::copy(v.begin(), v.end(), init.begin() + p.offset);
    const int64_t first = p.offset / kArenaAlign;
    const int64_t last = align_up(p.offset + std::max<int64_t>(p.numel(), 1), kArenaAlign) / kArenaAlign;
    for (int64_t b = first; b < last; ++b) block_param[size_t(b)] = uint32_t(i);
    param_info[i * 4 + 0] = p.decay ? 1.0f : 0.0f;
    param_info[i * 4 + 1] = 1.0f;
  }
  values_ = Tensor::from(ctx, {padded_}, init, "parameters");
  std::fill(init.begin(), init.end(), 0.0f);
  grads_ = Tensor::from(ctx, {padded_}, init, "parameter_grads");
  block_table_ = Tensor::from(ctx, {int64_t(block_param.size())}, block_param, "parameter_blocks");
  param_table_ = Tensor::from(ctx, {int64_t(param_info.size() / 4), 4}, param_info, "parameter_info");
  for (Parameter* p : params_) {
    p->value = values_.slice(p->offset, p->offset + p->numel()).reshape(p->shape);
    p->grad = grads_.slice(p->offset, p->offset + p->numel()).reshape(p->shape);
  }

  for (Buffer* b : buffers_) {
    if (!names.insert(b->name).second)
      throw Error("parameter arena: duplicate parameter or buffer name '" + b->name + "'");
    if (b->value.defined()) throw Error("parameter arena: buffer '" + b->name + "' is already materialised");
    b->offset = buffer_padded_;
    buffer_padded_ += align_up(std::max<int64_t>(b->numel(), 1), kArenaAlign);
  }
  if (buffer_padded_ == 0) buffer_padded_ = kArenaAlign;
  if (buffer_padded_ > int64_t(UINT32_MAX)) throw Error("parameter arena: more than 2^32 buffer elements");
  std::vector<float> fill(size_t(buffer_padded_), 0.0f);
  for (const Buffer* b : buffers_) std::fill_n(fill.begin() + b->offset, b->numel(), b->fill);
  buffer_values_ = Tensor::from(ctx, {buffer_padded_}, fill, "buffers");
  for (Buffer* b : buffers_)
    b->value = buffer_values_.slice(b->offset, b->offset + b->numel()).reshape(b->shape);
}

Buffer* ParameterArena::find_buffer(const std::string& name) const {
  for (Buffer* b : buffers_)
    if (b->name == name) return b;
  return nullptr;
}

Buffer& ParameterArena::buffer(const std::string& name) const {
  Buffer* b = find_buffer(name);
  if (!b) throw Error("parameter arena: no buffer named '" + name + "'");
  return *b;
}

Parameter* ParameterArena::find(const std::string& name) const {
  for (Parameter* p : params_)
    if (p->name == name) return p;
  return nullptr;
}

Parameter& ParameterArena::at(const std::string& name) const {
  Parameter* p = find(name);
  if (!p) throw Error("parameter arena: no parameter named '" + name + "'");
  return *p;
}

int64_t ParameterArena::numel() const {
  int64_t n = 0;
  for (const Parameter* p : params_) n += p->numel();
  return n;
}

void ParameterArena::zero_grad(vk::Recorder& rec) const {
  rec.fill(grads_.arg(), 0u);
}

}  // namespace uniplane::nn
