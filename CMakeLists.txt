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
