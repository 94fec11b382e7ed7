#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) and runs each for a while on its corpus.
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]   (default 60 s, every target)
# Prints, per target, the executions, the wall time, the CPU time (user + sys) and the result; a
# finding stops that target with the crash file (crash-*, leak-*, timeout-*, oom-*) in
# build-fuzz/findings/<target>/ and makes the exit status non-zero. Runs niced (the machine is
# shared): on a loaded machine the executions per wall second fall, the CPU time per execution
# does not.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-60}
shift || true
build=$here/build-fuzz
for p in clang libclang-rt-14-dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || {
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "$p"; }
done
CC=clang CXX=clang++ cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSQ_FUZZ=ON \
  -DSQ_BUILD_TESTS=OFF -DSQ_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build" -j2 >/dev/null
# A smaller quarantine and no malloc fill: the YAML and JSON readers allocate many small nodes per
# input, and ASan's defaults (256 MB quarantine, 4 KB 0xbe fill) made page faults and memset a
# third of the robot target's time. Use-after-free within the last 16 MB is still caught.
export ASAN_OPTIONS=quarantine_size_mb=16:max_malloc_fill_size=0
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for bin in "$build"/fuzz/*_fuzz; do targets+=("$(basename "$bin" _fuzz)"); done
fi
status=0
printf '%-14s %12s %8s %8s %s\n' target executions wall_s cpu_s result
for name in "${targets[@]}"; do
  bin=$build/fuzz/${name}_fuzz
  # Clouds (binary PCD/PLY with a few hundred points) need room; the documents are small.
  max_len=8192
  [ "$name" = cloud ] && max_len=65536
  corpus=$(mktemp -d)
  cp "$here/fuzz/corpus/$name/"* "$corpus/" 2>/dev/null || true
  findings=$build/findings/$name
  mkdir -p "$findings"
  log=$findings/log.txt
  if /usr/bin/time -f '%U %S' -o "$findings/time.txt" nice "$bin" "$corpus" -max_total_time="$seconds" \
      -rss_limit_mb=2048 -timeout=10 -max_len=$max_len -artifact_prefix="$findings/" -print_final_stats=1 \
      >"$log" 2>&1; then
    result="no finding"
  else
    result="FINDING: see $findings"
    status=1
  fi
  execs=$(grep -m1 'stat::number_of_executed_units' "$log" | awk '{print $2}')
  cpu=$(tail -n1 "$findings/time.txt" 2>/dev/null | awk '{printf "%.1f", $1 + $2}')
  printf '%-14s %12s %8s %8s %s\n' "$name" "${execs:-?}" "$seconds" "$cpu" "$result"
  rm -rf "$corpus"
done
exit $status
