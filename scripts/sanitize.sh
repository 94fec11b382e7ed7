#!/usr/bin/env bash
# Builds the project with AddressSanitizer + UndefinedBehaviorSanitizer into build-asan and runs
# the whole test suite under them (leak detection on, first UB report fatal).
#   scripts/sanitize.sh
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
SQ_CMAKE_ARGS="-DCMAKE_BUILD_TYPE=RelWithDebInfo -DSQ_SANITIZE=ON -DSQ_BUILD_BENCHMARKS=OFF" \
  bash "$here/scripts/setup.sh" "$here/build-asan"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir "$here/build-asan" --output-on-failure -j2
