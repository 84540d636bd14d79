# The engine: Vulkan compute runtime, tensors, ops, nn. Knows nothing about planes.
# The engine's file code that needs no device (safetensors, atomic writes, dtype and shape names) is its
# own library, uniplane_engine_io, under uniplane_engine: the fuzz targets and the host's readers link it
# without the Vulkan runtime and its embedded shaders (tools/fuzz.sh builds only what the targets link).
set(_engine_io_sources util/atomic_file.cpp nn/safetensors.cpp nn/safetensors_values.cpp tensor_types.cpp)
list(TRANSFORM _engine_io_sources PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/")
add_library(uniplane_engine_io STATIC ${_engine_io_sources})
target_include_directories(uniplane_engine_io PUBLIC "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>")
# Vulkan for its headers only (engine/tensor.h declares the dtype and shape helpers beside Tensor).
target_link_libraries(uniplane_engine_io PUBLIC Vulkan::Vulkan nlohmann_json::nlohmann_json
                      PRIVATE uniplane_warnings)

file(GLOB_RECURSE _engine_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(REMOVE_ITEM _engine_sources ${_engine_io_sources})
add_library(uniplane_engine STATIC ${_engine_sources})
target_include_directories(uniplane_engine PUBLIC "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>")
target_link_libraries(uniplane_engine PUBLIC uniplane_engine_io Vulkan::Vulkan nlohmann_json::nlohmann_json
                      PRIVATE uniplane_warnings)
target_compile_definitions(uniplane_engine PUBLIC UNIPLANE_VERSION="${PROJECT_VERSION}")
uniplane_embed_shaders(uniplane_engine "${PROJECT_SOURCE_DIR}/shaders" NAMESPACE uniplane::vk)
# Edited shaders compiled at run time (--shader-dir): glslang as a library, includes falling back to the
# folder each registry was compiled from (ShaderRegistry::source_dir).
find_package(Threads REQUIRED)
find_package(glslang CONFIG REQUIRED)
target_link_libraries(uniplane_engine PRIVATE glslang::glslang glslang::SPIRV
                      glslang::glslang-default-resource-limits)
# Debian's glslang is built without RTTI, so UBSan's vptr check cannot see its classes' typeinfo.
if(UNIPLANE_SANITIZE)
  set_source_files_properties(vk/shader_compiler.cpp PROPERTIES COMPILE_OPTIONS -fno-sanitize=vptr)
endif()
