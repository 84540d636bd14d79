// The SPIR-V of every shaders/**/*.comp, compiled at build time and embedded (cmake/Shaders.cmake).
// No shader file is read at run time, except edited ones from ContextOptions::shader_dir
// (shader_override.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace uniplane::vk {

struct ShaderEntry {
  const char* name;  // path under shaders/ without ".comp", e.g. "elementwise/unary"
  const uint32_t* words;
  size_t word_count;
};

namespace generated {
extern const ShaderEntry kShaders[];  // terminated by {nullptr, nullptr, 0}
}

// Throws Error naming the shader (and listing what exists) if it is not embedded.
std::span<const uint32_t> find_shader(std::string_view name);
std::vector<std::string_view> shader_names();

}  // namespace uniplane::vk
