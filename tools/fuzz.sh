#!/usr/bin/env bash
# Fuzzes the readers of outside input (tests/fuzz/fuzz_*.cpp) with libFuzzer under ASan + UBSan, each
# target for a fixed time, starting from its seed corpus (tests/fuzz/corpus/<target>/).
#
#   tools/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]     (default 60 s; targets: every one)
#   env: FUZZ_BUILD (build folder, default build-fuzz), JOBS (build jobs, default nproc),
#        FUZZ_NICE (niceness of the build and the runs, default 0)
#
# Builds with clang (Debian's clang and libclang-rt-<version>-dev, installed if missing) in FUZZ_BUILD.
# New inputs go to FUZZ_BUILD/fuzz-corpus/<target>/, never into the repository; a crash, sanitizer report,
# leak, time-out (10 s per input) or out-of-memory (2 GiB) is written to FUZZ_BUILD/fuzz-findings/<target>/
# and the script exits 1. A finding is fixed in the reader, and its input copied into the seed corpus as
# crash-<what> so that every build's ctest replays it from then on (ctest -L fuzz_replay).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
seconds="${1:-60}"
shift || true
build="${FUZZ_BUILD:-build-fuzz}"
jobs="${JOBS:-$(nproc)}"
nice_n="${FUZZ_NICE:-0}"
all_targets=(ply safetensors pose intrinsics tum planes_json config_json manifest image)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all_targets[@]}")

# clang with the libFuzzer runtime: Debian 12 ships clang 14 with libclang_rt.fuzzer in libclang-rt-14-dev.
probe=$(mktemp -d)
trap 'rm -rf "$probe"' EXIT
echo 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }' >"$probe/p.cpp"
if ! clang++ -fsanitize=fuzzer,address,undefined "$probe/p.cpp" -o "$probe/p" 2>/dev/null; then
  echo "installing clang and its libFuzzer runtime (Debian: clang, libclang-rt-dev)"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends clang libclang-rt-dev >/dev/null
  clang++ -fsanitize=fuzzer,address,undefined "$probe/p.cpp" -o "$probe/p"
fi

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
nice -n "$nice_n" cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ \
  -DUNIPLANE_SANITIZE=ON -DUNIPLANE_FUZZ_ENGINE=ON "${launcher[@]}" >/dev/null
# The targets link only the readers (uniplane_host_io, uniplane_engine_io): no engine, no shaders.
nice -n "$nice_n" cmake --build "$build" -j"$jobs" --target $(printf 'fuzz_%s ' "${targets[@]}")

# Leaks are reported (LeakSanitizer on); the OpenCV decoders the image target drives are system code.
export ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
status=0
summary=()
for t in "${targets[@]}"; do
  work="$build/fuzz-corpus/$t"
  findings="$build/fuzz-findings/$t"
  mkdir -p "$work" "$findings"
  log="$build/fuzz-findings/$t.log"
  echo "== fuzz_$t for $seconds s (log: $log)"
  rc=0
  t0=$(date +%s)
  nice -n "$nice_n" "$build/tests/fuzz/fuzz_$t" "$work" "tests/fuzz/corpus/$t" -max_total_time="$seconds" \
    -timeout=10 -rss_limit_mb=2048 -max_len=65536 -artifact_prefix="$findings/" -print_final_stats=1 \
    >"$log" 2>&1 || rc=$?
  ran=$(( $(date +%s) - t0 ))
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  found=$(find "$findings" -type f | wc -l)
  summary+=("$(printf '%-12s %6s s %10s inputs %7s/s  %4s corpus files  %3s findings' "$t" "$ran" \
    "${runs:-?}" "${rate:-?}" "$(find "$work" -type f | wc -l)" "$found")")
  if [ "$rc" -ne 0 ] || [ "$found" -ne 0 ]; then
    status=1
    echo "fuzz_$t: FINDING (exit $rc), see $log and $findings/" >&2
    grep -E "ERROR: |runtime error|SUMMARY|fuzz: " "$log" | head -5 >&2 || true
  fi
done
printf '%s\n' "${summary[@]}"
exit "$status"
