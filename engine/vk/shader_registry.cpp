#include "engine/vk/shader_registry.h"

#include <string>

#include "engine/util/error.h"

namespace uniplane::vk {

const ShaderRegistry& engine_shaders() {
  return generated::kRegistry;
}

FoundShader find_shader_in(std::string_view name, const ShaderRegistries& extra) {
  auto search = [&](const ShaderRegistry& r) -> const ShaderEntry* {
    for (const ShaderEntry* e = r.entries; e->name; ++e)
      if (name == e->name) return e;
    return nullptr;
  };
  if (const ShaderEntry* e = search(engine_shaders())) return {{e->words, e->word_count}, &engine_shaders()};
  for (const ShaderRegistry* r : extra)
    if (const ShaderEntry* e = search(*r)) return {{e->words, e->word_count}, r};
  std::string known;
  for (std::string_view n : shader_names(extra)) {
    known += ' ';
    known += n;
  }
  throw Error("no embedded shader named '" + std::string(name) + "'; the build has:" + known +
              (extra.empty() ? " (the engine's only: a library's own shaders, such as the host's, need its "
                               "registry in ContextOptions::shader_registries)"
                             : ""));
}

std::span<const uint32_t> find_shader(std::string_view name, const ShaderRegistries& extra) {
  return find_shader_in(name, extra).words;
}

std::vector<std::string_view> shader_names(const ShaderRegistries& extra) {
  std::vector<std::string_view> out;
  for (const ShaderEntry* e = engine_shaders().entries; e->name; ++e) out.emplace_back(e->name);
  for (const ShaderRegistry* r : extra)
    for (const ShaderEntry* e = r->entries; e->name; ++e) out.emplace_back(e->name);
  return out;
}

}  // namespace uniplane::vk
