// GLSL compute shaders compiled at run time with glslang (the library), with the flags the build uses
// for the embedded SPIR-V (cmake/Shaders.cmake: Vulkan 1.2 / SPIR-V 1.5, no defines, #include resolved
// from the including file's folder, then the given include folders).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace uniplane::vk {

struct GlslCompileOptions {
  std::vector<std::string> include_dirs;  // searched in order after the including file's own folder
};

// SPIR-V of the compute shader in `path`. Throws Error with glslang's messages, which name the file and
// line ("path:LINE: ..."), when it cannot be read or does not compile.
std::vector<uint32_t> compile_glsl_compute(const std::string& path, const GlslCompileOptions& options);

}  // namespace uniplane::vk
