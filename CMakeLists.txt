cmake_minimum_required(VERSION 3.25)
project(UniPlaneVK VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(UNIPLANE_WERROR "Treat warnings in project code as errors" OFF)
option(UNIPLANE_BUILD_TESTS "Build the GoogleTest suite" ON)
# AddressSanitizer + UndefinedBehaviorSanitizer over every target of the project (the system libraries,
# lavapipe included, are not instrumented). Every report is fatal (-fno-sanitize-recover), so a test that
# triggers one fails. See README "Sanitizers and fuzzing" for running the suite under it.
option(UNIPLANE_SANITIZE "Build with -fsanitize=address,undefined (every report fatal)" OFF)
# The fuzz targets (tests/fuzz) link libFuzzer (clang only; tools/fuzz.sh); otherwise each links a main
# that replays a corpus, so the normal and sanitizer builds need no fuzzer runtime.
option(UNIPLANE_FUZZ_ENGINE "Link the fuzz targets with libFuzzer and instrument for coverage (clang)" OFF)

find_package(Vulkan REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenMP REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

# Warnings for project code only (third-party headers are included as SYSTEM).
add_library(uniplane_warnings INTERFACE)
target_compile_options(uniplane_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)
if(UNIPLANE_WERROR)
  target_compile_options(uniplane_warnings INTERFACE -Werror)
endif()

if(UNIPLANE_SANITIZE)
  # float-cast-overflow (float to integer out of range) is part of clang's "undefined" but not gcc's.
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
  # gcc's flow analysis under the sanitizers' instrumentation reports std::function inside std::regex as
  # maybe-uninitialized (a known false positive of gcc 12 at -O1 with ASan); the plain -Werror build keeps it.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
endif()
if(UNIPLANE_FUZZ_ENGINE)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "UNIPLANE_FUZZ_ENGINE needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

include(GNUInstallDirs)
include(cmake/Shaders.cmake)

if(UNIPLANE_BUILD_TESTS)
  enable_testing()
endif()
# Dependencies flow one way: engine <- host <- {cli (host/cli), tools}; tests may use all of them
# (tools/check_includes.py enforces it on every #include).
add_subdirectory(engine)
add_subdirectory(host)
add_subdirectory(tools)
include(cmake/Install.cmake)
if(UNIPLANE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
