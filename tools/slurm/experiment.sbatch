#!/usr/bin/env bash
# One shard of a sharded `skinaid experiment` run, as a Slurm job-array task: array task K of
# 1..N runs `skinaid experiment --shard K/N` into $SKINAID_RUN/shard-K/. Submitted by
# tools/slurm/submit.sh, which sets the environment below (sbatch --export):
#   SKINAID         the skinaid binary (a path every node can read)
#   SKINAID_CONFIG  the experiment configuration
#   SKINAID_RUN     the run directory (shared file system)
#   SKINAID_ARGS    further `skinaid experiment` options (e.g. --operators 20 --seed 3)
#SBATCH --job-name=skinaid-shard
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%x-%A_%a.out
set -euo pipefail
k=${SLURM_ARRAY_TASK_ID:?not an array task}
n=${SLURM_ARRAY_TASK_MAX:?not an array task}
# shellcheck disable=SC2086 # SKINAID_ARGS is a list of options
exec "$SKINAID" experiment --config "$SKINAID_CONFIG" --shard "$k/$n" \
  --out "$SKINAID_RUN/shard-$k" --jobs "${SLURM_CPUS_PER_TASK:-1}" --quiet --no-plots \
  ${SKINAID_ARGS:-}
