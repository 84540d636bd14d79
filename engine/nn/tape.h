// The backward tape. Ops called with a Tape record, in forward order, a closure that runs their
// backward functions; Tape::backward replays those closures in reverse. Gradients accumulate (+=):
// into the parameters' gradient views (set up by track(); zero them with zero_grad before each step)
// and into gradient tensors for intermediates, which the tape allocates on first use.
//
// A gradient is keyed by the tensor's buffer, byte offset, element count and dtype, so a reshape of a
// tensor shares its gradient (the elements are the same, in the same order), while a slice is a
// different tensor: an op that reads a slice must route its gradient explicitly. The tape holds every
// tracked leaf and recorded output until clear(), so no key can be reused by a new allocation.
//
// Ops called without a tape (nullptr) record nothing and allocate nothing extra. No op hides its own
// autograd: each op family exposes forward and backward functions, and the tape-aware wrappers in
// functional.h call them.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "engine/nn/parameter.h"
#include "engine/ops/grad_out.h"
#include "engine/tensor.h"

namespace uniplane::nn {

class Tape {
 public:
  using Backward = std::function<void(vk::Recorder&, Tape&)>;

  explicit Tape(vk::Context& ctx) : ctx_(&ctx) {}
  Tape(const Tape&) = delete;
  Tape& operator=(const Tape&) = delete;

  // Gradients of these parameters accumulate into their grad views.
  void track(const Parameter& p);
  void track(const ParameterArena& arena);
  // Any tensor may also be tracked as a leaf (e.g. an input whose gradient a test wants).
  void track(const Tensor& leaf);

  // True for tracked leaves and outputs of recorded ops. Wrappers record only if some input requires grad.
  bool requires_grad(const Tensor& t) const;

  // Records an op: `outputs` will require grad; `backward` runs during backward() if any of them has
  // received a gradient by then.
  void record(std::string op, std::vector<Tensor> outputs, Backward backward);
  // A named point between recorded ops: `at_backward` always runs when backward() passes it, after the
  // backwards of everything recorded later and before those of everything recorded earlier (profiling
  // uses it to tell apart the backward of each forward stage).
  void mark(std::string name, std::function<void(vk::Recorder&)> at_backward);

  // d(root)/d(t), for accumulating into: zero-filled (a fill recorded in rec) when first created.
  Tensor grad(vk::Recorder& rec, const Tensor& t);
  // For ops that can either overwrite or accumulate (GEMM's beta, a shader's accumulate flag): on
  // first use the tensor is allocated but not filled, and accumulate is false; the op must then write
  // every element. The tensor has t's shape (a reshape of t shares the elements but gets its own shape).
  ops::GradOut grad_target(vk::Recorder& rec, const Tensor& t);
  // The gradient accumulated so far for t, or nullptr (an op's output that nothing downstream used).
  // Valid until clear(). Its shape is that of whichever view of t first received a gradient; backward
  // closures use nn::upstream (tape_grads.h), which gives it in t's own shape.
  const Tensor* find_grad(const Tensor& t) const;

  // Seeds d(root)/d(root) = 1 for a one-element `root` and replays the recorded backwards in reverse.
  // The tape can be replayed once; clear() it (after the recorder has been submitted) for the next step.
  void backward(vk::Recorder& rec, const Tensor& root);
  void clear();

  size_t size() const { return entries_.size(); }
  const std::vector<std::string> op_names() const;
  vk::Context& context() const { return *ctx_; }

 private:
  using Key = std::tuple<const void*, VkDeviceSize, int64_t, int>;
  static Key key(const Tensor& t);
  struct Entry {
    std::string op;
    std::vector<Key> outputs;
    std::vector<Tensor> keep;  // the outputs, alive while their keys are in use
    Backward backward;
    bool always = false;  // a mark(): runs whether or not a gradient reached it
  };

  vk::Context* ctx_;
  std::vector<Entry> entries_;
  std::map<Key, Tensor> param_grads_;  // kept across clear()
  std::map<Key, Tensor> leaves_;       // kept (and kept alive) across clear()
  std::map<Key, Tensor> grads_;        // this step's: parameters (their views) and intermediates
  std::set<Key> tracked_;              // requires grad: leaves and recorded outputs
  bool replayed_ = false;
};

}  // namespace uniplane::nn
