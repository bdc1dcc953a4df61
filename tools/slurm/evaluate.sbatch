#!/usr/bin/env bash
# A Slurm array job: one array task per shard of a reconf-sim evaluation
# (docs/results.md, "On a cluster"). An example, not run by the tests.
#
# From the repository root on the cluster's shared file system, after
# tools/build release on a node like the compute nodes:
#
#   mkdir -p build/results/slurm
#   job=$(sbatch --parsable --array=1-20 tools/slurm/evaluate.sbatch 2000)
#   sbatch --dependency=afterok:$job --wrap \
#     "tools/merge_eval build/results/eval.csv build/results/slurm/eval.shard*.csv"
#
# Argument: the number of runs (default 2000); further arguments go to every
# reconf-sim (e.g. --scenario FILE --iterations 1000). The array's size is
# the shard count M and each task K runs --shard K/M, so the array must be
# 1-M with no gaps or steps: merge_eval refuses a shard missing or twice.
#SBATCH --job-name=reconf-eval
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=02:00:00
#SBATCH --output=build/results/slurm/%x-%A_%a.out
set -euo pipefail
runs=${1:-2000}
shift || true
k=${SLURM_ARRAY_TASK_ID:?run this with sbatch --array=1-M}
m=${SLURM_ARRAY_TASK_COUNT:?run this with sbatch --array=1-M}
[ "${SLURM_ARRAY_TASK_MIN:-1}" = 1 ] && [ "${SLURM_ARRAY_TASK_MAX:-$m}" = "$m" ] \
  || { echo "evaluate.sbatch: the array must be 1-$m" >&2; exit 2; }
out=build/results/slurm/eval.shard$k.csv
# write to a temporary name first: a task killed half-way leaves no shard
# that merge_eval could take for a whole one
# (--deadline-ms 0, a flag after it wins: the rows must not depend on the node)
build/apps/reconf-sim --runs "$runs" --shard "$k/$m" --policy standard,greedy,mctsup \
  --seed 1 --deadline-ms 0 --csv "$out.part" "$@" >/dev/null
mv "$out.part" "$out"
