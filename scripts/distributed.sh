#!/usr/bin/env bash
# Runs the batch evaluation split into shards over workers, with GNU parallel, then aggregates.
# Scenes are independent, so no tool changes; the outputs land in OUT, which must be one shared
# directory (NFS or the like) when the workers are other machines (same build at the same path).
#
# Makefile shards: each shard is `make -C scripts scores SHARD=k NSHARDS=N` (every N-th scene, from
# k), then `make -C scripts report`.
#   scripts/distributed.sh NSHARDS [parallel options...] [-- make variables...]
#   scripts/distributed.sh 4 -j2                                  # local workers, 2 at a time
#   scripts/distributed.sh 64 --sshlogin 8/host1,8/host2 --workdir "$PWD" -- OUT=/nfs/eval TRIALS=100
#
# In-process shards (sq-eval batch, no process per step: the fast path for thousands of scenes):
# shard k is `sq-eval batch --first k*S --count S`, the shards are joined in order into
# OUT/batch.jsonl (the same bytes as one run, apart from the times) and aggregated into OUT/report.md.
#   scripts/distributed.sh --batch SCENES NSHARDS [parallel options...] [-- batch options...]
#   scripts/distributed.sh --batch 1000 4 -j2 -- --objects random --robot robot/icub.yaml
#   OUT=/nfs/b scripts/distributed.sh --batch 100000 200 --sshlogin 16/host1,16/host2 -- --robot robot/icub.yaml
# (OUT defaults to build/eval-batch; BUILD to build.)
#
# Slurm instead: scripts/slurm_eval.sbatch (a job array, one shard per task), then `make report`.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
command -v parallel >/dev/null || { echo "distributed.sh: GNU parallel is not installed (apt-get install parallel)" >&2; exit 2; }
mode=make
if [ "${1:-}" = "--batch" ]; then
  mode=batch
  shift
  scenes=${1:?usage: distributed.sh --batch SCENES NSHARDS [parallel options] [-- batch options]}
  shift
fi
nshards=${1:?usage: distributed.sh NSHARDS [parallel options] [-- make variables]}
shift
popts=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do popts+=("$1"); shift; done
[ "${1:-}" = "--" ] && shift
rest=("$@")

if [ "$mode" = make ]; then
  seq 0 $((nshards - 1)) | parallel -q --halt now,fail=1 --line-buffer --tagstring 'shard {}' "${popts[@]}" \
    make --no-print-directory -C "$here" scores SHARD={} NSHARDS="$nshards" "${rest[@]}"
  make --no-print-directory -C "$here" report "${rest[@]}"
  exit 0
fi

build=${BUILD:-$here/../build}
build=$(cd "$build" && pwd)
out=${OUT:-$build/eval-batch}
mkdir -p "$out/shards"
out=$(cd "$out" && pwd)
size=$(( (scenes + nshards - 1) / nshards ))
# Shard k covers scenes [k*size, min(scenes, (k+1)*size)); its file is shards/NNNNN.jsonl.
for k in $(seq 0 $((nshards - 1))); do
  first=$((k * size)); count=$(( scenes - first < size ? scenes - first : size ))
  [ "$count" -gt 0 ] && printf '%d %d %05d\n' "$first" "$count" "$k"
done | parallel -q --colsep ' ' --halt now,fail=1 --line-buffer --tagstring 'shard {3}' "${popts[@]}" \
  "$build/tools/sq-eval" batch --first {1} --count {2} "${rest[@]}" -o "$out/shards/{3}.jsonl"
cat "$out"/shards/*.jsonl > "$out/batch.jsonl.part" && mv "$out/batch.jsonl.part" "$out/batch.jsonl"
"$build/tools/sq-eval" aggregate -q --csv "$out/results.csv" -o "$out/report.md" "$out/batch.jsonl"
echo "distributed.sh: $(wc -l < "$out/batch.jsonl") lines in $out/batch.jsonl, report $out/report.md" >&2
