#!/usr/bin/env bash
# Regenerates the sample inputs in data/ with the project's own tools (data/README.md says what
# each file is). Deterministic: the same tools give the same bytes.
#   data/make_data.sh [BIN_DIR]      (default: build/tools, the tools built by scripts/setup.sh)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin=${1:-$here/../build/tools}
for t in stereo-cloud sq-filter sq-eval; do
  [ -x "$bin/$t" ] || { echo "make_data.sh: $bin/$t not found (build first, or give BIN_DIR)" >&2; exit 2; }
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$here"

# 1. The demo stereo pair: a textured ellipsoid (semi-axes 0.05 x 0.04 x 0.07 m) on a table
#    (z = 0 in its "world" frame), 640x480, f = 600 px, baseline 7 cm, seen from 0.64 m.
#    Not committed (two 600 KB PNGs): this command makes it in a second.
rm -rf stereo
"$bin/stereo-cloud" -q --make-synthetic stereo

# 2. root_from_left.txt: the left camera in the iCub root frame (x backward, z up). The pair's
#    world frame is put where scripts/demo.sh puts it: the object 0.3 m in front of the robot, the
#    table top at z = -0.19 m, i.e. root_from_world = [0 -1 0 -0.3; 1 0 0 0; 0 0 1 -0.19], and
#    root_from_left = root_from_world * world_from_left (12 numbers in stereo/world_from_left.txt).
awk 'BEGIN { split("0 -1 0 -0.3 1 0 0 0 0 0 1 -0.19", A, " ") }
     { for (j = 1; j <= 4; j++) W[NR, j] = $j }
     END {
       W[4, 1] = 0; W[4, 2] = 0; W[4, 3] = 0; W[4, 4] = 1
       for (i = 1; i <= 3; i++) {
         line = ""
         for (j = 1; j <= 4; j++) {
           s = 0
           for (k = 1; k <= 4; k++) s += A[(i - 1) * 4 + k] * W[k, j]
           if (s == 0) s = 0
           line = line (j > 1 ? " " : "") sprintf("%.12g", s)
         }
         print line
       }
       print "0 0 0 1"
     }' stereo/world_from_left.txt > root_from_left.txt

# 3. camera_scene.pcd: a scene in the camera's optical frame (x right, y down, z forward), as a
#    depth camera gives it: the pair's cloud, cropped to 0.4 x 0.4 x 0.5 m around the object and
#    downsampled to one point per 5 mm voxel, every other sq-filter step off (LZF-compressed PCD).
"$bin/stereo-cloud" -q --calib stereo/calib.yaml stereo/left.png stereo/right.png -o "$tmp/camera_full.pcd"
"$bin/sq-filter" -q "$tmp/camera_full.pcd" --crop=-0.2,-0.2,0.3,0.2,0.2,0.8 --voxel 0.005 --plane off \
  --density-min 0 --outlier-k 0 --no-cluster --format pcd-compressed -o camera_scene.pcd

# 4. icub_object.txt: an object-only cloud in the iCub root frame as text "x y z r g b", like the
#    iCub's reference clouds: the pair's masked object points mapped by root_from_left.txt,
#    downsampled to 3 mm (sq-filter with the plane step off).
"$bin/stereo-cloud" -q --calib stereo/calib.yaml --extrinsics root_from_left.txt --frame root \
  --mask stereo/mask.png stereo/left.png stereo/right.png -o "$tmp/object_root.pcd"
"$bin/sq-filter" -q "$tmp/object_root.pcd" --plane off --voxel 0.003 -o icub_object.txt

# 5. scene.pcd + scene_truth.json: a benchmark scene with known truth (sq-eval scene): the
#    "bottle" (0.033 x 0.033 x 0.095 m, e 0.1 / 1) on the iCub table in the root frame, seed 3,
#    1 mm noise, the table's points within 0.15 m kept; the camera centre is the PCD VIEWPOINT.
"$bin/sq-eval" scene -q --object bottle --seed 3 --table-radius 0.15 -o scene.pcd --truth scene_truth.json

ls -l stereo camera_scene.pcd icub_object.txt root_from_left.txt scene.pcd scene_truth.json
