#include "engine/nn/checkpoint.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <utility>
#include <vector>

#include "engine/nn/safetensors.h"
#include "engine/nn/safetensors_values.h"
#include "engine/util/error.h"

namespace uniplane::nn {

namespace {

std::string state_name(const std::string& state, const Parameter& p) {
  return "optimizer." + state + "." + p.name;
}

void add_views(SafeTensorsFile& f, const ParameterArena& arena, const Tensor& flat,
               const std::string& state) {
  const std::vector<float> all = flat.download<float>();
  for (const Parameter* p : arena.parameters())
    f.add(state.empty() ? p->name : state_name(state, *p), DType::f32, p->shape, all.data() + p->offset);
}

// The tensor's values as F32 (safetensors_values.h: F16 / BF16 / F64 converted; integers only for
// buffers, exactly, so a PyTorch export's I64 num_batches_tracked loads).
std::vector<float> require_tensor(const SafeTensorsFile& f, const std::string& path, const std::string& name,
                                  const Shape& shape, IntegerToF32 integers) {
  const SafeTensor* t = f.find(name);
  if (!t) throw Error(path + ": checkpoint has no tensor '" + name + "'");
  if (t->shape != shape)
    throw Error(path + ": tensor '" + name + "' has shape " + shape_string(t->shape) +
                ", the model expects " + shape_string(shape));
  return read_f32(*t, path, integers);
}

void add_buffers(SafeTensorsFile& f, const ParameterArena& arena) {
  const std::vector<float> all = arena.buffer_values().download<float>();
  for (const Buffer* b : arena.buffers()) f.add(b->name, DType::f32, b->shape, all.data() + b->offset);
}

std::vector<float> gather_buffers(const SafeTensorsFile& f, const std::string& path,
                                  const ParameterArena& arena) {
  std::vector<float> flat(size_t(arena.buffer_padded_numel()), 0.0f);
  for (const Buffer* b : arena.buffers()) {
    const std::vector<float> v = require_tensor(f, path, b->name, b->shape, IntegerToF32::exact);
    std::copy(v.begin(), v.end(), flat.begin() + b->offset);
  }
  return flat;
}

// The flat arena-layout buffer for `state` ("" = the values), zero padding between parameters.
std::vector<float> gather(const SafeTensorsFile& f, const std::string& path, const ParameterArena& arena,
                          const std::string& state) {
  std::vector<float> flat(size_t(arena.padded_numel()), 0.0f);
  for (const Parameter* p : arena.parameters()) {
    const std::vector<float> v = require_tensor(f, path, state.empty() ? p->name : state_name(state, *p),
                                                p->shape, IntegerToF32::refuse);
    std::copy(v.begin(), v.end(), flat.begin() + p->offset);
  }
  return flat;
}

int64_t parse_int(const SafeTensorsFile& f, const std::string& path, const std::string& key) {
  auto it = f.metadata.find(key);
  if (it == f.metadata.end()) throw Error(path + ": checkpoint metadata has no \"" + key + "\"");
  try {
    size_t used = 0;
    const long long v = std::stoll(it->second, &used);
    if (used != it->second.size() || v < 0) throw std::invalid_argument("trailing");
    return v;
  } catch (const std::exception&) {
    throw Error(path + ": checkpoint metadata \"" + key + "\" is '" + it->second +
                "', not a non-negative integer");
  }
}

}  // namespace

void save_checkpoint(const std::string& path, const ParameterArena& arena, const Optimizer* optimizer,
                     const CheckpointInfo& info) {
  SafeTensorsFile f;
  add_views(f, arena, arena.values(), "");
  add_buffers(f, arena);
  f.metadata["format"] = "uniplane-checkpoint";
  f.metadata["step"] = std::to_string(info.step);
  f.metadata["config"] = info.config.is_null() ? "{}" : info.config.dump();
  if (optimizer) {
    for (const auto& [name, t] : optimizer->state()) add_views(f, arena, t, name);
    f.metadata["optimizer"] = optimizer->kind();
    f.metadata["optimizer_step"] = std::to_string(optimizer->step_count());
  }
  save_safetensors(path, f);
}

namespace {

CheckpointInfo checkpoint_info(const SafeTensorsFile& f, const std::string& path) {
  auto fmt = f.metadata.find("format");
  if (fmt == f.metadata.end() || fmt->second != "uniplane-checkpoint")
    throw Error(path +
                ": not a UniPlane checkpoint (__metadata__ \"format\" is not \"uniplane-checkpoint\")");
  CheckpointInfo info;
  info.step = parse_int(f, path, "step");
  try {
    info.config = nlohmann::json::parse(f.metadata.count("config") ? f.metadata.at("config") : "{}");
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": checkpoint metadata \"config\" is not valid JSON: " + e.what());
  }
  return info;
}

}  // namespace

CheckpointInfo read_checkpoint_info(const std::string& path) {
  return checkpoint_info(load_safetensors(path), path);
}

CheckpointInfo load_checkpoint(const std::string& path, ParameterArena& arena, Optimizer* optimizer) {
  const SafeTensorsFile f = load_safetensors(path);
  CheckpointInfo info = checkpoint_info(f, path);
  // Check everything before uploading anything.
  const std::vector<float> values = gather(f, path, arena, "");
  const std::vector<float> buffers = gather_buffers(f, path, arena);
  std::vector<std::pair<Tensor, std::vector<float>>> states;
  int64_t optimizer_step = 0;
  if (optimizer) {
    auto kind = f.metadata.find("optimizer");
    if (kind == f.metadata.end())
      throw Error(path + ": checkpoint has no optimizer state (saved without an optimizer)");
    if (kind->second != optimizer->kind())
      throw Error(path + ": checkpoint optimizer is '" + kind->second + "', this run uses '" +
                  optimizer->kind() + "'");
    optimizer_step = parse_int(f, path, "optimizer_step");
    for (const auto& [name, t] : optimizer->state()) states.emplace_back(t, gather(f, path, arena, name));
  }
  Tensor v = arena.values();
  v.upload(values);
  Tensor b = arena.buffer_values();
  b.upload(buffers);
  arena.touch();
  for (auto& [t, data] : states) {
    Tensor dst = t;
    dst.upload(data);
  }
  if (optimizer) optimizer->set_step_count(optimizer_step);
  return info;
}

MatchingLoad load_matching_checkpoint(const std::string& path, ParameterArena& arena) {
  const SafeTensorsFile f = load_safetensors(path);
  MatchingLoad out;
  out.info = checkpoint_info(f, path);
  // Start from the arena's own values, then overwrite what the file has in the same shape.
  std::vector<float> values = arena.values().download<float>();
  std::vector<float> buffers = arena.buffer_values().download<float>();
  auto take = [&](const std::string& name, const Shape& shape, int64_t offset, std::vector<float>& flat,
                  IntegerToF32 integers) {
    const SafeTensor* t = f.find(name);
    if (!t) {
      out.kept.push_back(name + " (absent)");
      return;
    }
    if (t->shape != shape) {
      out.kept.push_back(name + " (file shape " + shape_string(t->shape) + ", model shape " +
                         shape_string(shape) + ")");
      return;
    }
    const std::vector<float> v = read_f32(*t, path, integers);
    std::copy(v.begin(), v.end(), flat.begin() + offset);
    ++out.loaded;
  };
  for (const Parameter* p : arena.parameters())
    take(p->name, p->shape, p->offset, values, IntegerToF32::refuse);
  for (const Buffer* b : arena.buffers()) take(b->name, b->shape, b->offset, buffers, IntegerToF32::exact);
  if (out.loaded == 0) throw Error(path + ": no tensor of this model is in the checkpoint (name and shape)");
  Tensor v = arena.values();
  v.upload(values);
  Tensor b = arena.buffer_values();
  b.upload(buffers);
  arena.touch();
  return out;
}

}  // namespace uniplane::nn
