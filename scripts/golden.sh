#!/usr/bin/env bash
# Golden-output regression for sq-eval: deterministic scenes (a superquadric and a non-convex mesh),
# scores of committed fit/grasp documents against them, and their aggregation.
#   scripts/golden.sh BUILD_DIR OUT_DIR
# tests/sq_eval_golden_test.cpp runs this into a scratch directory and compares OUT_DIR with
# tests/golden/expected (numbers within tolerances). Regenerate the expected files ONLY on purpose:
#   make -C scripts golden       (then read the diff: git diff tests/golden)
set -euo pipefail
build=$1
out=$2
here=$(cd "$(dirname "$0")/.." && pwd)
eval_tool="$build/tools/sq-eval"
mkdir -p "$out"
cp "$here/tests/golden/inputs/"* "$out/"
cd "$out"
"$eval_tool" scene -q --superquadric 0.04,0.03,0.06,0.3,0.8 --name rounded_box --seed 1 --jitter 0 --max-points 150 \
  -o box_cloud.txt --truth box_truth.json --table box_table.json
"$eval_tool" scene -q --mesh l_shape.obj --name l_shape --seed 2 --jitter 0 --noise 0.002 --outliers 0.05 --max-points 150 \
  -o l_cloud.txt --truth l_truth.json
"$eval_tool" score -q --truth box_truth.json --fit fit.json --grasp grasp.json --scene golden/box -o box_score.json
"$eval_tool" score -q --truth l_truth.json --fit fit.json --scene golden/l_shape -o l_score.json
"$eval_tool" aggregate -q --csv scores.csv -o report.md box_score.json l_score.json
rm -f fit.json grasp.json l_shape.obj
