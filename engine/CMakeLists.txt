# The engine: Vulkan compute runtime, tensors, ops, nn. Knows nothing about planes.
file(GLOB_RECURSE _engine_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_library(uniplane_engine STATIC ${_engine_sources})
target_include_directories(uniplane_engine PUBLIC "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>")
target_link_libraries(uniplane_engine PUBLIC Vulkan::Vulkan nlohmann_json::nlohmann_json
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
