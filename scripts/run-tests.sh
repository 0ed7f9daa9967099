#!/usr/bin/env bash
# Builds navcal and runs the whole test suite: `scripts/run-tests.sh [BUILD_DIR] [extra cmake args]`.
# With NAVCAL_SANITIZE=1 it builds with ASan + UBSan instead (default folder build-asan).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${NAVCAL_SANITIZE:-0}" = 1 ]; then
  dir=${1:-build-asan}
  cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DNAVCAL_SANITIZE=ON "${@:2}"
  export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
  export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/scripts/lsan.supp}
else
  dir=${1:-build}
  cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release "${@:2}"
fi
cmake --build "$dir" -j"$(nproc)"
ctest --test-dir "$dir" --output-on-failure -j"$(nproc)"
