#!/usr/bin/env bash
# Golden outputs of the chain's tools: one case per tool, each run on inputs the project makes
# deterministically (stereo-cloud's synthetic pair, sq-eval scene clouds) or on the PCL mug scene
# from ../shared/data when it is present.
#   scripts/golden_chain.sh BUILD_DIR OUT_DIR CASE
# CASE: stereo-cloud | sq-filter | sq-filter-mug | sq-fit | sq-grasp. Writes the case's outputs
# into OUT_DIR (their names are the files of tests/golden/chain/CASE/), its scratch inputs into
# OUT_DIR/inputs. Exit 77 when the case needs ../shared/data and it is absent.
# tests/golden/check_chain.sh compares them with tests/golden/chain/CASE (sq-eval compare);
# `make -C scripts golden` regenerates the expected files (review the diff: git diff tests/golden).
set -euo pipefail
build=$(cd "$1" && pwd)
out=$2
case_name=$3
here=$(cd "$(dirname "$0")/.." && pwd)
shared=${SQ_SHARED_DATA:-$here/../shared/data}
tools=$build/tools
mkdir -p "$out/inputs"
cd "$out"

scene() {  # an object-only view (1,000 points) of a catalogue object: scene NAME SEED EXTRA...
  local name=$1 seed=$2
  shift 2
  "$tools/sq-eval" scene -q --object "$name" --seed "$seed" --max-points 1000 "$@" \
    -o "inputs/$name.pcd" --truth "inputs/$name-truth.json" --table "inputs/$name-table.json"
}

case $case_name in
  stereo-cloud)
    # The demo's rendered pair, the object's pixels only (the pair's own mask); compressed, the
    # organized cloud's NaN pixels cost next to nothing.
    "$tools/stereo-cloud" -q --make-synthetic inputs/pair
    "$tools/stereo-cloud" -q --calib inputs/pair/calib.yaml --extrinsics inputs/pair/world_from_left.txt \
      --mask inputs/pair/mask.png --format pcd-compressed inputs/pair/left.png inputs/pair/right.png \
      -o cloud.pcd
    ;;
  sq-filter)
    # A ray-cast table-top scene with the table kept 0.15 m around the object, 1 mm noise.
    "$tools/sq-eval" scene -q --object mug --seed 4 --table-radius 0.15 --noise 0.001 \
      -o inputs/scene.pcd --truth inputs/truth.json
    "$tools/sq-filter" -q inputs/scene.pcd --table table.json -o object.pcd
    ;;
  sq-filter-mug)
    mug=$shared/pcl/table_scene_mug_stereo_textured.pcd
    if [ ! -f "$mug" ]; then
      echo "golden_chain: $mug is absent: skipping the PCL mug scene" >&2
      exit 77
    fi
    "$tools/sq-filter" -q "$mug" --table table.json -o object.pcd
    ;;
  sq-fit)
    scene bottle 3 --noise 0.001
    "$tools/sq-fit" -q inputs/bottle.pcd --solver ceres -o fit_ceres.json
    "$tools/sq-fit" -q inputs/bottle.pcd --solver ipopt -o fit_ipopt.json
    "$tools/sq-fit" -q inputs/bottle.pcd --table inputs/bottle-table.json -o fit_table.json
    scene sponge 5 --noise 0.001 --outliers 0.1
    "$tools/sq-fit" -q inputs/sponge.pcd --robust -o fit_robust.json
    # The L of tests/golden/inputs from a view that shows both of its limbs (two parts).
    "$tools/sq-eval" scene -q --mesh "$here/tests/golden/inputs/l_shape.obj" --name l_shape --seed 4 \
      --max-points 2000 -o inputs/l_shape.pcd --truth inputs/l_shape-truth.json
    "$tools/sq-fit" -q inputs/l_shape.pcd --parts -o fit_parts.json
    ;;
  sq-grasp)
    # The committed model of tests/golden/inputs/fit.json, both iCub hands, its scene's table.
    root_from_input=1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1
    "$tools/sq-grasp" -q --robot "$here/robot/icub.yaml" --hand both --plane 0,0,1,0.19 \
      --root-from-input "$root_from_input" "$here/tests/golden/inputs/fit.json" -o grasp.json
    ;;
  *)
    echo "golden_chain: unknown case '$case_name' (stereo-cloud, sq-filter, sq-filter-mug, sq-fit, sq-grasp)" >&2
    exit 2
    ;;
esac
