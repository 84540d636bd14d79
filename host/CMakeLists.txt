# The UniPlane host: scene I/O, keyframes, fragments, planes, tracking (the global plane map), training
# (Hungarian matching), export, evaluation; and the `uniplane` CLI. Every .cpp under host/ except host/cli/
# goes into uniplane_host (a new folder needs no edit here).
file(GLOB_RECURSE _host_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(FILTER _host_sources EXCLUDE REGEX "/host/cli/")
add_library(uniplane_host STATIC ${_host_sources})
target_include_directories(uniplane_host PUBLIC "${PROJECT_SOURCE_DIR}")
target_include_directories(uniplane_host SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(uniplane_host PUBLIC uniplane_engine Eigen3::Eigen ${OpenCV_LIBS}
                      nlohmann_json::nlohmann_json PRIVATE uniplane_warnings)

file(GLOB _cli_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp")
add_executable(uniplane ${_cli_sources})
target_link_libraries(uniplane PRIVATE uniplane_host uniplane_bench CLI11::CLI11 uniplane_warnings)
