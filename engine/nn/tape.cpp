#include "engine/nn/tape.h"

#include "engine/ops/basic.h"
#include "engine/util/error.h"

namespace uniplane::nn {

Tape::Key Tape::key(const Tensor& t) {
  if (!t.defined()) throw Error("tape: undefined tensor");
  return {t.buffer().get(), t.offset(), t.numel(), int(t.dtype())};
}

void Tape::track(const Parameter& p) {
  if (!p.value.defined()) throw Error("tape: parameter '" + p.name + "' is not materialised");
  const Key k = key(p.value);
  leaves_[k] = p.value;
  tracked_.insert(k);
  param_grads_[k] = p.grad;
  grads_[k] = p.grad;
}

void Tape::track(const ParameterArena& arena) {
  for (const Parameter* p : arena.parameters()) track(*p);
}

void Tape::track(const Tensor& leaf) {
  leaves_[key(leaf)] = leaf;
  tracked_.insert(key(leaf));
}

bool Tape::requires_grad(const Tensor& t) const {
  return t.defined() && tracked_.count(key(t)) > 0;
}

void Tape::record(std::string op, std::vector<Tensor> outputs, Backward backward) {
  if (replayed_) throw Error("tape: recording '" + op + "' after backward(); clear() the tape first");
  Entry e{std::move(op), {}, std::move(outputs), std::move(backward)};
  for (const Tensor& t : e.keep) {
    e.outputs.push_back(key(t));
    tracked_.insert(e.outputs.back());
  }
  entries_.push_back(std::move(e));
}

void Tape::mark(std::string name, std::function<void(vk::Recorder&)> at_backward) {
  if (replayed_) throw Error("tape: mark '" + name + "' after backward(); clear() the tape first");
  Entry e{std::move(name), {}, {}, [f = std::move(at_backward)](vk::Recorder& rec, Tape&) { f(rec); }};
  e.always = true;
  entries_.push_back(std::move(e));
}

ops::GradOut Tape::grad_target(vk::Recorder& rec, const Tensor& t) {
  (void)rec;
  const Key k = key(t);
  auto it = grads_.find(k);
  if (it != grads_.end()) return {it->second.reshape(t.shape()), true};
  Tensor g = Tensor::empty(*ctx_, t.shape(), t.dtype(), "grad_" + t.name());
  grads_.emplace(k, g);
  return {g, false};
}

Tensor Tape::grad(vk::Recorder& rec, const Tensor& t) {
  const ops::GradOut g = grad_target(rec, t);
  if (!g.accumulate) ops::fill(rec, g.tensor, 0.0f);
  return g.tensor;
}

const Tensor* Tape::find_grad(const Tensor& t) const {
  auto it = grads_.find(key(t));
  return it == grads_.end() ? nullptr : &it->second;
}

void Tape::backward(vk::Recorder& rec, const Tensor& root) {
  if (replayed_) throw Error("tape: backward() called twice without clear()");
  if (root.numel() != 1 || root.dtype() != DType::f32)
    throw Error("tape: backward() needs a one-element f32 root, got '" + root.name() + "' (" +
                shape_string(root.shape()) + ")");
  replayed_ = true;
  const ops::GradOut seed = grad_target(rec, root);
  if (seed.accumulate) throw Error("tape: the root '" + root.name() + "' already has a gradient");
  ops::fill(rec, seed.tensor, 1.0f);
  for (auto it = entries_.rbegin(); it != entries_.rend(); ++it) {
    bool reached = it->always;
    for (const Key& k : it->outputs) reached = reached || grads_.count(k) > 0;
    if (reached) it->backward(rec, *this);
  }
}

void Tape::clear() {
  entries_.clear();
  grads_ = param_grads_;
  tracked_.clear();
  for (const auto& [k, t] : leaves_) tracked_.insert(k);
  replayed_ = false;
}

const std::vector<std::string> Tape::op_names() const {
  std::vector<std::string> out;
  for (const Entry& e : entries_) out.push_back(e.op);
  return out;
}

}  // namespace uniplane::nn
