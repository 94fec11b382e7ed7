#!/usr/bin/env bash
# Slurm job array for the batch evaluation: one shard of the scenes per array task. OUT must be on
# a filesystem every node sees. Submit, then aggregate once all tasks are done.
# Makefile shards (every N-th scene per task):
#   jid=$(sbatch --parsable --array=0-99 scripts/slurm_eval.sbatch OUT=/shared/eval TRIALS=100)
#   sbatch --dependency=afterok:$jid --wrap "make -C scripts report OUT=/shared/eval TRIALS=100"
# In-process shards (sq-eval batch, S scenes per task: task k runs scenes k*S .. k*S + S - 1):
#   jid=$(OUT=/shared/b sbatch --parsable --export=ALL --array=0-99 scripts/slurm_eval.sbatch --batch 1000 --robot robot/icub.yaml)
#   sbatch --dependency=afterok:$jid --wrap "cat /shared/b/shards/*.jsonl > /shared/b/batch.jsonl && \
#     build/tools/sq-eval aggregate --csv /shared/b/results.csv -o /shared/b/report.md /shared/b/batch.jsonl"
#SBATCH --job-name=sq-eval
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
set -euo pipefail
cd "${SLURM_SUBMIT_DIR:-.}"
if [ "${1:-}" = "--batch" ]; then
  per=${2:?usage: slurm_eval.sbatch --batch SCENES_PER_TASK [sq-eval batch options]}
  shift 2
  out=${OUT:-build/eval-batch}
  mkdir -p "$out/shards"
  exec build/tools/sq-eval batch --first $((SLURM_ARRAY_TASK_ID * per)) --count "$per" "$@" \
    -o "$out/shards/$(printf %05d "$SLURM_ARRAY_TASK_ID").jsonl"
fi
make --no-print-directory -C scripts scores SHARD="$SLURM_ARRAY_TASK_ID" NSHARDS="$SLURM_ARRAY_TASK_COUNT" "$@"
