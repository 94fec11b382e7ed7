#!/usr/bin/env bash
# Runs the batch evaluation split into shards over workers, with GNU parallel, then aggregates.
# Each shard is `make -C scripts scores SHARD=k NSHARDS=N` (every N-th scene, from k): scenes are
# independent, so no tool changes; the outputs land in OUT, which must be one shared directory
# (NFS or the like) when the workers are other machines.
#
#   scripts/distributed.sh NSHARDS [parallel options...] [-- make variables...]
#   scripts/distributed.sh 4 -j2                                  # local workers, 2 at a time
#   scripts/distributed.sh 64 --sshlogin 8/host1,8/host2 --workdir "$PWD" -- OUT=/nfs/eval TRIALS=100
#
# Slurm instead: scripts/slurm_eval.sbatch (a job array, one shard per task), then `make report`.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
nshards=${1:?usage: distributed.sh NSHARDS [parallel options] [-- make variables]}
shift
popts=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do popts+=("$1"); shift; done
[ "${1:-}" = "--" ] && shift
makevars=("$@")
command -v parallel >/dev/null || { echo "distributed.sh: GNU parallel is not installed (apt-get install parallel)" >&2; exit 2; }
seq 0 $((nshards - 1)) | parallel -q --halt now,fail=1 --line-buffer --tagstring 'shard {}' "${popts[@]}" \
  make --no-print-directory -C "$here" scores SHARD={} NSHARDS="$nshards" "${makevars[@]}"
make --no-print-directory -C "$here" report "${makevars[@]}"
