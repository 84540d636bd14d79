// Embedded SPIR-V, compiled at build time from GLSL (cmake/Shaders.cmake). The engine embeds shaders/;
// a library above it embeds its own shaders in its own registry (the host's: host/shaders/), which a
// context searches after the engine's when ContextOptions::shader_registries lists it. No shader file is
// read at run time, except edited ones from ContextOptions::shader_dir (shader_override.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace uniplane::vk {

struct ShaderEntry {
  const char* name;  // path under the registry's folder without ".comp", e.g. "elementwise/unary"
  const uint32_t* words;
  size_t word_count;
};

// One library's embedded shaders: a table terminated by {nullptr, nullptr, 0}, and the GLSL folder it was
// compiled from (where edited shaders find the includes they do not carry, shader_override.h).
struct ShaderRegistry {
  const ShaderEntry* entries;
  const char* source_dir;
};

using ShaderRegistries = std::vector<const ShaderRegistry*>;

namespace generated {
extern const ShaderRegistry kRegistry;  // the engine's (shaders/)
}

const ShaderRegistry& engine_shaders();

struct FoundShader {
  std::span<const uint32_t> words;
  const ShaderRegistry* registry;  // the one that holds it
};

// The shader `name` from the engine's registry, else from the first of `extra` that has it. Throws Error
// naming the shader (and listing what exists) if none does.
FoundShader find_shader_in(std::string_view name, const ShaderRegistries& extra = {});
std::span<const uint32_t> find_shader(std::string_view name, const ShaderRegistries& extra = {});
// Every shader name of the engine's registry and of `extra`.
std::vector<std::string_view> shader_names(const ShaderRegistries& extra = {});

}  // namespace uniplane::vk
