#!/usr/bin/env bash
# The Slurm job array end to end on a one-node cluster started here (tools/slurm/cluster.sh:
# Debian's munge and slurm-wlm, private configuration and ports): tools/slurm/submit.sh runs a
# small experiment as 3 array tasks and a dependent merge job; the merged trials.csv and
# summary.json must equal one unsharded run's (but the run's wall time and thread count). A
# failing shard must fail the submission (the merge job never runs). The daemons are stopped
# on every exit.
#   tests/tools/test_slurm.sh REPO_ROOT SKINAID_BINARY SCRATCH_DIR
# Last line on success: `slurm: ok`.
set -euo pipefail
root=${1:?usage: test_slurm.sh REPO_ROOT SKINAID_BINARY SCRATCH_DIR}
skinaid=${2:?usage}
scratch=${3:?usage}
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$scratch"
mkdir -p "$scratch"
cluster=$scratch/cluster
trap '"$root/tools/slurm/cluster.sh" stop "$cluster"' EXIT
"$root/tools/slurm/cluster.sh" start "$cluster"
export SLURM_CONF=$cluster/slurm.conf SKINAID=$skinaid

# A small experiment (3 operators, two conditions, one session each).
. "$root/tests/tools/small_experiment.sh"
small_experiment "$scratch/small.yaml" slurm-small 11 3 2

"$skinaid" experiment --config "$scratch/small.yaml" --out "$scratch/whole" --no-plots --quiet \
  >"$scratch/whole.out"
"$root/tools/slurm/submit.sh" --config "$scratch/small.yaml" --shards 3 --run "$scratch/run" \
  --wait >"$scratch/submit.out" 2>&1 || { cat "$scratch/submit.out"; fail "submit.sh --wait failed"; }
cat "$scratch/submit.out"
for k in 1 2 3; do
  [ -f "$scratch/run/shard-$k/partial.json" ] || fail "shard $k wrote no partial.json"
done
m=$scratch/run/merged
[ -f "$m/trials.csv" ] || fail "no merged trials.csv"
diff <(grep -v '^# date' "$scratch/whole/trials.csv") <(grep -v '^# date' "$m/trials.csv") \
  || fail "merged trials.csv differs from one run's"
strip='import json, sys; d = json.load(open(sys.argv[1])); d.pop("wall_s"); d.pop("jobs"); print(json.dumps(d, sort_keys=True))'
[ "$(/usr/bin/python3 -c "$strip" "$scratch/whole/summary.json")" = \
  "$(/usr/bin/python3 -c "$strip" "$m/summary.json")" ] || fail "merged summary.json differs"
diff -r "$scratch/whole/logs" "$m/logs" || fail "merged logs differ"
rows=$(grep -vc '^#' "$m/trials.csv")
echo "slurm: 3 shards merged, $((rows - 1)) trials identical to one run"

# A shard that fails (an option the experiment refuses): the submission fails, nothing merged.
if "$root/tools/slurm/submit.sh" --config "$scratch/small.yaml" --shards 2 --run "$scratch/bad" \
  --wait -- --operators -3x >"$scratch/bad.out" 2>&1; then
  cat "$scratch/bad.out"
  fail "a failing shard did not fail the submission"
fi
[ ! -e "$scratch/bad/merged/trials.csv" ] || fail "merged although a shard failed"
echo "slurm: a failing shard fails the submission"
echo "slurm: ok"
