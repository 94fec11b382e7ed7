#!/usr/bin/env bash
# Slurm job array for the batch evaluation: one shard of the scenes per array task. OUT must be on
# a filesystem every node sees. Submit, then aggregate once all tasks are done:
#   jid=$(sbatch --parsable --array=0-99 scripts/slurm_eval.sbatch OUT=/shared/eval TRIALS=100)
#   sbatch --dependency=afterok:$jid --wrap "make -C scripts report OUT=/shared/eval TRIALS=100"
#SBATCH --job-name=sq-eval
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
set -euo pipefail
cd "${SLURM_SUBMIT_DIR:-.}"
make --no-print-directory -C scripts scores SHARD="$SLURM_ARRAY_TASK_ID" NSHARDS="$SLURM_ARRAY_TASK_COUNT" "$@"
