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
  target_link_libraries(${_name} PRIVATE uniplane_test_support uniplane_bench GTest::gtest_main uniplane_warnings)
  gtest_discover_tests(${_name} DISCOVERY_TIMEOUT 60)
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
# The library API's test links the API library (the other tests use uniplane_host directly).
target_link_libraries(reconstructor_test PRIVATE uniplane_api)
# Fuzz targets of the readers, each replaying its seed corpus as a ctest (tests/fuzz/CMakeLists.txt).
add_subdirectory(fuzz)
