#!/usr/bin/env bash
# Builds navcal and runs the whole test suite: `scripts/run-tests.sh [BUILD_DIR] [extra cmake args]`.
# With NAVCAL_SANITIZE=1 it builds with ASan + UBSan instead (default folder build-asan), at -O1
# with line tables only: half the compile time of -O2 -g, and the reports still name file and line.
set -euo pipefail
cd "$(dirname "$0")/.."
ctest_args=()
if [ "${NAVCAL_SANITIZE:-0}" = 1 ]; then
  dir=${1:-build-asan}
  flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DNAVCAL_SANITIZE=ON -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG")
  export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
  export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/scripts/lsan.supp}
  # Left out under the sanitizers, because the code they run is the code the other tests run, so
  # they would add minutes and no coverage: tests labelled `long` and QuickSeeds measure figures
  # over whole simulated runs (drift under faults, five seeds); the Slurm round trip (label
  # `slurm`) tests the cluster's daemons around the sweep commands the Sweep tests run.
  ctest_args=(-LE "long|slurm" -E "^QuickSeeds\\.")
else
  dir=${1:-build}
  flags=(-DCMAKE_BUILD_TYPE=Release)
fi
# A new build folder is a unity build (CMake joins up to 8 files of a target into one compile:
# the headers and their inline functions are compiled once per batch, not once per file; about
# 40 % less time for the sanitizer build, docs/architecture.md). It uses Ninja when that is installed
# (scripts/install-deps.sh installs it). An existing folder keeps what it was configured with.
if [ ! -f "$dir/CMakeCache.txt" ]; then
  flags+=(-DCMAKE_UNITY_BUILD=ON -DCMAKE_UNITY_BUILD_BATCH_SIZE=8)
  if command -v ninja > /dev/null; then flags+=(-G Ninja); fi
fi
cmake -S . -B "$dir" "${flags[@]}" "${@:2}"
cmake --build "$dir" -j"$(nproc)"
ctest --test-dir "$dir" --output-on-failure -j"$(nproc)" "${ctest_args[@]}"
