#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) and runs each for a while on its corpus.
#   scripts/fuzz.sh [SECONDS_PER_TARGET]   (default 60)
# Prints, per target, the executions and the time run; a finding stops with the crash file
# (crash-*, leak-*, timeout-*, oom-*) in build-fuzz/findings/<target>/ and a non-zero exit.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-60}
build=$here/build-fuzz
for p in clang libclang-rt-14-dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || {
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "$p"; }
done
CC=clang CXX=clang++ cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSQ_FUZZ=ON \
  -DSQ_BUILD_TESTS=OFF -DSQ_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build" -j2 >/dev/null
status=0
printf '%-22s %12s %8s %s\n' target executions seconds result
for bin in "$build"/fuzz/*_fuzz; do
  name=$(basename "$bin" _fuzz)
  corpus=$(mktemp -d)
  cp "$here/fuzz/corpus/$name/"* "$corpus/" 2>/dev/null || true
  findings=$build/findings/$name
  mkdir -p "$findings"
  log=$findings/log.txt
  if "$bin" "$corpus" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -max_len=65536 \
      -artifact_prefix="$findings/" -print_final_stats=1 >"$log" 2>&1; then
    result="no finding"
  else
    result="FINDING: see $findings"
    status=1
  fi
  execs=$(grep -m1 'stat::number_of_executed_units' "$log" | awk '{print $2}')
  printf '%-22s %12s %8s %s\n' "$name" "${execs:-?}" "$seconds" "$result"
  rm -rf "$corpus"
done
exit $status
