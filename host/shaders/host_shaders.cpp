#include "host/shaders/host_shaders.h"

#include <algorithm>

namespace uniplane::host {

namespace generated {
extern const vk::ShaderRegistry kRegistry;  // cmake/Shaders.cmake, from host/shaders/
}

const vk::ShaderRegistry& host_shaders() {
  return generated::kRegistry;
}

vk::ContextOptions with_host_shaders(vk::ContextOptions options) {
  auto& r = options.shader_registries;
  if (std::find(r.begin(), r.end(), &host_shaders()) == r.end()) r.push_back(&host_shaders());
  return options;
}

}  // namespace uniplane::host
