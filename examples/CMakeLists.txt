# The embedding example, built against an INSTALLED UniPlane package the way an application is:
#   cmake --install build --prefix P
#   cmake -S examples -B build-example -DCMAKE_PREFIX_PATH=P && cmake --build build-example
#   ./build-example/stream_scene SCENE_DIR
cmake_minimum_required(VERSION 3.25)
project(UniPlaneExamples LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(UniPlane 0.1 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)  # the example's own image decoding

add_executable(stream_scene stream_scene.cpp)
target_compile_options(stream_scene PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
target_link_libraries(stream_scene PRIVATE UniPlane::uniplane ${OpenCV_LIBS})
