#include "engine/vk/spirv_reflect.h"

#include <algorithm>
#include <functional>
#include <map>
#include <set>
#include <unordered_map>

#include "engine/util/error.h"

namespace uniplane::vk {

namespace {

enum Op : uint32_t {
  OpName = 5,
  OpExecutionMode = 16,
  OpTypeBool = 20,
  OpTypeInt = 21,
  OpTypeFloat = 22,
  OpTypeVector = 23,
  OpTypeMatrix = 24,
  OpTypeImage = 25,
  OpTypeSampledImage = 27,
  OpTypeArray = 28,
  OpTypeRuntimeArray = 29,
  OpTypeStruct = 30,
  OpTypePointer = 32,
  OpConstant = 43,
  OpSpecConstantTrue = 48,
  OpSpecConstantFalse = 49,
  OpSpecConstant = 50,
  OpSpecConstantComposite = 51,
  OpVariable = 59,
  OpDecorate = 71,
  OpMemberDecorate = 72,
};
enum Decoration : uint32_t {
  SpecId = 1,
  Block = 2,
  BufferBlock = 3,
  ArrayStride = 6,
  BuiltIn = 11,
  NonWritable = 24,
  NonReadable = 25,
  Binding = 33,
  DescriptorSet = 34,
  Offset = 35,
};
enum StorageClass : uint32_t { UniformConstant = 0, Uniform = 2, PushConstant = 9, StorageBuffer = 12 };
constexpr uint32_t kBuiltInWorkgroupSize = 25;
constexpr uint32_t kExecutionModeLocalSize = 17;
constexpr uint32_t kDimBuffer = 5;

struct Type {
  uint32_t op = 0;
  std::vector<uint32_t> operands;  // words after the result id
};

}  // namespace

ShaderInterface reflect_spirv(std::span<const uint32_t> w, const std::string& shader) {
  auto fail = [&](const std::string& why) -> void { throw Error("shader '" + shader + "': " + why); };
  if (w.size() < 5 || w[0] != 0x07230203u) fail("not SPIR-V (bad magic number)");

  std::unordered_map<uint32_t, Type> types;
  std::unordered_map<uint32_t, std::string> names;
  std::unordered_map<uint32_t, std::map<uint32_t, std::vector<uint32_t>>> decorations;  // id -> dec -> args
  std::unordered_map<uint32_t, std::map<uint32_t, std::map<uint32_t, std::vector<uint32_t>>>> member_decs;
  std::unordered_map<uint32_t, uint32_t> constants;  // id -> first literal word
  std::unordered_map<uint32_t, std::vector<uint32_t>> spec_composites;
  struct Var {
    uint32_t id, type, storage;
  };
  std::vector<Var> vars;
  std::vector<uint32_t> spec_ids_in_order;
  std::unordered_map<uint32_t, uint32_t> spec_defaults;  // result id -> default bits
  ShaderInterface out;

  for (size_t i = 5; i < w.size();) {
    const uint32_t op = w[i] & 0xffffu;
    const uint32_t n = w[i] >> 16;
    if (n == 0 || i + n > w.size()) fail("truncated instruction stream");
    const uint32_t* a = &w[i + 1];
    const uint32_t na = n - 1;
    switch (op) {
      case OpName:
        names[a[0]] = reinterpret_cast<const char*>(&a[1]);
        break;
      case OpExecutionMode:
        if (na >= 5 && a[1] == kExecutionModeLocalSize) out.local_size = {a[2], a[3], a[4]};
        break;
      case OpDecorate:
        decorations[a[0]][a[1]] = std::vector<uint32_t>(a + 2, a + na);
        break;
      case OpMemberDecorate:
        member_decs[a[0]][a[1]][a[2]] = std::vector<uint32_t>(a + 3, a + na);
        break;
      case OpTypeBool:
      case OpTypeInt:
      case OpTypeFloat:
      case OpTypeVector:
      case OpTypeMatrix:
      case OpTypeImage:
      case OpTypeSampledImage:
      case OpTypeArray:
      case OpTypeRuntimeArray:
      case OpTypeStruct:
        types[a[0]] = Type{op, std::vector<uint32_t>(a + 1, a + na)};
        break;
      case OpTypePointer:
        types[a[0]] = Type{op, {a[1], a[2]}};
        break;
      case OpConstant:
        if (na >= 3) constants[a[1]] = a[2];
        break;
      case OpSpecConstant:
        spec_defaults[a[1]] = na >= 3 ? a[2] : 0;
        break;
      case OpSpecConstantTrue:
        spec_defaults[a[1]] = 1;
        break;
      case OpSpecConstantFalse:
        spec_defaults[a[1]] = 0;
        break;
      case OpSpecConstantComposite:
        spec_composites[a[1]] = std::vector<uint32_t>(a + 2, a + na);
        break;
      case OpVariable:
        vars.push_back({a[1], a[0], a[2]});
        break;
      default:
        break;
    }
    i += n;
  }

  // Specialization constants and a spec-constant workgroup size (local_size_x_id = N).
  for (const auto& [id, decs] : decorations) {
    auto it = decs.find(SpecId);
    if (it != decs.end() && !it->second.empty()) {
      const auto d = spec_defaults.find(id);
      out.spec_constants.push_back({it->second[0], d != spec_defaults.end() ? d->second : 0});
      constants[id] = d != spec_defaults.end() ? d->second : 0;
    }
  }
  std::sort(out.spec_constants.begin(), out.spec_constants.end(),
            [](const SpecInfo& x, const SpecInfo& y) { return x.id < y.id; });
  for (const auto& [id, decs] : decorations) {
    auto it = decs.find(BuiltIn);
    if (it == decs.end() || it->second.empty() || it->second[0] != kBuiltInWorkgroupSize) continue;
    auto comp = spec_composites.find(id);
    if (comp == spec_composites.end()) continue;
    for (int k = 0; k < 3 && k < int(comp->second.size()); ++k) {
      const uint32_t cid = comp->second[k];
      auto sd = decorations.find(cid);
      if (sd != decorations.end() && sd->second.count(SpecId))
        out.local_size_spec_id[k] = int(sd->second.at(SpecId)[0]);
      if (constants.count(cid)) out.local_size[k] = constants[cid];
    }
  }

  // Byte size of a push-constant block (offset of the last member plus its size).
  std::function<uint32_t(uint32_t, uint32_t)> size_of = [&](uint32_t tid, uint32_t stride_hint) -> uint32_t {
    auto it = types.find(tid);
    if (it == types.end()) return 0;
    const Type& t = it->second;
    switch (t.op) {
      case OpTypeBool:
        return 4;
      case OpTypeInt:
      case OpTypeFloat:
        return t.operands[0] / 8;
      case OpTypeVector:
        return size_of(t.operands[0], 0) * t.operands[1];
      case OpTypeMatrix:
        return size_of(t.operands[0], 0) * t.operands[1];
      case OpTypeArray: {
        uint32_t stride = stride_hint;
        auto d = decorations.find(tid);
        if (d != decorations.end() && d->second.count(ArrayStride)) stride = d->second.at(ArrayStride)[0];
        if (!stride) stride = size_of(t.operands[0], 0);
        return stride * constants[t.operands[1]];
      }
      case OpTypeStruct: {
        uint32_t end = 0;
        for (uint32_t m = 0; m < t.operands.size(); ++m) {
          uint32_t off = 0;
          auto md = member_decs[tid].find(m);
          if (md != member_decs[tid].end() && md->second.count(Offset)) off = md->second.at(Offset)[0];
          end = std::max(end, off + size_of(t.operands[m], 0));
        }
        return end;
      }
      default:
        return 0;
    }
  };

  for (const Var& v : vars) {
    const auto pit = types.find(v.type);
    if (pit == types.end() || pit->second.op != OpTypePointer) continue;
    uint32_t tid = pit->second.operands[1];
    if (v.storage == PushConstant) {
      out.push_constant_bytes = std::max(out.push_constant_bytes, size_of(tid, 0));
      continue;
    }
    if (v.storage != StorageBuffer && v.storage != Uniform && v.storage != UniformConstant) continue;
    const auto& decs = decorations[v.id];
    if (!decs.count(Binding)) continue;
    BindingInfo b;
    b.binding = decs.at(Binding)[0];
    b.set = decs.count(DescriptorSet) ? decs.at(DescriptorSet)[0] : 0;
    b.name = names.count(v.id) ? names[v.id] : "";
    if (b.set != 0)
      fail("binding '" + b.name + "' uses descriptor set " + std::to_string(b.set) + "; only set 0");
    const Type& t = types[tid];
    if (t.op == OpTypeArray || t.op == OpTypeRuntimeArray)
      fail("descriptor arrays are not supported ('" + b.name + "')");
    if (t.op == OpTypeStruct) {
      const bool buffer_block = decorations[tid].count(BufferBlock) > 0;
      b.kind = (v.storage == StorageBuffer || buffer_block) ? DescriptorKind::storage_buffer
                                                            : DescriptorKind::uniform_buffer;
      if (b.kind == DescriptorKind::uniform_buffer) {
        b.writes = false;
      } else {
        // readonly / writeonly appear on the variable or on every member of the block.
        bool all_nw = !t.operands.empty(), all_nr = !t.operands.empty();
        for (uint32_t m = 0; m < t.operands.size(); ++m) {
          auto md = member_decs[tid].find(m);
          all_nw &= md != member_decs[tid].end() && md->second.count(NonWritable);
          all_nr &= md != member_decs[tid].end() && md->second.count(NonReadable);
        }
        b.writes = !(all_nw || decs.count(NonWritable));
        b.reads = !(all_nr || decs.count(NonReadable));
      }
    } else if (t.op == OpTypeSampledImage || t.op == OpTypeImage) {
      const Type& img = t.op == OpTypeSampledImage ? types[t.operands[0]] : t;
      if (img.op != OpTypeImage || img.operands[1] != kDimBuffer)
        fail("binding '" + b.name + "' is an image that is not a texel buffer");
      const Type& comp = types[img.operands[0]];
      b.component = comp.op == OpTypeFloat                       ? ComponentKind::float_
                    : (comp.op == OpTypeInt && comp.operands[1]) ? ComponentKind::int_
                                                                 : ComponentKind::uint_;
      const uint32_t sampled = img.operands[5];
      if (t.op == OpTypeSampledImage || sampled == 1) {
        b.kind = DescriptorKind::uniform_texel_buffer;
        b.writes = false;
      } else {
        b.kind = DescriptorKind::storage_texel_buffer;
        b.image_format = img.operands[6];
        b.writes = !decs.count(NonWritable);
        b.reads = !decs.count(NonReadable);
      }
    } else {
      fail("binding '" + b.name + "' has a descriptor type the engine does not bind");
    }
    out.bindings.push_back(b);
  }
  std::sort(out.bindings.begin(), out.bindings.end(),
            [](const BindingInfo& x, const BindingInfo& y) { return x.binding < y.binding; });
  for (size_t k = 1; k < out.bindings.size(); ++k)
    if (out.bindings[k].binding == out.bindings[k - 1].binding)
      fail("two resources share binding " + std::to_string(out.bindings[k].binding));
  return out;
}

}  // namespace uniplane::vk
