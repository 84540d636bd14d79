// Edited GLSL in place of the embedded SPIR-V (ContextOptions::shader_dir), so a shader can be changed
// and measured without a rebuild. DIR mirrors shaders/: DIR/<name>.comp replaces the embedded shader
// <name> (e.g. DIR/elementwise/unary.comp); shaders without a file in DIR stay embedded. #include is
// resolved from the including file's folder, DIR/common, then the source tree's <same folder> and
// common/ of the registry the shader is embedded from (shaders/ for the engine's; so DIR may hold just
// the one edited file), then the engine's shaders/common. The edited shader must keep the
// embedded one's interface: the ops bind, push and specialise it exactly as before.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/vk/shader_registry.h"
#include "engine/vk/spirv_reflect.h"

namespace uniplane::vk {

struct ShaderOverride {
  std::string path;  // the GLSL file
  std::vector<uint32_t> words;
  ShaderInterface iface;
  uint64_t spirv_hash = 0;
  bool same_as_embedded = false;  // compiled to the embedded words exactly
};

// FNV-1a over the SPIR-V words.
uint64_t spirv_hash(std::span<const uint32_t> words);

// Throws Error unless `dir` is a folder whose every *.comp names an embedded shader of the engine or of
// `extra` (a misspelt file would otherwise be silently ignored).
void check_shader_dir(const std::string& dir, const ShaderRegistries& extra = {});

// The edited shader `name` from `dir`, compiled and checked against the embedded interface; nullopt when
// `dir` has no file for it. Throws Error naming the file and line when it does not compile or its
// interface (bindings with their kind and access, push-constant size, specialisation constants,
// workgroup size) differs.
// `source_dir`: the GLSL folder of the registry that embeds `name`; null: the engine's.
std::optional<ShaderOverride> load_shader_override(const std::string& dir, std::string_view name,
                                                   std::span<const uint32_t> embedded,
                                                   const ShaderInterface& embedded_iface,
                                                   const char* source_dir = nullptr);

// "" when the interfaces match; else what differs, one item per line, each with the GLSL line of the
// edited shader's declaration where there is one ("path:LINE").
std::string interface_difference(const ShaderInterface& embedded, const ShaderInterface& edited,
                                 const std::string& edited_path);

}  // namespace uniplane::vk
