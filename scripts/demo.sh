#!/usr/bin/env bash
# The main job on data the project generates: installs the dependencies and builds (setup.sh),
# then runs the whole chain on a rendered stereo pair of an object on a table:
#   stereo-cloud -> sq-filter -> sq-fit -> sq-grasp -> sq-eval render
# Outputs go to out/demo/ (override with OUT=...). Usage: scripts/demo.sh
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bash "$here/scripts/setup.sh" "$here/build"
bin=$here/build/tools
out=${OUT:-$here/out/demo}
rm -rf "$out"
mkdir -p "$out"
cd "$out"

step() { printf '\n== %s\n' "$*"; }

step "render a synthetic stereo pair (textured ellipsoid 0.05 x 0.04 x 0.07 m on a table)"
"$bin/stereo-cloud" --make-synthetic stereo
step "stereo-cloud: pair -> organized cloud, in the table's frame (z up)"
"$bin/stereo-cloud" --calib stereo/calib.yaml --extrinsics stereo/world_from_left.txt \
  stereo/left.png stereo/right.png -o scene.pcd
step "sq-filter: table plane and the object's cluster"
"$bin/sq-filter" -v scene.pcd --table table.json -o object.pcd
step "sq-fit: one superquadric (paper Eq. 2), kept above the table"
"$bin/sq-fit" object.pcd --table table.json -o fit.json --mesh fit.ply
# The scene's table frame to the iCub root frame: the object ends up 0.3 m in front of the robot
# (x backward), the table top at z = -0.19 m.
root_from_scene=0,-1,0,-0.3,1,0,0,0,0,0,1,-0.19,0,0,0,1
step "sq-grasp: hand poses for both iCub hands (paper Eq. 3)"
"$bin/sq-grasp" --robot "$here/robot/icub.yaml" --hand both --table table.json \
  --root-from-input "$root_from_scene" fit.json -o grasp.json --mesh hand.ply
step "sq-eval render: picture of cloud, model and hands"
"$bin/sq-eval" render --cloud object.pcd --fit fit.json --grasp grasp.json -o view.png

printf '\nDone. In %s:\n' "$out"
printf '  scene.pcd object.pcd   clouds (open with pcl_viewer or CloudCompare)\n'
printf '  table.json fit.json grasp.json   plane, superquadric, hand poses\n'
printf '  fit.ply hand.ply        meshes of the model and the posed hands\n'
printf '  view.png                the picture\n'
