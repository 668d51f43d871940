#!/usr/bin/env bash
# Submit a sharded `skinaid experiment` run to Slurm: a job array of N shards (each
# `skinaid experiment --shard K/N`) and a merge job that starts when all of them succeeded.
#
#   tools/slurm/submit.sh --config calib/experiments/exp1.yaml --shards 9 --run /shared/run1 \
#       [--partition P] [--time 01:00:00] [--plots] [--wait] [-- <skinaid experiment options>]
#
# The run directory (and the skinaid binary, SKINAID=..., default build/skinaid) must be on a
# file system every node sees. Prints the two job ids; --wait blocks until the merge job ends
# and exits with its status. The result is in RUN/merged/, the same files as one unsharded run
# (`skinaid experiment merge` checks that the shards are complete and of the same inputs).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
config="" shards="" run="" partition="" time_limit="" plots=0 wait=0
while [ $# -gt 0 ]; do
  case "$1" in
    --config) config=$2; shift 2 ;;
    --shards) shards=$2; shift 2 ;;
    --run) run=$2; shift 2 ;;
    --partition) partition=$2; shift 2 ;;
    --time) time_limit=$2; shift 2 ;;
    --plots) plots=1; shift ;;
    --wait) wait=1; shift ;;
    --) shift; break ;;
    *) echo "$0: unknown option '$1' (see the comment at the top)" >&2; exit 2 ;;
  esac
done
if [ -z "$config" ] || [ -z "$shards" ] || [ -z "$run" ]; then
  echo "usage: $0 --config FILE --shards N --run DIR [--partition P] [--time T] [--plots] [--wait] [-- options]" >&2
  exit 2
fi
if ! [[ "$shards" =~ ^[1-9][0-9]*$ ]]; then
  echo "$0: --shards expects a positive integer, got '$shards'" >&2
  exit 2
fi
[ -f "$config" ] || { echo "$0: $config: no such configuration" >&2; exit 2; }
skinaid=${SKINAID:-$root/build/skinaid}
[ -x "$skinaid" ] || { echo "$0: $skinaid is not executable (build it, or set SKINAID)" >&2; exit 2; }
command -v sbatch >/dev/null || { echo "$0: sbatch not found (is this a Slurm login node?)" >&2; exit 2; }
mkdir -p "$run"
run=$(cd "$run" && pwd)
config=$(cd "$(dirname "$config")" && pwd)/$(basename "$config")
opts=()
[ -n "$partition" ] && opts+=(--partition "$partition")
[ -n "$time_limit" ] && opts+=(--time "$time_limit")
export SKINAID=$skinaid SKINAID_CONFIG=$config SKINAID_RUN=$run SKINAID_ARGS="$*" SKINAID_PLOTS=$plots
array=$(cd "$run" && sbatch --parsable "${opts[@]}" --array="1-$shards" --export=ALL \
  "$root/tools/slurm/experiment.sbatch")
array=${array%%;*}
merge_opts=(--parsable "${opts[@]}" --dependency="afterok:$array" --kill-on-invalid-dep=yes
  --export=ALL)
[ "$wait" = 1 ] && merge_opts+=(--wait)
echo "submitted: shards job array $array (1-$shards), merge job after it; run directory $run"
if [ "$wait" = 0 ]; then
  cd "$run" && sbatch "${merge_opts[@]}" "$root/tools/slurm/merge.sbatch"
  exit 0
fi
# --wait: sbatch blocks until the merge job ends. A merge job cancelled because a shard failed
# (its dependency can never be met) ends too, so its final state decides, not sbatch's status.
merge=$(cd "$run" && sbatch "${merge_opts[@]}" "$root/tools/slurm/merge.sbatch" || true)
merge=${merge%%;*}
state=$(scontrol show job "$merge" -o 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
echo "merge job $merge: ${state:-unknown}"
if [ "$state" != COMPLETED ]; then
  echo "$0: the run did not complete (merge job ${state:-unknown}); see $run/slurm-*.out" >&2
  exit 1
fi
echo "merged: $run/merged"
