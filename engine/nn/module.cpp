#include "engine/nn/module.h"

#include "engine/util/error.h"

namespace uniplane::nn {

namespace {
void check_local_name(const std::string& name, const char* what) {
  if (name.empty() || name.find('.') != std::string::npos)
    throw Error(std::string("module: ") + what + " name '" + name + "' must be non-empty and contain no '.'");
}
}  // namespace

void Module::check_new_name(const std::string& name, const char* what) const {
  check_local_name(name, what);
  if (arena_) throw Error(std::string("module: cannot add ") + what + " '" + name + "' after materialize()");
  auto local = [](const std::string& n) { return n.substr(n.rfind('.') + 1); };
  for (const Parameter& p : params_)
    if (local(p.name) == name) throw Error("module: '" + name + "' declared twice");
  for (const Buffer& b : buffers_)
    if (local(b.name) == name) throw Error("module: '" + name + "' declared twice");
}

Parameter& Module::add_parameter(const std::string& name, Shape shape, Init init, bool decay) {
  check_new_name(name, "parameter");
  Parameter& p = params_.emplace_back();
  p.name = name;
  p.shape = std::move(shape);
  p.init = init;
  p.decay = decay;
  return p;
}

Buffer& Module::add_buffer(const std::string& name, Shape shape, float fill) {
  check_new_name(name, "buffer");
  Buffer& b = buffers_.emplace_back();
  b.name = name;
  b.shape = std::move(shape);
  b.fill = fill;
  return b;
}

void Module::adopt(const std::string& name, std::unique_ptr<Module> child) {
  check_local_name(name, "child module");
  for (const auto& c : children_)
    if (c.first == name) throw Error("module: child '" + name + "' declared twice");
  child->has_parent_ = true;
  children_.emplace_back(name, std::move(child));
}

void Module::collect(const std::string& prefix, std::vector<Parameter*>& out) {
  for (Parameter& p : params_) {
    // Names are local until materialisation rewrites them to full paths; compute from the local part.
    const std::string local = p.name.substr(p.name.rfind('.') + 1);
    if (!arena_ && !p.value.defined()) p.name = prefix + local;
    out.push_back(&p);
  }
  for (auto& [name, child] : children_) child->collect(prefix + name + ".", out);
}

void Module::collect(const std::string& prefix, std::vector<Buffer*>& out) {
  for (Buffer& b : buffers_) {
    const std::string local = b.name.substr(b.name.rfind('.') + 1);
    if (!arena_ && !b.value.defined()) b.name = prefix + local;
    out.push_back(&b);
  }
  for (auto& [name, child] : children_) child->collect(prefix + name + ".", out);
}

std::vector<Buffer*> Module::buffers() {
  std::vector<Buffer*> out;
  collect("", out);
  return out;
}

std::vector<Parameter*> Module::parameters() {
  std::vector<Parameter*> out;
  collect("", out);
  return out;
}

std::vector<std::pair<std::string, Module*>> Module::children() const {
  std::vector<std::pair<std::string, Module*>> out;
  for (const auto& [name, child] : children_) out.emplace_back(name, child.get());
  return out;
}

ParameterArena& Module::materialize(vk::Context& ctx, uint64_t seed) {
  if (has_parent_) throw Error("module: materialize() is called on the root module only");
  if (arena_) throw Error("module: materialize() called twice");
  owned_arena_ = std::make_unique<ParameterArena>(ctx, parameters(), seed, buffers());
  share_arena(owned_arena_.get());
  return *arena_;
}

void Module::share_arena(ParameterArena* arena) {
  arena_ = arena;
  for (auto& c : children_) c.second->share_arena(arena);
}

ParameterArena& Module::arena() const {
  if (!arena_) throw Error("module: parameters are not materialised (call materialize() on the root)");
  return *arena_;
}

void Module::train(bool on) {
  training_ = on;
  for (auto& c : children_) c.second->train(on);
}

}  // namespace uniplane::nn
