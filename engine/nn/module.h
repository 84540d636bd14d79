// Modules: a tree of named parameters, buffers and child modules, PyTorch-style names
// ("encoder.fc1.weight", "bn.running_mean"). Parameters and buffers are declared in constructors and
// materialised once, on the root, into one ParameterArena (see parameter.h); every module of the tree
// then reaches that arena through arena(). Modules are neither copyable nor movable: children and the arena
// hold pointers into them.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "engine/nn/parameter.h"

namespace uniplane::nn {

class Module {
 public:
  Module() = default;
  virtual ~Module() = default;
  Module(const Module&) = delete;
  Module& operator=(const Module&) = delete;

  // Declares a parameter named `name` within this module (no dots). Returned reference stays valid.
  Parameter& add_parameter(const std::string& name, Shape shape, Init init, bool decay = true);
  // Declares a non-trainable buffer (no gradient, no optimizer update; saved with checkpoints).
  Buffer& add_buffer(const std::string& name, Shape shape, float fill);
  // Creates and owns a child module.
  template <typename M, typename... Args>
  M& add_module(const std::string& name, Args&&... args) {
    auto child = std::make_unique<M>(std::forward<Args>(args)...);
    M& ref = *child;
    adopt(name, std::move(child));
    return ref;
  }

  // Own parameters first, then each child's, depth first in declaration order; names are full paths.
  std::vector<Parameter*> parameters();
  std::vector<Buffer*> buffers();  // same order and naming as parameters()
  std::vector<std::pair<std::string, Module*>> children() const;

  // Allocates the arena for the whole tree (root only, once) and initialises it from `seed`.
  ParameterArena& materialize(vk::Context& ctx, uint64_t seed);
  bool materialized() const { return arena_ != nullptr; }
  // The tree's arena, from any module of a materialised tree; throws unless materialised.
  ParameterArena& arena() const;

  void train(bool on = true);
  void eval() { train(false); }
  bool training() const { return training_; }

  void zero_grad(vk::Recorder& rec) const { arena().zero_grad(rec); }

 private:
  void adopt(const std::string& name, std::unique_ptr<Module> child);
  void collect(const std::string& prefix, std::vector<Parameter*>& out);
  void collect(const std::string& prefix, std::vector<Buffer*>& out);
  void check_new_name(const std::string& name, const char* what) const;
  void share_arena(ParameterArena* arena);

  std::deque<Parameter> params_;  // deque: stable addresses
  std::deque<Buffer> buffers_;
  std::vector<std::pair<std::string, std::unique_ptr<Module>>> children_;
  std::unique_ptr<ParameterArena> owned_arena_;  // the root's
  ParameterArena* arena_ = nullptr;              // the root's, in every module of the tree
  bool has_parent_ = false;
  bool training_ = true;
};

}  // namespace uniplane::nn
