# One fuzz target per reader of outside input (fuzz_<name>.cpp, LLVMFuzzerTestOneInput), its seed corpus
# in corpus/<name>/ (valid files and nasty ones, every input a crash was found with included). Each
# target is a ctest "fuzz_replay_<name>" (label fuzz_replay) that runs every corpus file once: with the
# replay main here, or with libFuzzer's -runs=0 under UNIPLANE_FUZZ_ENGINE. tools/fuzz.sh fuzzes them.
set(UNIPLANE_FUZZ_TARGETS ply safetensors pose intrinsics tum planes_json config_json manifest image
    CACHE INTERNAL "fuzz targets (tests/fuzz/fuzz_<name>.cpp)")

add_library(uniplane_fuzz_support STATIC fuzz_support.cpp)
target_include_directories(uniplane_fuzz_support PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(uniplane_fuzz_support PUBLIC uniplane_engine_io PRIVATE uniplane_warnings)
if(NOT UNIPLANE_FUZZ_ENGINE)
  add_library(uniplane_fuzz_replay STATIC replay_main.cpp)
  target_link_libraries(uniplane_fuzz_replay PRIVATE uniplane_fuzz_support uniplane_warnings)
endif()

foreach(_name IN LISTS UNIPLANE_FUZZ_TARGETS)
  add_executable(fuzz_${_name} fuzz_${_name}.cpp)
  # The readers alone (no device, no ops, no shaders): see host/CMakeLists.txt.
  target_link_libraries(fuzz_${_name} PRIVATE uniplane_fuzz_support uniplane_host_io uniplane_warnings)
  if(UNIPLANE_FUZZ_ENGINE)
    target_link_options(fuzz_${_name} PRIVATE -fsanitize=fuzzer)
  else()
    target_link_libraries(fuzz_${_name} PRIVATE uniplane_fuzz_replay)
  endif()
  add_test(NAME fuzz_replay_${_name} COMMAND fuzz_${_name} -runs=0 "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${_name}")
  set_tests_properties(fuzz_replay_${_name} PROPERTIES LABELS fuzz_replay TIMEOUT 300)
endforeach()
add_custom_target(fuzz_targets)
foreach(_name IN LISTS UNIPLANE_FUZZ_TARGETS)
  add_dependencies(fuzz_targets fuzz_${_name})
endforeach()
