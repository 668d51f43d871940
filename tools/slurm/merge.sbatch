#!/usr/bin/env bash
# The merge after every shard of a tools/slurm/submit.sh run succeeded (afterok dependency):
# `skinaid experiment merge` of $SKINAID_RUN/shard-*/ into $SKINAID_RUN/merged/ (trials.csv,
# summary.json, summary.md, logs/ and, when SKINAID_PLOTS=1, the plots).
#SBATCH --job-name=skinaid-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%x-%j.out
set -euo pipefail
plots=--no-plots
[ "${SKINAID_PLOTS:-0}" = 1 ] && plots=
# shellcheck disable=SC2086
exec "$SKINAID" experiment merge "$SKINAID_RUN"/shard-* --out "$SKINAID_RUN/merged" $plots
