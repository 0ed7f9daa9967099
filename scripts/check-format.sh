#!/usr/bin/env bash
# Fails when clang-format (14, .clang-format) would change any tracked C++ file.
set -euo pipefail
cd "$(dirname "$0")/.."
bad=$(git ls-files '*.cpp' '*.hpp' | while read -r f; do
  clang-format --dry-run --Werror "$f" >/dev/null 2>&1 || echo "$f"; done)
if [ -n "$bad" ]; then echo "clang-format would change:"; echo "$bad"; exit 1; fi
echo "clang-format: all files clean"
