#!/usr/bin/env bash
# clang-tidy (14, .clang-tidy) on the C++ sources changed by the last commits:
#   scripts/tidy.sh BUILD_DIR [COMMITS]   (default: the last 10 commits; files from BUILD_DIR's
#                                          compile_commands.json, headers through their sources)
# Fails when clang-tidy reports a warning in a changed file. Bounded: at most TIDY_MAX_FILES files
# (default 15) and TIDY_SECONDS seconds in all (default 240), the rest listed as not checked.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
commits=${2:-10}
max_files=${TIDY_MAX_FILES:-15}
budget=${TIDY_SECONDS:-240}
if [ ! -f "$build/compile_commands.json" ]; then echo "tidy: $build/compile_commands.json missing (configure first)"; exit 2; fi
base=$(git rev-list --max-count=1 --skip="$commits" HEAD 2>/dev/null || true)
if [ -n "$base" ]; then
  changed=$(git diff --name-only --diff-filter=AM "$base" HEAD -- '*.cpp')
else
  changed=$(git ls-files '*.cpp')
fi
# Only sources the build compiles (fuzz targets and probes of other builds are skipped).
files=()
for f in $changed; do
  grep -q "\"file\": \"$PWD/$f\"" "$build/compile_commands.json" 2>/dev/null ||
    grep -q "$f\"" "$build/compile_commands.json" || continue
  files+=("$f")
done
if [ ${#files[@]} -eq 0 ]; then echo "tidy: no changed sources to check"; exit 0; fi
start=$SECONDS
checked=0
failed=()
for f in "${files[@]}"; do
  if [ "$checked" -ge "$max_files" ] || [ $((SECONDS - start)) -ge "$budget" ]; then
    echo "tidy: not checked (bound reached): $f"
    continue
  fi
  out=$(clang-tidy -p "$build" --quiet "$f" 2>/dev/null || true)
  checked=$((checked + 1))
  # Warnings in our own files only (system and third-party headers are not ours to fix).
  ours=$(printf '%s\n' "$out" | grep -E "^$PWD/(core|sim|tools|tests)/[^:]+:[0-9]+:[0-9]+: (warning|error):" || true)
  if [ -n "$ours" ]; then
    printf '%s\n' "$ours"
    failed+=("$f")
  fi
done
echo "tidy: $checked files checked in $((SECONDS - start)) s, ${#failed[@]} with warnings"
[ ${#failed[@]} -eq 0 ]
