#!/usr/bin/env bash
# The 10-million-point case of the bad-input matrix, as a measurement rather than a test
# (it takes tens of seconds): writes a synthetic scene of N points (default 10^7: a 1 m x 1 m table
# and a 6 x 8 x 10 cm box on it, 1 mm noise) as x y z text, then runs the tools on it under
# /usr/bin/time -v and prints each one's exit code, peak memory (maximum resident set size) and
# CPU time (user + sys).
#   scripts/big_cloud.sh [BUILD_DIR] [N]        (default: build, 10000000)
# The readers refuse more than CloudReadOptions::max_points points (sq/io/cloud_io.h) with
# exit 3 before allocating, so no header or input can make a tool allocate without bound.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
n=${2:-10000000}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

awk -v n="$n" 'BEGIN {
  srand(1);
  for (i = 0; i < n; ++i) {
    if (i % 10 < 7) { x = rand() - 0.5; y = rand() - 0.5; z = 0 }
    else {
      # the box: centre (0, 0, 0.05), half-sizes 0.03 0.04 0.05; its top and four sides
      f = int(rand() * 5); u = 2 * rand() - 1; v = 2 * rand() - 1
      if (f == 0) { x = 0.03 * u; y = 0.04 * v; z = 0.1 }
      else if (f == 1) { x = 0.03; y = 0.04 * u; z = 0.05 + 0.05 * v }
      else if (f == 2) { x = -0.03; y = 0.04 * u; z = 0.05 + 0.05 * v }
      else if (f == 3) { x = 0.03 * u; y = 0.04; z = 0.05 + 0.05 * v }
      else { x = 0.03 * u; y = -0.04; z = 0.05 + 0.05 * v }
    }
    # 1 mm noise (sum of uniforms, near Gaussian)
    printf "%.5f %.5f %.5f\n", x + 0.001 * (rand() + rand() - 1), y + 0.001 * (rand() + rand() - 1), z + 0.001 * (rand() + rand() - 1)
  }
}' > "$work/scene.txt"
echo "big_cloud: $n points, text $(du -m "$work/scene.txt" | cut -f1) MB; load: $(cut -d' ' -f1-3 /proc/loadavg)"

measure() {  # label, command...
  local label=$1
  shift
  local rc=0
  /usr/bin/time -v -o "$work/time.txt" "$@" 2>"$work/err.txt" || rc=$?
  local rss user sys
  rss=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$work/time.txt")
  user=$(awk -F': ' '/User time/ {print $2}' "$work/time.txt")
  sys=$(awk -F': ' '/System time/ {print $2}' "$work/time.txt")
  printf '%-44s exit %d  peak %5d MB  cpu %6.1f s\n' "$label" "$rc" $((rss / 1024)) "$(echo "$user + $sys" | bc)"
  [ "$rc" -eq 0 ] || sed 's/^/    /' "$work/err.txt" | tail -3
}

measure "sq-filter text -> binary PCD (steps off)" "$build/tools/sq-filter" -q --plane off --no-cluster --voxel 0 \
  --density-min 0 --outlier-k 0 "$work/scene.txt" -o "$work/scene.pcd"
echo "big_cloud: binary PCD $(du -m "$work/scene.pcd" | cut -f1) MB"
measure "sq-filter binary PCD (default pipeline, --up)" "$build/tools/sq-filter" -q --up 0,0,1 "$work/scene.pcd" -o "$work/object.pcd"
measure "sq-fit binary PCD (default: 1000-point solve)" "$build/tools/sq-fit" -q "$work/scene.pcd" -o "$work/fit.json"
measure "sq-fit text" "$build/tools/sq-fit" -q "$work/scene.txt" -o "$work/fit_text.json"
measure "sq-fit binary PCD on stdin" sh -c "'$build/tools/sq-fit' -q - -o '$work/fit_stdin.json' < '$work/scene.pcd'"
