# Benchmarks, their CPU peers and the `uniplane bench` commands (tools/bench/commands/, registered by the
# CLI through tools/bench/bench_commands.h). Dependencies flow engine <- host <- {cli, tools}: this
# library links the host (the backbone and fragment benches run the host-assembled network), never the
# CLI. The Eigen peer is built for this CPU (-O3 -march=native, OpenMP): comparing against a default
# build would flatter the shaders.
file(GLOB_RECURSE _bench_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp")
add_library(uniplane_bench STATIC ${_bench_sources})
target_include_directories(uniplane_bench PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(uniplane_bench PUBLIC uniplane_host uniplane_engine Eigen3::Eigen OpenMP::OpenMP_CXX
                      CLI11::CLI11 PRIVATE uniplane_warnings)
file(GLOB _native_peers CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench/*_peer.cpp")
# Python peers (tools/bench/*_peer.py) run from the source tree; a bench skips them with a line elsewhere.
target_compile_definitions(uniplane_bench PRIVATE UNIPLANE_PEER_SCRIPT_DIR="${CMAKE_CURRENT_SOURCE_DIR}/bench")
set_source_files_properties(${_native_peers} PROPERTIES COMPILE_OPTIONS "-O3;-march=native;-DNDEBUG")

# The include-direction check (tools/check_includes.py): a test, and a step of .ci/run before the build.
if(UNIPLANE_BUILD_TESTS)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME include_direction COMMAND Python3::Interpreter "${CMAKE_CURRENT_SOURCE_DIR}/check_includes.py"
                                          "${PROJECT_SOURCE_DIR}")
  add_test(NAME include_direction_self_test
           COMMAND Python3::Interpreter "${CMAKE_CURRENT_SOURCE_DIR}/check_includes.py" --self-test)
endif()
