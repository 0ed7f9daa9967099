#!/usr/bin/env bash
# Every libFuzzer target of fuzz/ is run by scripts/fuzz.sh and has a non-empty committed seed
# corpus fuzz/corpus/NAME/ (git keeps no empty folder: a missing one stops the CI's fuzz step).
set -euo pipefail
cd "$1"
status=0
for source in fuzz/*_fuzz.cpp; do
  name=$(basename "$source" _fuzz.cpp)
  if [ -z "$(ls -A "fuzz/corpus/$name" 2>/dev/null)" ]; then
    echo "fuzz/corpus/$name: no seed inputs for fuzz/${name}_fuzz.cpp"; status=1
  fi
  grep -qw "$name" scripts/fuzz.sh || { echo "scripts/fuzz.sh: target $name is not in its list"; status=1; }
  grep -q "navcal_add_fuzz_target(${name}_fuzz" fuzz/CMakeLists.txt ||
    { echo "fuzz/CMakeLists.txt: no target ${name}_fuzz"; status=1; }
done
exit $status
