#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ with clang-14 (coverage + ASan + UBSan) in their own
# folder and runs each for a bounded time: `scripts/fuzz.sh [TARGET...]`.
#   FUZZ_SECONDS  seconds per target (default 20; hours for a long run: FUZZ_SECONDS=14400)
#   FUZZ_RUNS     stop a target after this many executions instead (FUZZ_RUNS=10000000: the goal of a
#                 long run; FUZZ_SECONDS still bounds each target's time)
#   FUZZ_TIMEOUT  seconds one input may take before it counts as a hang (default 10; a long run at
#                 `nice` on a busy machine needs more: the alarm counts wall time)
#   FUZZ_DIR      build folder (default build-fuzz)
# Each target starts from its committed seed corpus fuzz/corpus/TARGET/ and keeps what it learns
# in FUZZ_DIR/corpus/TARGET/ (never in the repository). A crash, an ASan/UBSan report, a broken
# invariant, a leak or a hang (FUZZ_TIMEOUT) stops the script with status 1 and leaves the input as
# FUZZ_DIR/crash-*, timeout-* or leak-*; the executions reached are printed per target.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${FUZZ_DIR:-build-fuzz}
seconds=${FUZZ_SECONDS:-20}
runs=()
if [ -n "${FUZZ_RUNS:-}" ]; then runs=(-runs="$FUZZ_RUNS"); fi
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(telemetry_line reference_table calibration_file scenario trajectory mcap frames_csv meta_yaml track_csv
           sweep_file recording_detections)
fi
launcher=()
if command -v ccache > /dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S . -B "$dir" -G Ninja -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
  -DCMAKE_BUILD_TYPE= -DCMAKE_CXX_FLAGS="-O1 -gline-tables-only" -DNAVCAL_FUZZ=ON -DNAVCAL_BUILD_TESTS=OFF -DCMAKE_UNITY_BUILD=ON -DCMAKE_UNITY_BUILD_BATCH_SIZE=8 "${launcher[@]}" > /dev/null
cmake --build "$dir" -j"$(nproc)" --target "${targets[@]/%/_fuzz}"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/scripts/lsan.supp}
status=0
for t in "${targets[@]}"; do
  work="$dir/corpus/$t"
  mkdir -p "$work"
  log="$dir/$t.log"
  if "$dir/fuzz/${t}_fuzz" "$work" "fuzz/corpus/$t" -max_total_time="$seconds" "${runs[@]}" -timeout="${FUZZ_TIMEOUT:-10}" -rss_limit_mb=2048 \
       -max_len=4096 -print_final_stats=1 -artifact_prefix="$dir/" > "$log" 2>&1; then
    echo "$t: $(grep -m1 -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$') executions, no crash"
  else
    echo "$t: FAILED (see $log)"; tail -n 30 "$log"; status=1
  fi
done
exit $status
