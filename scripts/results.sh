#!/usr/bin/env bash
# Regenerates docs/results.md: the toolkit's current headline figures, each table after the exact
# command that produced it. Every number in the file is parsed from the runs below; nothing is typed
# in by hand. Current figures only: rerun the script to update them (git keeps the old ones).
#
#   scripts/results.sh BUILD_DIR [OUT]            # OUT defaults to docs/results.md
#   scripts/results.sh BUILD_DIR [OUT] --full     # also the heavy sections (marked "full" below)
#   scripts/results.sh BUILD_DIR [OUT] --sections accuracy,grasp [--logs DIR]
#   scripts/results.sh BUILD_DIR [OUT] --logs DIR --render-only   # the document again from kept logs
#   make -C scripts results [BUILD=...] [RESULTS_ARGS=--full]
#
# Needs the built tools and benchmarks (BUILD_DIR/bench/*_bench, BUILD_DIR/tools/...), bash,
# python3 and /usr/bin/time; never builds anything. Runs from the repository root (grasp_bench reads
# robot/icub.yaml there). Sections needing ../shared/data (Middlebury, chessboards, real clouds, YCB
# meshes) are skipped with a note when it is absent. --logs DIR keeps every command's raw output.
#
# Sections, in order, with their wall time on the shared 2-core machine (other builds running).
#   startup   scripts/startup_bench.py: each tool's --version and whole sq-fit / sq-grasp /
#             sq-eval score calls, a process per call, 21 runs each                     ~0.5 min
# Without --full: 16 minutes at load average 3-5, 23 minutes at 5-7, 15.5 minutes of CPU (the
# accuracy runs but the report seeds' go in pairs, one per core):
#   fitspeed  fit_bench: Ceres, Ceres with the camera, Ipopt at 200 / 1,000 / 5,000 / 50,000
#             points, --robust at 1,000                                                 ~0.5 min
#   accuracy  fit_accuracy_bench: report and tune seeds with and without the camera (six and
#             four conditions), held-out seeds 2-6 (120 views, three conditions), table-top
#             views with the support plane, 200 / 5,000 points                         ~10-15 min
#   grasp     grasp_bench --defaults-only, --fitted-camera, BM_GraspPerHand               ~1 min
#   filter    filter_bench, one process per scene (a clean peak RSS); sq-filter on the two
#             real PCL scenes                                                             ~1 min
#   stereo    stereo_bench; stereo-cloud --evaluate on Middlebury (defaults, plain SGBM,
#             --no-fill); --calibrate on the OpenCV chessboards                         ~0.5 min
#   eval      eval_bench; sq-eval batch: 1,000 random scenes, 60 paper-object scenes with
#             the table and both solvers                                               ~2-4.5 min
#   sim       sim_bench: CPU per simulated grasp-and-lift trial (MuJoCo; skipped when not built);
#             make -C scripts sim: the paper's six objects and eight YCB meshes x 10 trials   ~4 min
#   real      sq-fit on the real clouds of ../shared/data, each solver; each real cloud
#             through sq-filter, sq-fit and sq-eval check with default flags          ~0.3 min
# Only with --full (16 minutes more at load 6-8; 9.8 minutes of CPU):
#   heldout   fit_accuracy_bench seeds=2-21 (480 views), 2 mm noise, with / without camera ~12 min
#   bigcloud  scripts/big_cloud.sh (10^7 points; about 1 GB of memory, 360 MB in /tmp)    ~1 min
#   makeeval  make -C scripts eval: the paper's six objects x 10 trials, both solvers      ~3 min
#   generators fit_generators_bench: tuning and held-out scene generators x corruptions,
#             24 views each, with / without camera, side by side; --robust at 20 / 40 %
#             outliers                                                                 ~25 min
# Google Benchmark programs run three repetitions and the document gives their medians.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
usage() { sed -n '5,9p' "$0" | sed 's/^#  *//' >&2; exit 2; }

build="" out="" full=0 sections="" logs="" render_only=0
while [ $# -gt 0 ]; do
  case $1 in
    --full) full=1 ;;
    --sections) sections=${2:?--sections needs a list}; shift ;;
    --logs) logs=${2:?--logs needs a directory}; shift ;;
    --render-only) render_only=1 ;;
    -h|--help) usage ;;
    -*) echo "results.sh: unknown option $1" >&2; usage ;;
    *) if [ -z "$build" ]; then build=$1; elif [ -z "$out" ]; then out=$1; else usage; fi ;;
  esac
  shift
done
[ -n "$build" ] || usage
build=$(cd "$build" && pwd)
out=${out:-$root/docs/results.md}
case $out in /*) ;; *) out=$PWD/$out ;; esac
shared=$(cd "$root/.." && pwd)/shared/data
all_sections="startup fitspeed accuracy grasp filter stereo eval sim real"
[ "$full" = 1 ] && all_sections="$all_sections heldout bigcloud makeeval generators"
[ -n "$sections" ] && all_sections=${sections//,/ }
for section in $all_sections; do
  case " startup accuracy fitspeed grasp filter stereo eval sim real heldout bigcloud makeeval generators " in
    *" $section "*) ;;
    *) echo "results.sh: unknown section $section" >&2; exit 2 ;;
  esac
done
for tool in python3 /usr/bin/time; do
  command -v "$tool" >/dev/null || { echo "results.sh: $tool is needed" >&2; exit 2; }
done

# Every output goes to $logs (shown as LOGS in the document): a scratch directory unless --logs.
if [ "$render_only" = 1 ]; then
  [ -n "$logs" ] && [ -f "$logs/manifest" ] || { echo "results.sh: --render-only needs --logs DIR of a run" >&2; exit 2; }
  logs=$(cd "$logs" && pwd)
  full=$(grep -q '^section heldout' "$logs/manifest" && echo 1 || echo 0)
elif [ -n "$logs" ]; then
  mkdir -p "$logs" && logs=$(cd "$logs" && pwd)
  if [ -n "$(ls -A "$logs")" ]; then
    [ -f "$logs/manifest" ] || { echo "results.sh: --logs $logs is neither empty nor an earlier log directory" >&2; exit 2; }
    rm -rf "${logs:?}"/{*.cmd,*.out,*.err,*.rc,*.time,*.load,*.json,*.jsonl,*.file,*.csv,*.pcd,*.yaml,eval,manifest}
  fi
else
  logs=$(mktemp -d)
  trap 'rm -rf "$logs"' EXIT
fi
cd "$root"

loadavg() { cut -d' ' -f1-3 /proc/loadavg; }
note() { printf '%s\n' "$*" >> "$logs/manifest"; }
# A tool is built as BUILD/tools/NAME or BUILD/tools/NAME/NAME.
tool() {
  local p
  for p in "$build/tools/$1" "$build/tools/$1/$1"; do
    if [ -f "$p" ] && [ -x "$p" ]; then echo "$p"; return 0; fi
  done
  echo "$build/tools/$1"
}
bench() { echo "$build/bench/$1"; }
# The command as one would type it: words with shell characters in single quotes.
show() {
  local a s=""
  for a in "$@"; do
    if [[ $a =~ ^[A-Za-z0-9_./=,:+@%-]+$ ]]; then s+="$a "; else s+="'${a//\'/\'\\\'\'}' "; fi
  done
  printf '%s' "${s% }"
}
# run ID COMMAND...: stdout, stderr, exit code, wall / user / sys / max RSS (of the largest process)
# and the load average before and after, all under $logs/ID.*.
run() {
  local id=$1 rc=0 l0
  shift
  show "$@" > "$logs/$id.cmd"
  l0=$(loadavg)
  printf '[results %s] %s: %s\n' "$(date +%T)" "$id" "$(cat "$logs/$id.cmd")" >&2
  /usr/bin/time -f '%e %U %S %M' -o "$logs/$id.time" "$@" > "$logs/$id.out" 2> "$logs/$id.err" || rc=$?
  echo "$rc" > "$logs/$id.rc"
  echo "$l0 $(loadavg)" > "$logs/$id.load"
  note "run $id"
  [ "$rc" -eq 0 ] || printf '[results] %s: exit %d (%s)\n' "$id" "$rc" "$(tail -1 "$logs/$id.err")" >&2
  return 0
}
# run_gb ID COMMAND...: a Google Benchmark program, three repetitions, their medians in LOGS/ID.json.
run_gb() {
  local id=$1
  shift
  run "$id" "$@" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true --benchmark_out="$logs/$id.json" \
    --benchmark_out_format=json
}
# need FILE...: all present and executable, else the section is skipped with a note.
need() {
  local f
  for f in "$@"; do
    [ -x "$f" ] || { note "skip $section not built: ${f#"$build"/} (BUILD_DIR/${f#"$build"/})"; return 1; }
  done
}
have_shared() {
  [ -e "$shared/$1" ] || { note "skip_part $section ../shared/data/$1 is absent"; return 1; }
}

# fit_accuracy_bench is one thread and reports thread CPU time: the runs of a pair go side by side
# (one per core), except the report seeds', whose CPU column the fit speed section quotes.
together() { note "together $1 $2"; }  # the next two runs go side by side
# NAME BENCH ARGS...: NAME_v1 (camera given) and NAME_v0 (not) side by side, one per core.
both_cameras() {
  local name=$1 b=$2 cam
  shift 2
  together "${name}_v1" "${name}_v0"
  for cam in 1 0; do
    run "${name}_v$cam" "$b" "$@" viewpoint=$cam &
  done
  wait
}
run_accuracy() {
  local b
  b=$(bench fit_accuracy_bench)
  need "$b" || return 0
  for cam in 1 0; do
    run "acc_report_v$cam" "$b" seeds=report points=1000 conditions=clean,noise,outliers,both,out20,out40 shapes=1 viewpoint=$cam
  done
  both_cameras acc_tune "$b" seeds=tune points=1000 conditions=clean,noise,outliers,both shapes=1
  both_cameras acc_seeds "$b" seeds=2-6 points=1000 conditions=clean,noise,outliers shapes=1
  together acc_table acc_sizes
  run acc_table "$b" scenes=table plane=1 seeds=report points=1000 conditions=clean,noise,outliers,both &
  run acc_sizes "$b" seeds=report points=200,5000 conditions=clean,noise,outliers &
  wait
}

run_startup() {
  need "$(tool sq-fit)" "$(tool sq-grasp)" "$(tool sq-eval)" "$(tool sq-filter)" "$(tool stereo-cloud)" || return 0
  run startup python3 scripts/startup_bench.py "$build" --runs 21 --json "$logs/startup.json"
}

run_fitspeed() {
  local b
  b=$(bench fit_bench)
  need "$b" || return 0
  run_gb fitspeed "$b" '--benchmark_filter=BM_FitLm/|BM_FitLmViewpoint/|BM_FitLmRobust/|BM_FitCeres/|BM_FitIpopt/'
  # The accuracy bench's noisy and clean report views at 1,000 points: the median CPU per fit.
  if [[ " $all_sections " != *" accuracy "* ]] && need "$(bench fit_accuracy_bench)"; then
    for cam in 1 0; do
      run "acc_report_v$cam" "$(bench fit_accuracy_bench)" seeds=report points=1000 \
        conditions=clean,noise,outliers,both,out20,out40 shapes=1 viewpoint=$cam
    done
  fi
}

run_grasp() {
  local b
  b=$(bench grasp_bench)
  need "$b" || return 0
  [ -d "$shared/ycb" ] || note "skip_part grasp ../shared/data/ycb is absent: the YCB rows are empty"
  run grasp_defaults "$b" --defaults-only
  run grasp_camera "$b" --fitted-camera
  run_gb grasp_timing "$b" --no-tables
}

run_filter() {
  local b f name
  b=$(bench filter_bench)
  if need "$b"; then
    for name in BM_DefaultChainOrganized300k BM_DefaultChainOrganized300kWall BM_CroppedChainOrganized300kWall \
      BM_DefaultChainMugScene; do
      run_gb "filter_$name" "$b" "--benchmark_filter=^$name(/|\$)"
    done
  fi
  f=$(tool sq-filter)
  need "$f" || return 0
  if have_shared pcl/table_scene_mug_stereo_textured.pcd; then
    run filter_mug "$f" "$shared/pcl/table_scene_mug_stereo_textured.pcd" --crop -10,-10,0,10,10,1.5 \
      --report "$logs/filter_mug.json" -o "$logs/mug.pcd"
  fi
  if have_shared pcl/milk_cartoon_all_small_clorox.pcd; then
    run filter_milk "$f" "$shared/pcl/milk_cartoon_all_small_clorox.pcd" --all --report "$logs/filter_milk.json" \
      -o "$logs/milk_objects.pcd"
  fi
}

run_stereo() {
  local b s m o n i
  b=$(bench stereo_bench)
  if need "$b"; then
    run_gb stereo_bench "$b"
  fi
  s=$(tool stereo-cloud)
  need "$s" || return 0
  m=$shared/middlebury/MiddEval3-trainingQ
  if have_shared middlebury/MiddEval3-trainingQ; then
    run stereo_midd "$s" --evaluate "$m/Adirondack" "$m/Recycle" "$m/Playtable" "$m/ArtL" -o "$logs/stereo_midd.json"
    run stereo_midd_plain "$s" --evaluate "$m/Adirondack" "$m/Recycle" "$m/Playtable" "$m/ArtL" --p1 600 \
      --pre-filter-cap 15 --no-pad --no-fill --smooth-radius 0 -o "$logs/stereo_midd_plain.json"
    run stereo_midd_nofill "$s" --evaluate "$m/Adirondack" "$m/Recycle" "$m/Playtable" "$m/ArtL" --no-fill \
      -o "$logs/stereo_midd_nofill.json"
  fi
  if have_shared opencv/left01.jpg; then
    o=$shared/opencv
    n=(01 02 03 04 05 06 07 08 09 11 12 13 14)
    local imgs=()
    for i in "${n[@]}"; do imgs+=("$o/left$i.jpg"); done
    for i in "${n[@]}"; do imgs+=("$o/right$i.jpg"); done
    run stereo_calib "$s" --calibrate --board 9x6 --square 0.025 "${imgs[@]}" -o "$logs/calib.yaml"
  fi
}

run_eval() {
  local b e
  b=$(bench eval_bench)
  if need "$b"; then
    run_gb eval_bench "$b"
  fi
  e=$(tool sq-eval)
  need "$e" || return 0
  run eval_random "$e" batch --count 1000 --objects random --workers 2 --robot robot/icub.yaml -o "$logs/eval_random.jsonl"
  run eval_paper "$e" batch --count 60 --objects paper --solvers both --table-radius 0.15 --noise 0.002 \
    --robot robot/icub.yaml --workers 2 -o "$logs/eval_paper.jsonl"
}

run_sim() {
  local b
  b=$(bench sim_bench)
  need "$b" || return 0
  run_gb sim_bench "$b"
  need "$(tool sq-eval-sim)" "$(tool sq-grasp)" "$(tool sq-filter)" || return 0
  run simchain make -C scripts sim -j2 BUILD="$build" OUT="$logs/simchain" SOLVERS=ceres TRIALS=10
}

run_real() {
  local f file solver k=0
  f=$(tool sq-fit)
  need "$f" || return 0
  have_shared find-superquadric || return 0
  for file in superquadric-lib/example-bottle superquadric-lib/example-drill pcl/milk.pcd find-superquadric/box.txt \
    find-superquadric/car.txt find-superquadric/cleanser.txt find-superquadric/cylinder.txt find-superquadric/toy.txt; do
    [ -e "$shared/$file" ] || { note "skip_part real ../shared/data/$file is absent"; continue; }
    for solver in lm ceres ipopt; do
      k=$((k + 1))
      run "real_$(printf %02d $k)" "$f" -q --solver "$solver" "$shared/$file" -o "$logs/real_$(printf %02d $k).json"
      echo "$file" > "$logs/real_$(printf %02d $k).file"
    done
  done
  check_real
}

# The pixel boxes of the milk scene's objects in its 640 x 480 Kinect image (f = 525), as in
# tests/real_fit_test.cpp: the cluster whose centroid projects into a box is that object.
milk_cluster() {  # REPORT NAME -> the cluster index, or nothing
  python3 - "$1" "$2" <<'PY'
import json, sys
boxes = {"carton": (235, 75, 325, 220), "bleach": (405, 90, 495, 250), "detergent": (90, 150, 190, 290)}
u0, v0, u1, v1 = boxes[sys.argv[2]]
for k, c in enumerate(json.load(open(sys.argv[1])).get("clusters", [])):
    x, y, z = c["centroid"]
    if z > 0 and u0 <= 525 * x / z + 319.5 <= u1 and v0 <= 525 * y / z + 239.5 <= v1:
        print(k)
        break
PY
}

# realchk_NN: sq-fit (with the filter's table when there is one) and sq-eval check on OBJECT.
check_fit() {  # ID NAME OBJECT [TABLE]
  local id=$1 name=$2 object=$3 table=${4:-}
  local targs=()
  [ -n "$table" ] && targs=(--table "$table")
  run "${id}_fit" "$f" -q ${targs[@]+"${targs[@]}"} "$object" -o "$logs/${id}_fit.json"
  run "${id}_check" "$e" check --cloud "$object" --fit "$logs/${id}_fit.json" ${targs[@]+"${targs[@]}"} \
    -o "$logs/${id}_check.json"
  echo "$name" > "$logs/$id.file"
}

# Every real cloud through the chain with default flags, judged without truth (sq-eval check):
# the object-only clouds (no table: none is asked for), the mug scene's mug and the milk scene's
# three objects (sq-filter --all), each fitted above the table the filter found.
check_real() {
  local e filter file id k=0 name c
  e=$(tool sq-eval) filter=$(tool sq-filter)
  need "$filter" "$e" || return 0
  for file in superquadric-lib/example-bottle superquadric-lib/example-drill pcl/milk.pcd find-superquadric/box.txt \
    find-superquadric/car.txt find-superquadric/cleanser.txt find-superquadric/cylinder.txt find-superquadric/toy.txt; do
    [ -e "$shared/$file" ] || { note "skip_part real ../shared/data/$file is absent"; continue; }
    k=$((k + 1)) id=realchk_$(printf %02d $k)
    run "${id}_filter" "$filter" -q "$shared/$file" --report "$logs/${id}_report.json" -o "$logs/$id.pcd"
    check_fit "$id" "$file" "$logs/$id.pcd"
  done
  file=pcl/table_scene_mug_stereo_textured.pcd
  if have_shared "$file"; then
    k=$((k + 1)) id=realchk_$(printf %02d $k)
    run "${id}_filter" "$filter" -q "$shared/$file" --table "$logs/${id}_table.json" --report "$logs/${id}_report.json" \
      -o "$logs/$id.pcd"
    check_fit "$id" "$file: mug" "$logs/$id.pcd" "$logs/${id}_table.json"
  fi
  file=pcl/milk_cartoon_all_small_clorox.pcd
  have_shared "$file" || return 0
  k=$((k + 1)) id=realchk_$(printf %02d $k)
  run "${id}_filter" "$filter" -q "$shared/$file" --all --table "$logs/${id}_table.json" \
    --report "$logs/${id}_report.json" -o "$logs/${id}_cluster.pcd"
  for name in carton bleach detergent; do
    c=$(milk_cluster "$logs/${id}_report.json" "$name" 2>/dev/null || true)
    [ -n "$c" ] || { note "skip_part real no cluster of the milk scene's $name"; continue; }
    check_fit "${id}_$name" "$file: $name (cluster $c)" "$logs/${id}_cluster_$c.pcd" "$logs/${id}_table.json"
  done
}

run_heldout() {
  local b
  b=$(bench fit_accuracy_bench)
  need "$b" || return 0
  both_cameras heldout "$b" seeds=2-21 points=1000 conditions=noise shapes=1
}

run_generators() {
  local b
  b=$(bench fit_generators_bench)
  need "$b" || return 0
  both_cameras generators "$b" views=24
  run generators_robust "$b" views=24 viewpoint=0 robust=1 conditions=bbox20,bbox40
}

run_bigcloud() {
  need "$(tool sq-filter)" "$(tool sq-fit)" || return 0
  [ -x "$build/tools/sq-filter" ] || { note "skip $section scripts/big_cloud.sh expects BUILD_DIR/tools/sq-filter"; return 0; }
  run bigcloud scripts/big_cloud.sh "$build"
}

run_makeeval() {
  need "$(tool sq-eval)" "$(tool sq-fit)" "$(tool sq-filter)" "$(tool sq-grasp)" || return 0
  [ -x "$build/tools/sq-eval" ] || { note "skip $section scripts/Makefile expects BUILD_DIR/tools/sq-eval"; return 0; }
  run makeeval make -C scripts eval -j2 BUILD="$build" OUT="$logs/eval" \
    OBJECTS="bottle cereal_box ball mug sponge toy_car" TRIALS=10
  [ -f "$logs/eval/results.csv" ] && cp "$logs/eval/results.csv" "$logs/makeeval.csv"
  return 0
}

start=$(date +%s)
if [ "$render_only" != 1 ]; then
  note "start $start $(date -u '+%F %T') $(loadavg)"
  for section in $all_sections; do
    s0=$(date +%s)
    note "section $section $s0 $(loadavg)"
    "run_$section"
    note "end $section $(( $(date +%s) - s0 )) $(loadavg)"
  done
  note "stop $(date +%s) $(loadavg)"
fi

mkdir -p "$(dirname "$out")"
python3 - "$logs" "$build" "$root" "$shared" "$full" > "$out.tmp" <<'PY' || { rm -f "$out.tmp"; exit 1; }
import csv, json, os, re, statistics, subprocess, sys

logs, build, root, shared, full = sys.argv[1:6]
out = []
w = out.append


def read(name, default=None):
    p = os.path.join(logs, name)
    if not os.path.exists(p):
        return default
    with open(p) as f:
        return f.read()


def shell(cmd, cwd=None):
    try:
        return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ""


def quantile(v, q):  # linear interpolation between order statistics, as the bench and sq-eval
    v = sorted(v)
    if not v:
        return float("nan")
    pos = q * (len(v) - 1)
    i = int(pos)
    f = pos - i
    return v[i] * (1 - f) + v[i + 1] * f if i + 1 < len(v) else v[-1]


def f2(x, d=2):
    return "-" if x is None or x != x else f"{x:.{d}f}"


def table(header, rows):
    """A Markdown table: the header cells, the rule, then each row (a list of cells, or a line as is)."""
    w("| " + " | ".join(header) + " |")
    w("|" + "---|" * len(header))
    for r in rows:
        w(r if isinstance(r, str) else "| " + " | ".join(r) + " |")


manifest = [l.split() for l in (read("manifest", "") or "").splitlines() if l.strip()]
ran = {l[1] for l in manifest if l[0] == "run"}
skips, parts, ended = {}, {}, {}
for l in manifest:
    if l[0] == "skip":
        skips.setdefault(l[1], []).append(" ".join(l[2:]))
    if l[0] == "skip_part":
        parts.setdefault(l[1], []).append(" ".join(l[2:]))
    if l[0] == "end":
        ended[l[1]] = (int(l[2]), " ".join(l[3:6]))
sections_run = [l[1] for l in manifest if l[0] == "section"]
alongside = {}
for l in manifest:
    if l[0] == "together":
        alongside[l[1]], alongside[l[2]] = l[2], l[1]


def ok(rid):
    return rid in ran and (read(rid + ".rc", "1").strip() == "0")


def command(rid):
    t = (read(rid + ".time", "") or "").split()
    load = (read(rid + ".load", "") or "").split()
    rc = read(rid + ".rc", "?").strip()
    w("")
    w("    " + read(rid + ".cmd", "?").strip())
    w("")
    facts = []
    if len(t) >= 4:
        facts.append(f"wall {float(t[0]):.1f} s, CPU {float(t[1]) + float(t[2]):.1f} s (user + sys), max RSS "
                     f"{int(t[3]) / 1024:.0f} MB")
    if len(load) >= 6:
        facts.append(f"load average {load[0]} before, {load[3]} after")
    if rid in alongside:
        facts.append(f"run at the same time as `{alongside[rid]}`, one per core")
    if rc != "0":
        err = (read(rid + ".err", "") or "").strip().splitlines()
        facts.append(f"**exit {rc}**" + (f": {err[-1]}" if err else ""))
    w("(" + "; ".join(facts) + ")")
    w("")


def section_head(name, title):
    w("")
    w(f"## {title}")
    if name in ended:
        secs, load = ended[name]
        w("")
        w(f"Section wall time {secs / 60:.1f} min; load average at its end {load}.")
    for s in skips.get(name, []):
        w("")
        w(f"Skipped: {s}.")
    for s in parts.get(name, []):
        w("")
        w(f"Not run: {s}.")


def gbench(name):
    txt = read(name)
    if not txt:
        return {}
    try:
        data = json.loads(txt)
    except json.JSONDecodeError:
        return {}
    # The median of the repetitions when there are several, under the name without Google Benchmark's
    # suffixes (/min_time:2.000, /iterations:20, /real_time, _median).
    runs = data.get("benchmarks", [])
    medians = [b for b in runs if b.get("run_type") == "aggregate" and b.get("aggregate_name") == "median"]
    errors = [b for b in runs if b.get("error_occurred")]
    result = {}
    for b in errors + (medians or runs):
        name = re.sub(r"_median$", "", b["name"])
        result[re.sub(r"/(min_time:[\d.]+|iterations:\d+|real_time)", "", name)] = b
    return result


def ms(b, key="cpu_time"):
    if b is None or b.get("error_occurred"):
        return None
    unit = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b.get("time_unit", "ns")]
    return b[key] * unit


# ---------------------------------------------------------------- header
start = next((l for l in manifest if l[0] == "start"), None)
stop = next((l for l in manifest if l[0] == "stop"), None)
cache = {}
cpath = os.path.join(build, "CMakeCache.txt")
if os.path.exists(cpath):
    for line in open(cpath, errors="replace"):
        m = re.match(r"^([A-Za-z_]+):[A-Z]+=(.*)$", line.strip())
        if m:
            cache[m.group(1)] = m.group(2)
src = cache.get("CMAKE_HOME_DIRECTORY", "")
src_commit = shell(["git", "-C", src, "log", "-1", "--format=%H %cd", "--date=short"]) if src else ""
src_dirty = shell(["git", "-C", src, "status", "--porcelain", "--untracked-files=no"]) if src else ""
own_commit = shell(["git", "-C", root, "log", "-1", "--format=%H"])
cpu_model = ""
for line in open("/proc/cpuinfo"):
    if line.startswith("model name"):
        cpu_model = line.split(":", 1)[1].strip()
        break
mem_kb = next((int(l.split()[1]) for l in open("/proc/meminfo") if l.startswith("MemTotal")), 0)

w("# Results")
w("")
w("The toolkit's current headline figures. **Generated by `scripts/results.sh`; do not edit by hand**:")
w("every number below is parsed from the output of the command printed above its table, run by")
w("that script. To regenerate: `scripts/results.sh BUILD_DIR` (or `make -C scripts results`),")
w("`--full` for the heavy sections. Commands run from the repository root; `BUILD` stands for the")
w("build directory below and `LOGS` for a scratch directory the outputs go to (kept with `--logs DIR`).")
w("The machine is shared: CPU times are the figures to compare, wall times")
w("grow with the load average, which is given for every command. Google Benchmark figures are the")
w("medians of three repetitions.")
w("")
w("| machine and build | |")
w("|---|---|")
if start:
    w(f"| date (UTC) | {start[2]} {start[3]} |")
w(f"| cores (`nproc`) | {shell(['nproc'])} ({cpu_model}, {mem_kb / 1048576:.1f} GB) |")
if start and stop:
    w(f"| load average (1, 5, 15 min) at start / end | {' '.join(start[4:7])} / {' '.join(stop[2:5])} |")
    w(f"| total wall time | {(int(stop[1]) - int(start[1])) / 60:.1f} min |")
w(f"| build directory | `{build}` ({cache.get('CMAKE_BUILD_TYPE', '?')}) |")
if src:
    w(f"| built from | `{src}` at commit {src_commit or '?'}"
      f"{' (with uncommitted changes to tracked files)' if src_dirty else ''} |")
w(f"| `scripts/results.sh` from commit | {own_commit or '?'} |")
w(f"| sections run | {', '.join(sections_run)}{' (--full)' if full == '1' else ''} |")
w(f"| `../shared/data` | {'present' if os.path.isdir(shared) else 'absent: its sections are skipped'} |")

COND = {"clean": "clean", "noise": "2 mm noise", "outliers": "10 % outliers", "both": "2 mm noise + 10 % outliers",
        "out20": "20 % outliers", "out40": "40 % outliers"}


def accuracy(rid):
    """fit_accuracy_bench rows: {(points, condition): dict}, views, per-shape values per row."""
    rows, order, views = {}, [], None
    txt = read(rid + ".out", "") or ""
    last = None
    for line in txt.splitlines():
        m = re.match(r"# (\d+) views", line)
        if m:
            views = int(m.group(1))
        t = line.split()
        if len(t) == 11 and t[0].isdigit():
            key = (t[0], t[1])
            rows[key] = dict(med=float(t[2]), p90=float(t[3]), max=float(t[4]), wall=float(t[5]),
                             cpu=float(t[7]), iters=float(t[8]), fail=int(t[9]), kevals=float(t[10]), shapes=[])
            order.append(key)
            last = key
        elif last and line.startswith("       ") and "=" in line:
            rows[last]["shapes"] = [float(x.split("=")[1]) for x in line.split()]
    return rows, order, views


def over(r, limit=3.0):
    s = r["shapes"]
    return f"{sum(1 for x in s if x > limit)} / {len(s)}" if s else "-"


def triple(r):
    return f"{r['med']:.2f} / {r['p90']:.2f} / {r['max']:.2f}"


def camera_table(prefix, what):
    a, b = prefix + "_v1", prefix + "_v0"
    if a not in ran and b not in ran:
        return
    w(what)
    for rid in (a, b):
        if rid in ran:
            command(rid)
    ra, order, views = accuracy(a)
    rb, order_b, _ = accuracy(b)
    keys = order or order_b
    w(f"{views or '?'} views per condition, 1,000 points. Symmetric Chamfer distance of the full surfaces to the "
      "truth, median / 90th percentile / max [mm]; views over 3 mm (from the per-shape figures, printed to "
      "0.1 mm); median thread CPU time per fit [ms]; failed fits.")
    w("")
    rows = []
    for k in keys:
        x, y = ra.get(k), rb.get(k)
        cells = [COND.get(k[1], k[1])]
        for r in (x, y):
            if r is None:
                cells += ["not run", "", ""]
            else:
                cells += [triple(r) + (f" ({r['fail']} failed)" if r["fail"] else ""), over(r), f"{r['cpu']:.2f}"]
        rows.append(cells)
    table(["condition", "with camera", "over 3 mm", "CPU ms", "no camera", "over 3 mm", "CPU ms"], rows)
    w("")


# ---------------------------------------------------------------- accuracy
if "accuracy" in sections_run or "fitspeed" in sections_run or "heldout" in sections_run:
    section_head("accuracy", "sq-fit accuracy on synthetic partial views")
    w("")
    w("`fit_accuracy_bench` (bench/fit_accuracy_bench.cpp): 24 posed superquadrics per seed (six sizes x box,")
    w("cylinder, ellipsoid, rounded box), each seen once from a random direction 0.3-0.5 m away. `viewpoint=1`")
    w("gives the fit the scene's camera (the chain's default: `sq-fit --viewpoint auto`), `viewpoint=0` does not.")
    w("The defaults were tuned on `seeds=tune`; `seeds=report` was held out from tuning; seeds 2-6 (and 2-21 with `--full`) are further draws of the same generator that nothing")
    w("was tuned on.")
    w("")
    camera_table("acc_report", "### Report seeds (held out from tuning)")
    camera_table("acc_tune", "### Tune seeds (what the defaults were tuned on)")
    camera_table("acc_seeds", "### Seeds 2-6 (five further draws, 120 views)")
    camera_table("heldout", "### Seeds 2-21 (twenty further draws, 480 views; `--full`)")
    if "heldout" in ended:
        w(f"(Seeds 2-21: section wall time {ended['heldout'][0] / 60:.1f} min; load average at its end "
          f"{ended['heldout'][1]}.)")
        w("")
    if "acc_table" in ran:
        w("### Table-top views with the support plane")
        command("acc_table")
        rows, order, views = accuracy("acc_table")
        lows = re.findall(r"lowest point above the table \[mm\]: median ([-\d.]+), 10th percentile ([-\d.]+), "
                          r"min ([-\d.]+)", read("acc_table.out", "") or "")
        w(f"{views or '?'} views: every shape upright on the table z = 0, seen from 60 degrees above; the fit is "
          "given the camera and the table (`plane=1`). Chamfer median / p90 / max [mm], CPU per fit, and the "
          "fitted model's lowest point above the table [mm].")
        w("")
        table(["condition", "Chamfer", "CPU ms", "lowest point: median / 10th pct / min mm"],
              ([COND.get(k[1], k[1]), triple(rows[k]), f"{rows[k]['cpu']:.2f}", " / ".join(lows[i]) if i < len(lows) else "-"]
               for i, k in enumerate(order)))
        w("")
    if "acc_sizes" in ran:
        w("### Other cloud sizes (report seeds, with the camera)")
        command("acc_sizes")
        rows, order, views = accuracy("acc_sizes")
        ref, _, _ = accuracy("acc_report_v1")
        pts = sorted({k[0] for k in order} | ({"1000"} if ref else set()), key=int)
        conds = [c for c in ("clean", "noise", "outliers") if any(k[1] == c for k in order)]
        w("Clouds of more than 1,000 points are subsampled to 1,000 (`--points`); the 1,000 row is the report")
        w("table's. Chamfer median / p90 / max [mm] (CPU ms per fit).")
        w("")
        lines = []
        for p in pts:
            src_rows = ref if p == "1000" else rows
            cells = [f"{int(p):,}"]
            for c in conds:
                r = src_rows.get((p, c))
                cells.append(f"{triple(r)} ({r['cpu']:.1f})" if r else "-")
            lines.append(cells)
        table(["points"] + [COND[c] for c in conds], lines)
        w("")

# ---------------------------------------------------------------- fit speed
if "fitspeed" in sections_run:
    section_head("fitspeed", "sq-fit speed and memory")
    if "fitspeed" in ran:
        command("fitspeed")
        bm = gbench("fitspeed.json")
        w("`fit_bench`: one posed rounded box (6 x 4 x 3 cm semi-axes, 2 mm noise), one thread; CPU and wall time")
        w("per fit [ms], peak heap of one fit [kB] (operator new high-water mark), final solve's iterations.")
        w("")
        rows = []
        for n in (200, 1000, 5000, 50000):
            bs = [bm.get(f"{k}/{n}") for k in ("BM_FitLm", "BM_FitLmViewpoint", "BM_FitCeres", "BM_FitIpopt")]
            cells = [f"{f2(ms(b))} / {f2(ms(b, 'real_time'))}" if b and not b.get("error_occurred") else "-" for b in bs]
            heap = " / ".join(f"{b['peak_heap_kB']:.0f}" if b and "peak_heap_kB" in b else "-" for b in bs)
            its = " / ".join(f"{b['final_iters']:.0f}" if b and "final_iters" in b else "-" for b in bs)
            rows.append([f"{n:,}"] + cells + [heap, its])
        table(["points", "lm (default) CPU / wall ms", "lm + camera CPU / wall ms", "Ceres CPU / wall ms",
               "Ipopt CPU / wall ms", "peak heap kB lm / + camera / Ceres / Ipopt",
               "final iterations lm / + camera / Ceres / Ipopt"], rows)
        r = bm.get("BM_FitLmRobust/1000")
        if r and not r.get("error_occurred"):
            w("")
            w(f"`--robust` (`BM_FitLmRobust/1000`): {f2(ms(r))} ms CPU, {f2(ms(r, 'real_time'))} ms wall, "
              f"peak heap {r.get('peak_heap_kB', 0):.0f} kB. Peak RSS of the whole benchmark process: "
              f"{max(b.get('rss_kB', 0) for b in bm.values()) / 1024:.0f} MB (mostly shared libraries).")
        w("")
    ra, _, _ = accuracy("acc_report_v1")
    rb, _, _ = accuracy("acc_report_v0")
    if ra or rb:
        w("Median thread CPU time per fit on the accuracy bench's report views at 1,000 points (the")
        w("`acc_report` commands of the accuracy section above), with / without the camera [ms]:")
        w("")
        cpu = [(c, ra.get(("1000", c)), rb.get(("1000", c))) for c in ("clean", "noise", "outliers", "both")]
        table(["condition", "with camera", "no camera"],
              ([COND[c], f2(x["cpu"]) if x else "-", f2(y["cpu"]) if y else "-"] for c, x, y in cpu))
        w("")

# ---------------------------------------------------------------- grasp
SWEEP = re.compile(r"^(?P<label>.*?)\s+noise (?P<noise>[\d.]+)(?P<mm> mm)?\s+scenes\s+(?P<n>\d+)\s+ok\s+(?P<ok>[\d.]+) %"
                   r"\s+palm out\s+(?P<palm>[\d.]+)\s+above table\s+(?P<above>[\d.]+)\s+centred\s+(?P<centred>[\d.]+)"
                   r"\s+reachable\s+(?P<reach>[\d.]+)\s+feasible\s+(?P<feasible>[\d.]+)(?:\s+no fit (?P<nofit>\d+))?"
                   r"\s+\|\s+time per hand median\s+(?P<wall>[\d.]+) ms.*?CPU per hand median\s+(?P<cpu>[\d.]+) ms, "
                   r"max\s+(?P<cpumax>[\d.]+) ms")


def sweep_table(rid, noise_unit):
    txt = read(rid + ".out", "") or ""
    rows = []
    for line in txt.splitlines():
        m = SWEEP.match(line)
        if m:
            g = m.groupdict()
            nf = f" ({g['nofit']} not fitted)" if g.get("nofit") and g["nofit"] != "0" else ""
            rows.append([g["label"], g["noise"] + noise_unit, g["n"] + nf, f"**{g['ok']} %**", g["palm"], g["above"],
                         g["centred"], g["reach"], g["feasible"], f"{g['wall']} / {g['cpu']}", g["cpumax"]])
        elif "no shapes" in line:
            rows.append(f"| {line.split('(')[0].strip()} | | 0 | not run: {line.split('(', 1)[1].rstrip(')')} | | | | | | | |")
    table(["row", "noise", "scenes", "ok", "palm out", "above table", "centred", "reachable", "feasible",
           "time per hand median, wall / CPU ms", "CPU max ms"], rows)
    w("")


if "grasp" in sections_run:
    section_head("grasp", "sq-grasp: geometric success and speed")
    w("")
    w("`grasp_bench` (bench/grasp_bench.cpp). Rates are **geometric proxies judged against the TRUE shape**")
    w("(palm outside the solid, the hand's palm-side half above the table, centred within 2 cm of the true")
    w("centroid across the palm, IK within 1 cm / 0.1 rad), not a robot's success rate; \"ok\" = all four, for")
    w("the chosen grasp of both hands. Percentages of scenes.")
    if "grasp_defaults" in ran:
        w("")
        w("### Perturbed true models (fit-like errors of level k: sizes x N(1, 5k %), centre N(0, 3k mm))")
        command("grasp_defaults")
        sweep_table("grasp_defaults", "")
    if "grasp_camera" in ran:
        w("### Models fitted by sq-fit with the camera (the chain's default) to ray-cast views")
        command("grasp_camera")
        w("\"fit viewpoint\": the fit is given the camera, the grasp is not (the chain's default); \"fit+grasp")
        w("viewpoint\": sq-grasp's `--viewpoint` too. Noise in mm.")
        w("")
        sweep_table("grasp_camera", " mm")
    if "grasp_timing" in ran:
        command("grasp_timing")
        bm = gbench("grasp_timing.json")
        w("`BM_GraspPerHand` (right hand, the ten table shapes, 20 iterations):")
        w("")
        per_hand = [(k, bm.get(f"BM_GraspPerHand/{k}")) for k in ("1", "8")]
        table(["starts", "wall ms", "CPU ms", "median candidate `time_ms`"],
              ([k, f2(ms(b, "real_time")), f2(ms(b)), f2(b.get("median_time_ms"))] for k, b in per_hand if b))
        w("")

# ---------------------------------------------------------------- filter
FILTER_ROWS = [("BM_DefaultChainOrganized300k", "synthetic organized 600 x 500 = 300,000 points, table seen from 70 degrees, 3 objects, 1 % flying pixels"),
               ("BM_DefaultChainMugScene", "real PCL mug scene, 640 x 480 organized (`pcl/table_scene_mug_stereo_textured.pcd`)"),
               ("BM_DefaultChainOrganized300kWall", "synthetic 300,000 points, table at 33 degrees, a wall 2.5 m behind filling half the image"),
               ("BM_CroppedChainOrganized300kWall", "the same with the crop z < 1.5 m")]
if "filter" in sections_run:
    section_head("filter", "sq-filter: speed and memory, real scenes")
    have = [n for n, _ in FILTER_ROWS if f"filter_{n}" in ran]
    if have:
        w("")
        w("`filter_bench`, the default chain (crop only where noted), one thread, one process per scene so that")
        w("the peak RSS is that scene's (the whole process: libraries and the scene included):")
        for n in have:
            command(f"filter_{n}")
        rows = []
        for n, label in FILTER_ROWS:
            if n not in have:
                continue
            b = gbench(f"filter_{n}.json").get(n)
            if b is None or b.get("error_occurred"):
                msg = b.get("error_message", "no result") if b else "no result"
                rows.append(f"| {label} (`{n}`) | not measured: {msg} | | | | | |")
                continue
            rows.append([f"{label} (`{n}`)", f"{b.get('points_in', 0):,.0f}", f"{b.get('object_points', 0):,.0f}",
                         f"{b.get('clusters', 0):.0f}", f2(ms(b), 1), f2(ms(b, "real_time"), 1), f"{b.get('peak_rss_MB', 0):.0f}"])
        table(["scene", "points in", "object points", "clusters", "CPU ms", "wall ms", "peak RSS MB"], rows)
        w("")
    for rid, what in (("filter_mug", "PCL mug scene, cropped as in PCL's tutorial"),
                      ("filter_milk", "PCL milk carton scene, every cluster")):
        if rid not in ran:
            continue
        w(f"### {what}")
        command(rid)
        try:
            rep = json.loads(read(rid + ".json", "") or "null")
        except json.JSONDecodeError:
            rep = None
        if not rep:
            w("No report written.")
            w("")
            continue
        steps = {s["name"]: s for s in rep.get("steps", [])}
        first = rep["steps"][0]["points_in"] if rep.get("steps") else 0
        plane = rep.get("plane")
        cl = [c["points"] for c in rep.get("clusters", [])]
        text = f"Finite points in {first:,}; "
        if "crop" in steps and steps["crop"].get("enabled"):
            text += f"after the crop {steps['crop']['points_out']:,}; "
        if plane:
            text += f"plane [{', '.join(f'{x:.5f}' for x in plane)}] with {rep.get('plane_inliers', 0):,} inliers; "
        else:
            text += "no plane; "
        text += (f"{len(cl)} cluster{'s' if len(cl) != 1 else ''} of {', '.join(f'{c:,}' for c in cl)} points; object (chosen cluster) "
                 f"{rep.get('object_points', 0):,} points; {rep.get('total_time_ms', 0):.0f} ms in all.")
        w(text)
        w("")

# ---------------------------------------------------------------- stereo
STEREO_ROWS = [("BM_PairToCloud/0/0", "pair to cloud, 112 disparities, rectified pair"),
               ("BM_PairToCloud/0/1", "pair to cloud, 112 disparities, unrectified (maps made per pair)"),
               ("BM_PairToCloudReusedRectifier", "pair to cloud, unrectified, rectification maps reused"),
               ("BM_PairToCloud/64/0", "pair to cloud, 64 disparities"),
               ("BM_PlainSgbm/112", "plain SGBM alone, 112 disparities (the reference)"),
               ("BM_PlainSgbm/64", "plain SGBM alone, 64 disparities"),
               ("BM_MatchOnly/112/4", "matching alone (padding, filling, smoothing), 112 disparities"),
               ("BM_MatchOnly/112/0", "matching alone, no smoothing"),
               ("BM_CloudFromDisparity", "cloud from disparity alone")]


def midd(rid):
    try:
        return {e["pair"]: e for e in json.loads(read(rid + ".json", "") or "[]")}
    except json.JSONDecodeError:
        return {}


if "stereo" in sections_run:
    section_head("stereo", "stereo-cloud: accuracy, calibration, speed")
    if "stereo_midd" in ran:
        w("")
        w("### Middlebury 2014, quarter size (non-occluded pixels)")
        command("stereo_midd")
        command("stereo_midd_plain")
        command("stereo_midd_nofill")
        d, p, nf = midd("stereo_midd"), midd("stereo_midd_plain"), midd("stereo_midd_nofill")
        w("*reconstructed*: share of pixels with a finite point; *within 2 px*: share whose disparity from the")
        w("point's depth is within 2 px of the truth, holes counting as misses; *median rel. error*: median")
        w("|Z - Z_gt| / Z_gt over the reconstructed pixels. **The defaults were tuned on these four pairs.**")
        w("Plain SGBM = the second command (no padding, filling or smoothing).")
        w("")

        def cell(e):
            return (f"{100 * e['reconstructed_share']:.1f} / {100 * e['within_2px_share']:.1f} % / "
                    f"{100 * e['median_relative_depth_error']:.3f} %") if e else "-"

        table(["pair", "defaults: reconstructed / within 2 px / median rel. error", "plain SGBM", "defaults with `--no-fill`"],
              ([name, cell(d.get(name)), cell(p.get(name)), cell(nf.get(name))] for name in d or p))
        w("")
    if "stereo_calib" in ran:
        w("### Calibration from the OpenCV sample chessboards")
        command("stereo_calib")
        m = re.search(r"calibrated from (\d+) pairs: RMS reprojection error ([\d.]+) px \(left alone ([\d.]+), right "
                      r"alone ([\d.]+)\), baseline ([\d.]+) m", read("stereo_calib.err", "") or "")
        if m:
            w(f"{m.group(1)} pairs: RMS reprojection error {float(m.group(2)):.3f} px (left camera alone "
              f"{float(m.group(3)):.3f}, right alone {float(m.group(4)):.3f}), baseline {float(m.group(5)):.4f} m.")
        else:
            w("No calibration line in the output.")
        w("")
    if "stereo_bench" in ran:
        w("### Speed and memory (synthetic 640 x 480 pair)")
        command("stereo_bench")
        bm = gbench("stereo_bench.json")
        w("Wall time per call, CPU time of all the process's threads (OpenCV runs SGBM in parallel), and the")
        w("process's peak RSS after the run (most of it shared libraries).")
        w("")
        rows = []
        for n, label in STEREO_ROWS:
            b = bm.get(n)
            if b is None:
                continue
            rss = f"{b['peak_rss_MB']:.0f}" if "peak_rss_MB" in b else "-"
            cpu = f"{b['cpu_ms_all_threads']:.1f}" if "cpu_ms_all_threads" in b else "-"
            rows.append([f"{label} (`{n}`)", f2(ms(b, "real_time"), 1), cpu, rss])
        table(["benchmark", "wall ms", "CPU ms, all threads", "peak RSS MB"], rows)
        w("")

# ---------------------------------------------------------------- eval
def batch_lines(rid):
    rows = []
    for line in (read(rid + ".jsonl", "") or "").splitlines():
        line = line.strip()
        if line:
            try:
                rows.append(json.loads(line))
            except json.JSONDecodeError:
                pass
    return rows


FOUR = ("palm_outside", "table_clearance", "centred", "reachable")


def chosen(line):
    g = line.get("grasp") or {}
    b = g.get("best")
    c = g.get("candidates") or []
    return c[b] if isinstance(b, int) and 0 <= b < len(c) else None


def batch_summary(rows):
    ch = [1e3 * r["fit"]["chamfer_m"] for r in rows if (r.get("fit") or {}).get("chamfer_m") is not None]
    passed = sum(1 for r in rows if (r.get("grasp") or {}).get("passed"))
    four = 0
    fails = {}
    for r in rows:
        c = chosen(r)
        if c is None:
            fails["no grasp"] = fails.get("no grasp", 0) + 1
            continue
        checks = c.get("checks", {})
        if all(checks.get(k, {}).get("passed", False) for k in FOUR):
            four += 1
        for k, v in checks.items():
            if not v.get("passed"):
                fails[k] = fails.get(k, 0) + 1
    times = [c.get("time_ms") for r in rows for c in ((r.get("grasp") or {}).get("candidates") or [])
             if c.get("time_ms") is not None]
    return ch, passed, four, fails, times


if "eval" in sections_run:
    section_head("eval", "sq-eval: batch evaluation against known truth")
    if "eval_random" in ran:
        w("")
        w("### 1,000 random scenes end to end (scene, fit, both hands' grasps, scores)")
        command("eval_random")
        rows = batch_lines("eval_random")
        t = (read("eval_random.time", "") or "").split()
        ch, passed, four, fails, times = batch_summary(rows)
        n = len(rows)
        cpu = {k: statistics.mean(r["cpu_ms"][k] for r in rows if k in r.get("cpu_ms", {}))
               for k in ("scene_cpu_ms", "fit_cpu_ms", "grasp_cpu_ms", "score_cpu_ms") if rows}
        solvers = sorted({r.get("solver", "?") for r in rows}) or ["?"]
        w(f"Random superquadrics, 1 mm noise, the fit given the scene's camera and the true table, "
          f"{', '.join(solvers)}. {n} scene lines.")
        w("")
        w("| figure | value |")
        w("|---|---|")
        if len(t) >= 4:
            w(f"| wall / CPU (user + sys) / peak RSS | {float(t[0]):.1f} s / {float(t[1]) + float(t[2]):.1f} s / "
              f"{int(t[3]) / 1024:.1f} MB |")
        if cpu:
            w("| mean CPU per scene: scene / fit / grasp (both hands) / score | " +
              " / ".join(f"{cpu[k]:.1f}" for k in ("scene_cpu_ms", "fit_cpu_ms", "grasp_cpu_ms", "score_cpu_ms")) + " ms |")
        if ch:
            w(f"| Chamfer median / p90 | {quantile(ch, 0.5):.2f} / {quantile(ch, 0.9):.2f} mm |")
        if n:
            w(f"| chosen grasp passes the four checks (palm outside, table, centred, reachable) | {100 * four / n:.1f} % |")
            w(f"| chosen grasp passes every check (also width within the 9 cm aperture, feasible) | {100 * passed / n:.1f} % |")
            w("| failed checks of the chosen grasps | " + ", ".join(f"{k} {v}" for k, v in sorted(fails.items())) + " |")
        if times:
            w(f"| median grasp `time_ms` per hand (all candidates) | {statistics.median(times):.1f} ms |")
        m = re.search(r"peak RSS ([\d.]+) MB \(parent\), ([\d.]+) MB \(largest worker\)", read("eval_random.err", "") or "")
        if m:
            w(f"| peak RSS as sq-eval reports it: parent / largest worker | {m.group(1)} / {m.group(2)} MB |")
        w("")
    if "eval_paper" in ran:
        w("### The paper's six objects, the table in the cloud, both solvers")
        command("eval_paper")
        rows = batch_lines("eval_paper")
        w("sq-filter's chain on each scene, the fit (with the camera) and both hands' grasps above the estimated")
        w("table, 2 mm noise. The six objects are plausible household objects as superquadrics, **not the paper's")
        w("Table I sizes** (not in our notes). Median CPU per scene [ms] (grasp: both hands), grasps passing every")
        w("check, Chamfer median / p90 [mm]; Ceres / Ipopt.")
        w("")
        objs, lines = [], []
        for r in rows:
            if r.get("object") not in objs:
                objs.append(r.get("object"))
        for o in objs + ["all"]:
            cells = {}
            for s in ("ceres", "ipopt"):
                sel = [r for r in rows if r.get("solver") == s and (o == "all" or r.get("object") == o)]
                ch, passed, _, _, _ = batch_summary(sel)
                fit = [r["cpu_ms"]["fit_cpu_ms"] for r in sel if "fit_cpu_ms" in r.get("cpu_ms", {})]
                gr = [r["cpu_ms"]["grasp_cpu_ms"] for r in sel if "grasp_cpu_ms" in r.get("cpu_ms", {})]
                cells[s] = (len(sel), quantile(fit, 0.5), quantile(gr, 0.5),
                            100 * passed / len(sel) if sel else float("nan"), quantile(ch, 0.5), quantile(ch, 0.9))
            c, i = cells["ceres"], cells["ipopt"]
            lines.append([o, f"{c[0]} / {i[0]}", f"{f2(c[1], 1)} / {f2(i[1], 1)}", f"{f2(c[2], 1)} / {f2(i[2], 1)}",
                          f"{f2(c[3], 0)} / {f2(i[3], 0)} %", f"{f2(c[4])} / {f2(c[5])} ; {f2(i[4])} / {f2(i[5])}"])
        table(["object", "scenes", "fit CPU ms", "grasp CPU ms", "pass", "Chamfer median / p90 mm"], lines)
        w("")
    if "eval_bench" in ran:
        w("### Step costs")
        command("eval_bench")
        bm = gbench("eval_bench.json")
        labels = [("BM_SceneSuperquadric", "a bottle scene: ray casting 320 x 240 pixels"),
                  ("BM_ScoreFit/20000", "fit score, `score` defaults (20,000 reference points)"),
                  ("BM_ScoreFit/100000", "fit score, 100,000 reference points"),
                  ("BM_ScoreHand", "one hand's grasp score")]
        table(["step", "CPU ms", "wall ms"],
              ([f"{label} (`{n}`)", f2(ms(bm[n])), f2(ms(bm[n], "real_time"))] for n, label in labels if bm.get(n)))
        w("")

# ---------------------------------------------------------------- real clouds
if "startup" in sections_run:
    section_head("startup", "Per-process cost: start-up and whole calls")
    if "startup" in ran:
        command("startup")
        try:
            st = json.loads(read("startup.json", "") or "null")
        except json.JSONDecodeError:
            st = None
        if st:
            w("A process per call, as shells and Makefiles run the tools; medians of 21 calls after one")
            w("warm-up. CPU = user + system time of the process (what the machine's other load changes")
            w("least); `work` = the `time_ms` the tool reports for its own work (sq-grasp: both hands), `beyond` =")
            w("wall - work: loading, reading and writing.")
            w("")
            rows = [f"| `{name} --version` | {m['wall_ms']:.1f} | {m['cpu_ms']:.1f} | | |" for name, m in st["version"].items()]
            for name, m in st["calls"].items():
                extra = f"{m['reported_ms']:.1f} | {m['overhead_ms']:.1f}" if "reported_ms" in m else " | "
                rows.append([f"`{name}` (1,000 points)", f"{m['wall_ms']:.1f}", f"{m['cpu_ms']:.1f}", extra])
            table(["call", "wall ms", "CPU ms", "work ms", "beyond ms"], rows)
            w("")

if "sim" in sections_run:
    section_head("sim", "Physics judge: CPU per simulated trial; the chain's grasps lifted")
    if "sim_bench" in ran:
        command("sim_bench")
        w("`sq-eval simulate`'s trial (pregrasp, approach, close, lift 10 cm, hold 2 s) in MuJoCo; CPU time per")
        w("trial (median of three repetitions of 5 trials) and the verdict of the last trial.")
        w("")
        table(["case", "CPU ms per trial", "success", "lift mm", "slip mm", "steps"],
              ([f"`{name}`", f2(ms(b), 0), "yes" if b.get("success", 0) >= 0.5 else "no", f"{b.get('lift_mm', 0):.1f}",
                f"{b.get('slip_mm', 0):.1f}", f"{b.get('steps', 0):.0f}"] for name, b in gbench("sim_bench.json").items()))
        w("")
    if "simchain" in ran:
        command("simchain")
        w("Each scene through the chain (sq-eval scene with 2 mm noise and the table, sq-filter, sq-fit --solver")
        w("ceres, sq-grasp --hand both), its chosen grasp simulated on the true object (`sq-eval simulate`, masses")
        w("and friction as docs/sq-eval.md states them); `LOGS/simchain/sim.md` (sq-eval aggregate) and")
        w("`sim_failures.md` (scripts/sim_diagnose.py).")
        text = read("simchain/sim.md", "") or ""
        keep = False
        for line in text.splitlines():
            if line.startswith("## Simulated"):
                keep = True
                continue
            if keep:
                w(line.replace("### ", "#### "))
        w("")
        w("#### Every failed trial and its cause")
        w("")
        for line in (read("simchain/sim_failures.md", "") or "").splitlines():
            w(line)
        w("")

if "real" in sections_run:
    section_head("real", "sq-fit on real clouds (../shared/data)")
    ids = sorted(r for r in ran if r.startswith("real_"))
    if ids:
        w("")
        w("The commands, one per row:")
        w("")
        for rid in ids:
            w("    " + (read(rid + ".cmd", "") or "").strip())
        w("")
        w("No truth: the semi-axes, exponents, share of points within 3 loss scales, RMS radial distance, sparse")
        w("points dropped, iterations and the fit's own `time_ms` (wall; load average in the header).")
        w("")
        rows = []
        for rid in ids:
            f = (read(rid + ".file", "?") or "?").strip()
            try:
                doc = json.loads(read(rid + ".json", "") or "null")
            except json.JSONDecodeError:
                doc = None
            cmd = read(rid + ".cmd", "") or ""
            solver = next((s for s in ("ipopt", "ceres") if "--solver " + s in cmd), "lm")
            if not doc or "superquadric" not in doc:
                rows.append(f"| `{f}` | {solver} | failed: exit {read(rid + '.rc', '?').strip()} | | | | | | |")
                continue
            q, fit = doc["superquadric"], doc.get("fit", {})
            rows.append([f"`{f}`", solver, " x ".join(f"{1e3 * x:.1f}" for x in q["size"]),
                         f"{q['epsilon'][0]:.2f} / {q['epsilon'][1]:.2f}", f"{fit.get('inlier_share', 0):.2f}",
                         f"{1e3 * fit.get('rms_distance_m', 0):.1f}", f"{fit.get('sparse_dropped', 0)}",
                         f"{fit.get('iterations', 0)}", f"{fit.get('time_ms', 0):.0f}"])
        table(["file", "solver", "semi-axes mm", "e1 / e2", "inliers", "RMS mm", "sparse dropped", "iterations", "time ms"],
              rows)
        w("")

    checks = [l[1][: -len("_check")] for l in manifest if l[0] == "run" and l[1].startswith("realchk_") and
              l[1].endswith("_check")]
    if checks:
        w("Every real cloud through the chain with default flags (the object-only clouds without a table; the")
        w("mug scene's mug and the milk scene's three objects above the table sq-filter found, the milk scene's")
        w("objects picked by their pixel boxes as in `tests/real_fit_test.cpp`), judged against the cloud the fit")
        w("was fitted to by `sq-eval check` (docs/sq-eval.md). The commands:")
        w("")
        shown = set()
        for cid in checks:
            for step in (cid[:10] + "_filter", cid + "_fit", cid + "_check"):
                if step in ran and step not in shown:
                    shown.add(step)
                    w("    " + (read(step + ".cmd", "") or "").strip())
        w("")
        w("Points in: the file's finite points; kept: the points sq-filter writes (the object, voxel-downsampled:")
        w("what the fit and the check see). Within 5 mm: share of the kept points within 5 mm of the model's surface, true Euclidean")
        w("distance (radial distance, the fit's cost, in brackets). Ratios: model / visible extent on the two")
        w("best-seen axes. Lowest point: the model's lowest point above the table, when there is one. The rule")
        w("for `plausible`: at least 70 % within 5 mm, both ratios 0.85-1.3, the lowest point within 5 mm.")
        w("")
        w("| cloud | points in | kept | within 5 mm % | ratios | lowest point mm | verdict |")
        w("|---|---|---|---|---|---|---|")
        plausible = 0
        for cid in checks:
            name = (read(cid + ".file", "?") or "?").strip()
            try:
                doc = json.loads(read(cid + "_check.json", "") or "null")
                rep = json.loads(read(cid[:10] + "_report.json", "") or "null")
            except json.JSONDecodeError:
                doc, rep = None, None
            points_in = rep["steps"][0]["points_in"] if rep and rep.get("steps") else None
            if not doc or "check" not in doc:
                rc = (read(cid + "_fit.rc", "?") or "?").strip() + " / " + (read(cid + "_check.rc", "?") or "?").strip()
                w(f"| `{name}` | {points_in or '-'} | | | | | failed: exit (fit / check) {rc} |")
                continue
            c = doc["check"]
            plausible += bool(c["plausible"])
            low = c.get("lowest_point_height_m")
            ratios = " / ".join(f2(r) for r in c["best_seen_extent_ratio"])
            verdict = "plausible" if c["plausible"] else "not plausible: " + "; ".join(c["failed"]).replace("|", "\\|")
            w(f"| `{name}` | {points_in or '-'} | {c['points']} | {100 * c['near_share']:.1f} ({100 * c['near_share_radial']:.1f}) | "
              f"{ratios} | {'-' if low is None else f'{1e3 * low:+.1f}'} | {verdict} |")
        w("")
        w(f"Plausible: {plausible} of {len(checks)} real objects.")
        w("")

# ---------------------------------------------------------------- full-only sections
if "bigcloud" in sections_run:
    section_head("bigcloud", "The 10-million-point case (`--full`)")
    if "bigcloud" in ran:
        command("bigcloud")
        txt = read("bigcloud.out", "") or ""
        for line in txt.splitlines():
            if line.startswith("big_cloud:"):
                w("- " + line[len("big_cloud:"):].strip())
        w("")
        runs = [re.match(r"^(.*?)\s+exit (\d+)\s+peak\s+(\d+) MB\s+cpu\s+([\d.]+) s", line) for line in txt.splitlines()]
        table(["run", "exit", "peak memory (max RSS)", "CPU (user + sys)"],
              ([m.group(1), m.group(2), f"{m.group(3)} MB", f"{m.group(4)} s"] for m in runs if m))
        w("")

if "makeeval" in sections_run:
    section_head("makeeval", "The paper's experiment through the per-step tools (`--full`)")
    if "makeeval" in ran:
        command("makeeval")
        rows = list(csv.DictReader(open(os.path.join(logs, "makeeval.csv")))) if os.path.exists(
            os.path.join(logs, "makeeval.csv")) else []
        w("scene -> sq-filter -> sq-fit (both solvers, the estimated table) -> sq-grasp (both hands) -> sq-eval")
        w("score, one process per step; `OUT/results.csv`. Fit `time_ms` median (the fit's own wall time), grasps")
        w("passing every check, Chamfer median [mm]; Ceres / Ipopt.")
        w("")
        objs, lines = [], []
        for r in rows:
            if r["object"] not in objs:
                objs.append(r["object"])
        for o in objs + ["all"]:
            cells = {}
            for s in ("ceres", "ipopt"):
                sel = [r for r in rows if r["solver"] == s and (o == "all" or r["object"] == o)]
                num = lambda k: [float(r[k]) for r in sel if r.get(k) not in (None, "", "nan")]
                cells[s] = (len(sel), quantile(num("fit_time_ms"), 0.5),
                            100 * sum(1 for r in sel if r.get("grasp_passed") == "1") / len(sel) if sel else float("nan"),
                            quantile(num("chamfer_mm"), 0.5))
            c, i = cells["ceres"], cells["ipopt"]
            lines.append([o, f"{c[0]} / {i[0]}", f"{f2(c[1], 0)} / {f2(i[1], 0)}", f"{f2(c[2], 0)} / {f2(i[2], 0)} %",
                          f"{f2(c[3])} / {f2(i[3])}"])
        table(["object", "scores", "fit time ms", "pass", "Chamfer median mm"], lines)
        w("")

if "generators" in sections_run:
    section_head("generators", "sq-fit on held-out generators (`--full`)")
    tuning_gen, tuning_cond = ("random", "table", "slab", "plate", "endon", "tower", "squat", "star"), ("clean", "noise1", "noise2", "bbox10", "shell10", "sphere20")
    if "generators_v1" in ran or "generators_v0" in ran:
        for rid in ("generators_v1", "generators_v0"):
            if rid in ran:
                command(rid)
        w("Scene generators split into a tuning set (random, table, slab, plate, endon, tower, squat, star; clean, noise1, noise2, bbox10, shell10, sphere20),")
        w("on which the defaults were chosen, and a held-out set nobody tuned on (flat, thin, pinched, grazing,")
        w("topdown, projected, ycb; noise3, depthnoise, bbox20, bbox40, clusters10); the generators are listed in")
        w("`bench/fit_generators_bench.cpp`. All but projected and ycb draw the points uniformly by area over the")
        w("camera-facing surface; projected (random superquadrics) and ycb (the YCB meshes, scored against the")
        w("mesh, whose Chamfer has a floor: a mesh is not a superquadric) draw them per pixel of an exact ray cast,")
        w("as a depth sensor does. 1,000 points, default flags, the table not given. Median / p90 / max")
        w("full-surface Chamfer [mm] with the camera given and without it (estimated from the points); work: the")
        w("median thousands of point evaluations per fit without the camera (load-independent; fit time is work")
        w("times the cost per evaluation, see the speed section); wrong view: the share of views whose estimated")
        w("direction is more than 45 degrees off, with their median Chamfer.")
        w("")
        rows = {}
        for cam in ("1", "0"):
            header = None
            for line in (read(f"generators_v{cam}.out", "") or "").splitlines():
                f = line.split()
                if line.startswith("gen "):
                    header = f
                elif header and len(f) == len(header) and not line.startswith("#"):
                    rows.setdefault((f[0], f[1]), {})[cam] = dict(zip(header, f))
        w("| generator | condition | set | camera given: med / p90 / max mm | not given: med / p90 / max mm | work (k evaluations) | wrong view |")
        w("|---|---|---|---|---|---|---|")
        for (g, c), v in rows.items():
            tag = "tuning" if g in tuning_gen and c in tuning_cond else "held-out"
            cell = lambda f: f"{f['med_mm']} / {f['p90_mm']} / {f['max_mm']}" if f else "-"
            no = v.get("0")
            wrong = f"{no['wrong_view']} ({no['wrong_mm']} mm)" if no else "-"
            work = no.get("med_kev", "-") if no else "-"
            w(f"| {g} | {c} | {tag} | {cell(v.get('1'))} | {cell(no)} | {work} | {wrong} |")
        w("")
    if "generators_robust" in ran:
        w("### `--robust` with 20 and 40 % outliers in the bounding box")
        w("")
        command("generators_robust")
        w("Every generator, camera not given, the outlier mixture on (FitOptions::robust). Median / p90 / max")
        w("full-surface Chamfer [mm], median fit time [ms] and work (thousands of point evaluations) per fit.")
        w("")
        w("| generator | condition | set | med / p90 / max mm | fit ms | work (k evaluations) |")
        w("|---|---|---|---|---|---|")
        header = None
        for line in (read("generators_robust.out", "") or "").splitlines():
            f = line.split()
            if line.startswith("gen "):
                header = f
            elif header and len(f) == len(header) and not line.startswith("#"):
                r = dict(zip(header, f))
                tag = "tuning" if r["gen"] in tuning_gen and r["condition"] in tuning_cond else "held-out"
                w(f"| {r['gen']} | {r['condition']} | {tag} | {r['med_mm']} / {r['p90_mm']} / {r['max_mm']} | {r['med_ms']} | {r['med_kev']} |")
        w("")

DEFAULT = ["startup", "fitspeed", "accuracy", "grasp", "filter", "stereo", "eval", "sim", "real"]
missing = [x for x in DEFAULT if x not in sections_run]
if missing or full != "1":
    w("")
    w("## Not run here")
    if missing:
        w("")
        w(f"Sections left out of this run (`--sections`): {', '.join(missing)}.")
    if full != "1":
        w("")
        w("The heavy sections run with `--full`: `fit_accuracy_bench` on seeds 2-21 (480 views), `scripts/big_cloud.sh`")
        w("(10^7 points) and the paper's experiment through the per-step tools (`make -C scripts eval`).")
    w("")

print("\n".join(out).replace(logs + "/", "LOGS/").replace(build + "/", "BUILD/").replace(shared, "../shared/data")
      .replace(root + "/", ""))
PY
mv "$out.tmp" "$out"
echo "results.sh: wrote $out in $(( ($(date +%s) - start) / 60 )) min" >&2
