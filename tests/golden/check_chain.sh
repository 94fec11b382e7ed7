#!/usr/bin/env bash
# One golden case of the chain (scripts/golden_chain.sh), as ctest runs it:
#   tests/golden/check_chain.sh BUILD_DIR CASE [SCRATCH_DIR]
# Runs the case twice. Every file of tests/golden/chain/CASE must match the first run's output by
# `sq-eval compare` (default tolerances: 1 mm, 1 degree, relative 1e-6; its readable diff is
# printed on failure), and the two runs must be byte-identical once timing fields ("..._ms") are
# dropped. Exit 77 (ctest: skipped) when the case needs ../shared/data and it is absent.
set -uo pipefail
build=$(cd "$1" && pwd)
case_name=$2
here=$(cd "$(dirname "$0")/../.." && pwd)
scratch=${3:-$(mktemp -d)}
expected=$here/tests/golden/chain/$case_name
compare=$build/tools/sq-eval
rm -rf "$scratch/run1" "$scratch/run2"

for run in run1 run2; do
  bash "$here/scripts/golden_chain.sh" "$build" "$scratch/$run" "$case_name"
  rc=$?
  [ $rc -eq 77 ] && exit 77
  [ $rc -eq 0 ] || { echo "check_chain: $case_name: golden_chain.sh exited $rc" >&2; exit 1; }
done

# Timing fields dropped; the rest byte for byte.
untimed() { sed -E '/"[A-Za-z0-9_]*_ms": /d; s/"[A-Za-z0-9_]*_ms": [-0-9.eE+]*,? ?//g' "$1"; }

failed=0
[ -d "$expected" ] || { echo "check_chain: $expected is missing: run make -C scripts golden" >&2; exit 1; }
for want in "$expected"/*; do
  name=$(basename "$want")
  got=$scratch/run1/$name
  if [ ! -f "$got" ]; then
    echo "check_chain: $case_name: $name was not produced" >&2
    failed=1
    continue
  fi
  if ! "$compare" compare -q "$want" "$got"; then
    echo "check_chain: $case_name: $name differs from tests/golden/chain/$case_name/$name (above)" >&2
    failed=1
  fi
  if ! cmp -s <(untimed "$got") <(untimed "$scratch/run2/$name"); then
    echo "check_chain: $case_name: $name is not the same bytes in two runs (timings aside)" >&2
    failed=1
  fi
done
for got in "$scratch/run1"/*; do
  name=$(basename "$got")
  [ "$name" = inputs ] && continue
  [ -e "$expected/$name" ] || { echo "check_chain: $case_name: $name is not in the golden set" >&2; failed=1; }
done
[ $failed -eq 0 ] && echo "check_chain: $case_name: $(ls "$expected" | wc -l) files match"
exit $failed
