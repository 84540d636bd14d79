#include "engine/vk/shader_registry.h"

#include <string>

#include "engine/util/error.h"

namespace uniplane::vk {

std::span<const uint32_t> find_shader(std::string_view name) {
  for (const ShaderEntry* e = generated::kShaders; e->name; ++e)
    if (name == e->name) return {e->words, e->word_count};
  std::string known;
  for (const ShaderEntry* e = generated::kShaders; e->name; ++e) known += std::string(" ") + e->name;
  throw Error("no embedded shader named '" + std::string(name) + "'; the build has:" + known);
}

std::vector<std::string_view> shader_names() {
  std::vector<std::string_view> out;
  for (const ShaderEntry* e = generated::kShaders; e->name; ++e) out.emplace_back(e->name);
  return out;
}

}  // namespace uniplane::vk
