#!/usr/bin/env bash
# The sanitizer check: the project under AddressSanitizer + UndefinedBehaviorSanitizer (gcc, every report
# fatal through -fno-sanitize-recover), then the fuzz targets' corpus replays (crash inputs included), the
# host and parser tests and a sample of the op tests, building only those. `tools/sanitize.sh all` builds
# and runs the whole suite instead.
#   env: SANITIZE_BUILD (build folder, default build-sanitize), JOBS (default nproc), CMAKE_ARGS (extra)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
build="${SANITIZE_BUILD:-build-sanitize}"
jobs="${JOBS:-$(nproc)}"
start=$(date +%s)
sanitized_tests=(
  # host and parsers
  scene_io_test batch_manifest_test plane_export_test safetensors_test safetensors_dtypes_test
  eval_metrics_test hungarian_test loss_curve_test fragments_test planes_from_masks_test plane_map_test
  marching_cubes_test plane_segmentation_test
  # Vulkan runtime and a sample of the ops
  basic_test vk_context_test vk_memory_test vk_recorder_test vk_pipeline_test elementwise_test reduce_test
  softmax_test gemm_test sparse_voxels_test kernel_map_test linear_test optim_test
)
# -O1: the usual level for sanitizer builds, and quicker to compile than -O3.
# shellcheck disable=SC2086
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" \
  -DUNIPLANE_WERROR=ON -DUNIPLANE_SANITIZE=ON ${CMAKE_ARGS:-} >/dev/null
if [ "${1:-}" = "all" ]; then
  cmake --build "$build" -j"$jobs"
  select=()
else
  cmake --build "$build" -j"$jobs" --target fuzz_targets "${sanitized_tests[@]}"
  select=(-L "^($(IFS='|'; echo "${sanitized_tests[*]}")|fuzz_replay)\$")
fi
echo "sanitizer build took $(( $(date +%s) - start )) s"
export VK_ICD_FILENAMES="${VK_ICD_FILENAMES:-/usr/share/vulkan/icd.d/lvp_icd.x86_64.json}"
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
# LeakSanitizer is off: the leaks it would report come from lavapipe, LLVM's JIT and the validation layer
# (uninstrumented, unloaded before the check, so their frames no longer have names to suppress), and the
# slow unwinder that would name them deadlocks against LLVM registering its JIT frames (both take the
# unwinder's lock). Device memory is checked by the engine's own counters (the memory and fault tests).
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=0:strict_string_checks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
ctest --test-dir "$build" --output-on-failure -j2 --timeout 1200 "${select[@]}"
echo "sanitizer check took $(( $(date +%s) - start )) s"
