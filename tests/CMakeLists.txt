# One GoogleTest executable per tests/**/*_test.cpp. Every test runs with the Khronos validation layer;
# any validation message fails it (tests/support/test_device.*).
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB_RECURSE _ref_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/reference/*.cpp")
file(GLOB_RECURSE _support_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp")
add_library(uniplane_test_support STATIC ${_ref_sources} ${_support_sources})
target_include_directories(uniplane_test_support PUBLIC "${PROJECT_SOURCE_DIR}")
# Real RGB-D frames for tests live beside the checkout (../shared/data), never in the repository.
target_compile_definitions(uniplane_test_support PUBLIC
                           UNIPLANE_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
target_link_libraries(uniplane_test_support PUBLIC uniplane_host Eigen3::Eigen GTest::gtest
                      PRIVATE uniplane_warnings)

file(GLOB_RECURSE _tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
foreach(_test IN LISTS _tests)
  get_filename_component(_name "${_test}" NAME_WE)
  add_executable(${_name} "${_test}")
  target_link_libraries(${_name} PRIVATE uniplane_test_support GTest::gtest_main uniplane_warnings)
  # Only tests that use the benches' code (an #include of tools/bench/) link the bench library.
  # (Read at configure time; a test file's edit re-runs the configure so the choice follows it.)
  file(STRINGS "${_test}" _bench_includes REGEX "^#include \"tools/bench/")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_test}")
  if(_bench_includes)
    target_link_libraries(${_name} PRIVATE uniplane_bench)
  endif()
  # Each test is labelled with its executable's name, so that a run of some executables (tools/sanitize.sh
  # builds only those) can select them: ctest -L '^(gemm_test|...)$'.
  gtest_discover_tests(${_name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${_name})
endforeach()
# Command-line tests (cli_*_test.cpp) run the built `uniplane` executable (tests/support/run_cli.h); so
# do tests that make their fixtures with it (mesh_targets_test: `uniplane gt` on the shared sample).
foreach(_test IN LISTS _tests)
  get_filename_component(_name "${_test}" NAME_WE)
  if(_name MATCHES "^cli_" OR _name STREQUAL "mesh_targets_test")
    target_compile_definitions(${_name} PRIVATE UNIPLANE_CLI="$<TARGET_FILE:uniplane>")
    add_dependencies(${_name} uniplane)
  endif()
endforeach()
# The op families' declarations for the op harness (tests/support/op_harness.h); their bench cases call
# the CPU peers in tools/bench. Used by the harness's tests and by its bench rows (not a test itself).
file(GLOB_RECURSE _op_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/ops/*.cpp")
add_library(uniplane_op_families STATIC ${_op_sources})
target_link_libraries(uniplane_op_families PUBLIC uniplane_test_support uniplane_bench PRIVATE uniplane_warnings)
target_link_libraries(op_harness_test PRIVATE uniplane_op_families)
add_executable(op_bench op_bench.cpp)
target_link_libraries(op_bench PRIVATE uniplane_op_families uniplane_warnings)
# The library API's test links the API library (the other tests use uniplane_host directly).
target_link_libraries(reconstructor_test PRIVATE uniplane_api)
# Fuzz targets of the readers, each replaying its seed corpus as a ctest (tests/fuzz/CMakeLists.txt).
add_subdirectory(fuzz)
