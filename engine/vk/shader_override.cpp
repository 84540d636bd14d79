#include "engine/vk/shader_override.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>

#include "engine/util/error.h"
#include "engine/vk/shader_compiler.h"
#include "engine/vk/shader_registry.h"

namespace uniplane::vk {

namespace {

namespace fs = std::filesystem;

const char* kind_name(DescriptorKind k) {
  switch (k) {
    case DescriptorKind::storage_buffer:
      return "storage buffer";
    case DescriptorKind::uniform_buffer:
      return "uniform buffer";
    case DescriptorKind::uniform_texel_buffer:
      return "uniform texel buffer";
    case DescriptorKind::storage_texel_buffer:
      return "storage texel buffer";
  }
  return "?";
}

std::string describe(const BindingInfo& b) {
  std::string access = b.reads && b.writes ? "read-write" : b.reads ? "readonly" : "writeonly";
  return std::string(kind_name(b.kind)) + " '" + b.name + "', " + access +
         (b.kind == DescriptorKind::storage_texel_buffer ? ", format " + std::to_string(b.image_format) : "");
}

// The first line of `path` matching `pattern` as "path:LINE", else just "path".
std::string where(const std::string& path, const std::string& pattern) {
  std::ifstream in(path);
  const std::regex re(pattern);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n)
    if (std::regex_search(line, re)) return path + ":" + std::to_string(n);
  return path;
}

std::string binding_line(const std::string& path, uint32_t binding) {
  return where(path, "binding\\s*=\\s*" + std::to_string(binding) + "\\b");
}

}  // namespace

uint64_t spirv_hash(std::span<const uint32_t> words) {
  uint64_t h = 1469598103934665603ull;
  for (uint32_t w : words)
    for (int b = 0; b < 4; ++b) {
      h ^= (w >> (8 * b)) & 0xffu;
      h *= 1099511628211ull;
    }
  return h;
}

void check_shader_dir(const std::string& dir, const ShaderRegistries& extra) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error("shader dir " + dir + ": not a directory");
  const auto names = shader_names(extra);
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file() || e.path().extension() != ".comp") continue;
    std::string name = fs::relative(e.path(), dir).replace_extension().generic_string();
    if (std::find(names.begin(), names.end(), name) == names.end())
      throw Error(e.path().string() + ": no embedded shader named '" + name +
                  "' to replace (the file must sit at DIR/<name>.comp, as under shaders/)");
  }
}

std::string interface_difference(const ShaderInterface& a, const ShaderInterface& b,
                                 const std::string& path) {
  std::string out;
  auto item = [&](const std::string& s) { out += "  " + s + "\n"; };
  std::map<uint32_t, const BindingInfo*> ea, eb;
  for (const BindingInfo& x : a.bindings) ea[x.binding] = &x;
  for (const BindingInfo& x : b.bindings) eb[x.binding] = &x;
  for (const auto& [n, x] : ea) {
    auto it = eb.find(n);
    if (it == eb.end()) {
      item(path + ": binding " + std::to_string(n) + " (" + describe(*x) +
           ") of the embedded shader is missing");
      continue;
    }
    const BindingInfo& y = *it->second;
    if (x->kind != y.kind || x->reads != y.reads || x->writes != y.writes || x->component != y.component ||
        x->image_format != y.image_format)
      item(binding_line(path, n) + ": binding " + std::to_string(n) + " is a " + describe(y) +
           "; the embedded shader's is a " + describe(*x));
  }
  for (const auto& [n, y] : eb)
    if (!ea.count(n))
      item(binding_line(path, n) + ": binding " + std::to_string(n) + " (" + describe(*y) +
           ") is not in the embedded shader");
  if (a.push_constant_bytes != b.push_constant_bytes)
    item(where(path, "push_constant") + ": the push constants are " + std::to_string(b.push_constant_bytes) +
         " bytes; the embedded shader's are " + std::to_string(a.push_constant_bytes));
  std::vector<uint32_t> sa, sb;
  for (const SpecInfo& s : a.spec_constants) sa.push_back(s.id);
  for (const SpecInfo& s : b.spec_constants) sb.push_back(s.id);
  std::sort(sa.begin(), sa.end());
  std::sort(sb.begin(), sb.end());
  auto ids = [](const std::vector<uint32_t>& v) {
    std::string s;
    for (uint32_t id : v) s += (s.empty() ? "" : ", ") + std::to_string(id);
    return "{" + s + "}";
  };
  if (sa != sb)
    item(where(path, "constant_id") + ": specialisation constant ids " + ids(sb) +
         "; the embedded shader's are " + ids(sa));
  if (a.local_size_spec_id != b.local_size_spec_id || a.local_size != b.local_size)
    item(where(path, "local_size") +
         ": the workgroup size (or its specialisation ids) differs from the embedded shader's");
  return out;
}

std::optional<ShaderOverride> load_shader_override(const std::string& dir, std::string_view name,
                                                   std::span<const uint32_t> embedded,
                                                   const ShaderInterface& embedded_iface,
                                                   const char* source_dir) {
  const fs::path file = fs::path(dir) / (std::string(name) + ".comp");
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return std::nullopt;
  ShaderOverride o;
  o.path = file.string();
  GlslCompileOptions co;
  const fs::path engine_root = engine_shaders().source_dir;
  const fs::path source_root = source_dir ? fs::path(source_dir) : engine_root;
  co.include_dirs.push_back((fs::path(dir) / "common").string());
  if (!source_root.empty()) {
    co.include_dirs.push_back((source_root / std::string(name)).parent_path().string());
    co.include_dirs.push_back((source_root / "common").string());
  }
  if (source_root != engine_root && !engine_root.empty())
    co.include_dirs.push_back((engine_root / "common").string());
  o.words = compile_glsl_compute(o.path, co);
  o.iface = reflect_spirv(o.words, o.path);
  if (const std::string diff = interface_difference(embedded_iface, o.iface, o.path); !diff.empty())
    throw Error(o.path + ": the edited shader's interface differs from the embedded '" + std::string(name) +
                "' (the ops bind, push and specialise it as before):\n" + diff);
  o.spirv_hash = spirv_hash(o.words);
  o.same_as_embedded = std::equal(o.words.begin(), o.words.end(), embedded.begin(), embedded.end());
  return o;
}

}  // namespace uniplane::vk
