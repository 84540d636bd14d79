#!/usr/bin/env bash
# The sanitizer check: the project under AddressSanitizer + UndefinedBehaviorSanitizer (gcc, every report
# fatal through -fno-sanitize-recover), building only what it runs, in two sets:
#   host set: the fuzz targets' corpus replays (crash inputs included) and the host and parser tests, with
#     LeakSanitizer on and no Vulkan device (UNIPLANE_TEST_NO_DEVICE=1, no driver: a case that reaches for
#     the device fails at once); the few cases of those binaries that use the device run in the other set;
#   device set: the Vulkan runtime's tests and a sample of the op tests, leak checking off (see below).
# `tools/sanitize.sh all` builds and runs the whole suite with leak checking off, then the host set.
#   env: SANITIZE_BUILD (build folder, default build-sanitize), JOBS (default nproc), CMAKE_ARGS (extra)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
build="${SANITIZE_BUILD:-build-sanitize}"
jobs="${JOBS:-$(nproc)}"
start=$(date +%s)
# Host and parser tests: no device (but for host_device_cases), LeakSanitizer on.
host_tests=(
  scene_io_test batch_manifest_test plane_export_test safetensors_test safetensors_dtypes_test
  eval_metrics_test hungarian_test loss_curve_test fragments_test planes_from_masks_test plane_map_test
  marching_cubes_test plane_segmentation_test input_limits_test
)
# The cases of the host binaries that do use the device (GPU marching cubes, checkpoints of device
# tensors): they run with the device set.
host_device_cases='^(Checkpoint|MarchingCubesGpu)\.'
# The Vulkan runtime and a sample of the ops.
device_tests=(
  basic_test vk_context_test vk_memory_test vk_recorder_test vk_pipeline_test elementwise_test reduce_test
  softmax_test gemm_test sparse_voxels_test kernel_map_test linear_test optim_test
)
# -O1: the usual level for sanitizer builds, and quicker to compile than -O3.
# shellcheck disable=SC2086
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" \
  -DUNIPLANE_WERROR=ON -DUNIPLANE_SANITIZE=ON ${CMAKE_ARGS:-} >/dev/null
all=0
[ "${1:-}" = "all" ] && all=1
if [ "$all" = 1 ]; then
  cmake --build "$build" -j"$jobs"
else
  cmake --build "$build" -j"$jobs" --target fuzz_targets "${host_tests[@]}" "${device_tests[@]}"
fi
echo "sanitizer build took $(( $(date +%s) - start )) s"
labels() { echo "^($(IFS='|'; echo "$*"))\$"; }
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
status=0

# The host set, LeakSanitizer on: no driver to load (so lavapipe and LLVM's JIT never enter the process),
# and the test device refuses to start.
echo "== host set (LeakSanitizer on, no device)"
VK_ICD_FILENAMES=/nonexistent UNIPLANE_TEST_NO_DEVICE=1 \
  ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1:abort_on_error=1}" \
  ctest --test-dir "$build" --output-on-failure -j2 --timeout 1200 -L "$(labels "${host_tests[@]}" fuzz_replay)" \
  -E "$host_device_cases" || status=1

# The device set, leak checking off: the leaks LeakSanitizer would report there come from lavapipe, LLVM's
# JIT and the validation layer (uninstrumented, unloaded before the check, so their frames no longer have
# names to suppress), and the slow unwinder that would name them deadlocks against LLVM registering its JIT
# frames (both take the unwinder's lock). Device memory is checked by the engine's own counters (the memory
# and fault tests).
echo "== device set (leak checking off)"
export VK_ICD_FILENAMES="${VK_ICD_FILENAMES:-/usr/share/vulkan/icd.d/lvp_icd.x86_64.json}"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=0:strict_string_checks=1:abort_on_error=1}"
if [ "$all" = 1 ]; then
  ctest --test-dir "$build" --output-on-failure -j2 --timeout 1200 || status=1
else
  ctest --test-dir "$build" --output-on-failure -j2 --timeout 1200 -L "$(labels "${device_tests[@]}")" || status=1
  ctest --test-dir "$build" --output-on-failure -j2 --timeout 1200 -L "$(labels "${host_tests[@]}")" \
    -R "$host_device_cases" || status=1
fi
echo "sanitizer check took $(( $(date +%s) - start )) s"
exit "$status"
