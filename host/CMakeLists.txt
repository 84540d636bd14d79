# The UniPlane host: scene I/O, keyframes, fragments, planes, tracking (the global plane map), training
# (Hungarian matching), export, evaluation; and the `uniplane` CLI. Every .cpp under host/ except host/cli/
# goes into uniplane_host (a new folder needs no edit here).
#
# The readers of outside input (scene folders, images, camera text files, PLY, planes.json, manifests, the
# JSON configs) are their own library, uniplane_host_io, under uniplane_host: they need no device, so the
# fuzz targets link it and uniplane_engine_io alone (and tools/fuzz.sh's clang build compiles only them).
# A reader that starts to need the Vulkan runtime fails the fuzz targets' link in every build.
set(_host_io_sources
    io/camera_files.cpp io/floor_height.cpp io/frame_files.cpp io/image_files.cpp io/scannet_reader.cpp
    io/scene.cpp io/scene_reader.cpp io/seven_scenes_reader.cpp io/surface_samples.cpp io/text_numbers.cpp
    io/tum_reader.cpp io/world_alignment.cpp io/world_up.cpp
    export/ply_mesh.cpp export/ply_reader.cpp export/planes_json.cpp planes/plane_set.cpp
    planes/polygon_triangulation.cpp batch/batch_manifest.cpp util/manifest_lines.cpp eval/scene_list.cpp
    pipeline/pipeline_config.cpp backbone/mnasnet_fpn_config.cpp volume_net/sparse_unet_config.cpp
    decoder/plane_decoder_config.cpp fragments/fragment_config.cpp training/train_config.cpp)
list(TRANSFORM _host_io_sources PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/")
add_library(uniplane_host_io STATIC ${_host_io_sources})
target_include_directories(uniplane_host_io PUBLIC "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>")
target_include_directories(uniplane_host_io SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(uniplane_host_io PUBLIC uniplane_engine_io Eigen3::Eigen ${OpenCV_LIBS}
                      nlohmann_json::nlohmann_json PRIVATE uniplane_warnings)

file(GLOB_RECURSE _host_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(FILTER _host_sources EXCLUDE REGEX "/host/(cli|api)/")
list(REMOVE_ITEM _host_sources ${_host_io_sources})
add_library(uniplane_host STATIC ${_host_sources})
target_include_directories(uniplane_host PUBLIC "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>")
target_include_directories(uniplane_host SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(uniplane_host PUBLIC uniplane_host_io uniplane_engine Eigen3::Eigen ${OpenCV_LIBS}
                      nlohmann_json::nlohmann_json PRIVATE uniplane_warnings)
# The host's own shaders (host/shaders/: the synthetic-scene renderer), in the host's registry
# (host/shaders/host_shaders.h); they may include the engine's shaders/common helpers.
uniplane_embed_shaders(uniplane_host "${CMAKE_CURRENT_SOURCE_DIR}/shaders" NAMESPACE uniplane::host
                       INCLUDE_DIRS "${PROJECT_SOURCE_DIR}/shaders/common")
# The source tree's models/ folder is one place the bundled model is looked for (default_weights.h).
# On that one file only, so the other objects keep their compile flags (and their ccache entries).
set_source_files_properties("${CMAKE_CURRENT_SOURCE_DIR}/pipeline/default_weights.cpp" PROPERTIES
                            COMPILE_DEFINITIONS "UNIPLANE_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")

# The CLI (host/cli/) sits above the host beside tools/: it registers the bench commands of tools/bench.
file(GLOB _cli_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp")
add_executable(uniplane ${_cli_sources})
target_link_libraries(uniplane PRIVATE uniplane_host uniplane_bench CLI11::CLI11 uniplane_warnings)

# The library API (include/uniplane/reconstructor.h, host/api/): what an application links, installed and
# exported as UniPlane::uniplane (cmake/Install.cmake).
file(GLOB _api_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/api/*.cpp")
add_library(uniplane_api STATIC ${_api_sources})
set_target_properties(uniplane_api PROPERTIES EXPORT_NAME uniplane)
target_include_directories(uniplane_api PUBLIC "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>"
                                               "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>"
                                               "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
target_link_libraries(uniplane_api PUBLIC Vulkan::Vulkan PRIVATE uniplane_host uniplane_warnings)
set_source_files_properties("${CMAKE_CURRENT_SOURCE_DIR}/api/reconstructor.cpp" PROPERTIES
                            COMPILE_DEFINITIONS "UNIPLANE_INSTALL_MODELS_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/uniplane/models\"")
