// The host's own shaders (host/shaders/**/*.comp: the synthetic-scene renderer), embedded in the host
// library rather than the engine, which knows nothing about scenes. A context that runs them lists the
// registry in ContextOptions::shader_registries: host::context_options (the CLI's and the benches'
// contexts) and the trainer's contexts do; with_host_shaders adds it to other options.
#pragma once

#include "engine/vk/context.h"
#include "engine/vk/shader_registry.h"

namespace uniplane::host {

const vk::ShaderRegistry& host_shaders();

// `options` with host_shaders() among its shader registries (once).
vk::ContextOptions with_host_shaders(vk::ContextOptions options);

}  // namespace uniplane::host
