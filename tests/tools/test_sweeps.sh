#!/usr/bin/env bash
# `skinaid experiment --seeds`, `experiment sensitivity` and `--scale` on a small experiment,
# and tools/plot_sweeps.py on their output and on bad input.
#   tests/tools/test_sweeps.sh REPO_ROOT SKINAID_BINARY SCRATCH_DIR
# Last line on success: `sweeps: ok`.
set -euo pipefail
root=${1:?usage: test_sweeps.sh REPO_ROOT SKINAID_BINARY SCRATCH_DIR}
skinaid=${2:?usage}
scratch=${3:?usage}
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$scratch"
mkdir -p "$scratch"
. "$root/tests/tools/small_experiment.sh"
small_experiment "$scratch/small.yaml" sweeps-small 5 2 0
py=/usr/bin/python3

# Seeds: one run per seed, each equal to a single run with that seed; the table has a row per
# aided condition with as many seeds as were run.
"$skinaid" experiment --config "$scratch/small.yaml" --seeds 3-4,9 --out "$scratch/seeds" \
  >"$scratch/seeds.out" 2>&1 || { cat "$scratch/seeds.out"; fail "--seeds failed"; }
for s in 3 4 9; do [ -f "$scratch/seeds/seed-$s/summary.json" ] || fail "no seed-$s/summary.json"; done
"$skinaid" experiment --config "$scratch/small.yaml" --seed 4 --out "$scratch/single4" --no-plots \
  --quiet >/dev/null
diff <(grep -v '^# date' "$scratch/seeds/seed-4/trials.csv") \
  <(grep -v '^# date' "$scratch/single4/trials.csv") || fail "seed-4 differs from --seed 4"
grep -q '^| learned | 3 |' "$scratch/seeds/seeds.md" || { cat "$scratch/seeds/seeds.md"; fail "seeds.md"; }
[ "$(grep -c ',learned,' "$scratch/seeds/seeds.csv")" -eq 3 ] || fail "seeds.csv rows"
[ -s "$scratch/seeds/plots/seeds.png" ] || fail "no seeds.png"

# --scale changes the operators: with the fixed-speed model (whose preferred speed caps every
# movement) a slower population takes longer. A bad name is refused with the population file
# named.
{ cat "$scratch/small.yaml"; echo "operator: {model: fixed-speed}"; } >"$scratch/fixed.yaml"
"$skinaid" experiment --config "$scratch/fixed.yaml" --scale speed=0.5 --out "$scratch/slow" \
  --no-plots --quiet >/dev/null
"$skinaid" experiment --config "$scratch/fixed.yaml" --out "$scratch/base" --no-plots --quiet >/dev/null
"$py" - "$scratch/base/summary.json" "$scratch/slow/summary.json" <<'PY' || fail "speed x 0.5 is not slower"
import json, sys
b, s = (json.load(open(p))["results"]["none"]["overall"]["median_s"] for p in sys.argv[1:])
print(f"none: median {b:.2f} s, speed x 0.5: {s:.2f} s")
sys.exit(0 if s > b else 1)
PY
if "$skinaid" experiment --config "$scratch/small.yaml" --scale no_such=2 --out "$scratch/x" \
  --no-plots --quiet >"$scratch/bad_scale.out" 2>&1; then fail "unknown --scale accepted"; fi
grep -q "population.yaml.*no parameter 'no_such'" "$scratch/bad_scale.out" \
  || { cat "$scratch/bad_scale.out"; fail "unknown --scale message"; }
for bad in speed speed=0 speed=-1 =2 speed=abc; do
  if "$skinaid" experiment --config "$scratch/small.yaml" --scale "$bad" --out "$scratch/x" \
    --no-plots --quiet >/dev/null 2>&1; then fail "--scale $bad accepted"; fi
done
for bad in 3-1 a 1,,2 -4; do
  if "$skinaid" experiment --config "$scratch/small.yaml" --seeds "$bad" --out "$scratch/x" \
    --no-plots --quiet >/dev/null 2>&1; then fail "--seeds $bad accepted"; fi
done

# Delays: one run per mean delay; a longer delay makes the operator slower (move-and-wait), and
# the table has the Ferrell fit. Bad lists are refused.
"$skinaid" experiment --config "$scratch/small.yaml" --conditions none --delays 0,0.6 \
  --out "$scratch/delays" >"$scratch/delays.out" 2>&1 || { cat "$scratch/delays.out"; fail "--delays"; }
for d in 0 0.6; do [ -f "$scratch/delays/delay-$d/trials.csv" ] || fail "no delay-$d/trials.csv"; done
grep -q '^| none | 0.6 s |' "$scratch/delays/delays.md" || { cat "$scratch/delays/delays.md"; fail "delays.md"; }
grep -q "Ferrell" "$scratch/delays/delays.md" || fail "delays.md: no fit"
[ -s "$scratch/delays/plots/delays.png" ] || fail "no delays.png"
"$py" - "$scratch/delays/delays.csv" <<'PY' || fail "0.6 s delay is not slower than none"
import csv, sys
m = {float(r["delay_s"]): float(r["median_s"]) for r in csv.DictReader(open(sys.argv[1]))}
print(f"median at 0 s: {m[0.0]:.2f} s, at 0.6 s: {m[0.6]:.2f} s")
sys.exit(0 if m[0.6] > m[0.0] else 1)
PY
for bad in -1 0,0 a 11 0,,1; do
  if "$skinaid" experiment --config "$scratch/small.yaml" --delays "$bad" --out "$scratch/x" \
    --no-plots --quiet >/dev/null 2>&1; then fail "--delays $bad accepted"; fi
done

# --conditions: only the conditions named run; the reference must be among them, and unknown or
# repeated names are refused.
"$skinaid" experiment --config "$scratch/small.yaml" --conditions none --out "$scratch/none_only" \
  --no-plots --quiet >/dev/null
grep -q ',learned,' "$scratch/none_only/trials.csv" && fail "--conditions none ran learned trials"
grep -q ',none,' "$scratch/none_only/trials.csv" || fail "--conditions none ran no none trials"
for bad in learned none,bogus none,none ,none; do
  if "$skinaid" experiment --config "$scratch/small.yaml" --conditions "$bad" --out "$scratch/x" \
    --no-plots --quiet >"$scratch/bad_cond.out" 2>&1; then fail "--conditions '$bad' accepted"; fi
done
"$skinaid" experiment --config "$scratch/small.yaml" --conditions learned --out "$scratch/x" \
  --no-plots --quiet >"$scratch/bad_cond.out" 2>&1 || true
grep -q "reference condition 'none'" "$scratch/bad_cond.out" \
  || { cat "$scratch/bad_cond.out"; fail "--conditions without the reference: message"; }

# Sensitivity: baseline plus the two ends of each parameter, a table row for each.
# explore x 0.5 leaves its valid range (>= 1): reported as not run, the study goes on.
"$skinaid" experiment sensitivity --config "$scratch/small.yaml" --param speed --param noise \
  --param explore --range 0.5:1.5 --out "$scratch/sens" >"$scratch/sens.out" 2>&1 \
  || { cat "$scratch/sens.out"; fail "sensitivity failed"; }
for d in baseline speed@0.5 speed@1.5 noise@0.5 noise@1.5 explore@1.5; do
  [ -f "$scratch/sens/$d/summary.json" ] || fail "no sens/$d"
done
grep -q '^| speed | 0.5 |' "$scratch/sens/sensitivity.md" || fail "sensitivity.md row"
[ -f "$scratch/sens/explore@0.5/skipped.json" ] || fail "explore@0.5 not marked skipped"
grep -q 'explore@0.5.*operator.explore must be >= 1' "$scratch/sens/sensitivity.md" \
  || { cat "$scratch/sens/sensitivity.md"; fail "skipped run not reported"; }
[ -s "$scratch/sens/plots/sensitivity.png" ] || fail "no sensitivity.png"

# tools/results.sh --collect: the results page and the README's generated blocks from the
# studies' outputs (here the small runs above), without touching the repository.
mkdir -p "$scratch/results" "$scratch/docs"
cp -r "$scratch/seeds" "$scratch/results/seeds"
cp -r "$scratch/sens" "$scratch/results/sensitivity"
cp -r "$scratch/delays" "$scratch/results/delays"
cp -r "$scratch/single4" "$scratch/results/main"
printf '# R\n<!-- BEGIN results:seeds -->\nold\n<!-- END results:seeds -->\n<!-- BEGIN results:main -->\n<!-- END results:main -->\ntail\n' \
  >"$scratch/README.md"
RESULTS_DIR="$scratch/results" DOCS_DIR="$scratch/docs" README_FILE="$scratch/README.md" \
  "$root/tools/results.sh" --collect 2>"$scratch/results.err" || { cat "$scratch/results.err"; fail "results.sh"; }
page=$scratch/docs/results.md
grep -q '^### Across seeds' "$page" || fail "results.md: no seeds table"
grep -q '^| learned | 3 |' "$page" || fail "results.md: seeds row"
grep -q 'results/sensitivity/sensitivity.png' "$page" || fail "results.md: no tornado"
[ -s "$scratch/docs/results/sensitivity/sensitivity.png" ] || fail "tornado not copied"
grep -q "Not run yet (\`tools/results.sh table\`)" "$page" || fail "results.md: missing study not listed"
grep -q '^| learned | 3 |' "$scratch/README.md" || { cat "$scratch/README.md"; fail "README seeds block"; }
! grep -q '^old$' "$scratch/README.md" || fail "README block not replaced"
grep -q '^| \*\*overall\*\*' "$scratch/README.md" || fail "README main block"
[ "$(tail -n 1 "$scratch/README.md")" = tail ] || fail "README text after the blocks lost"

# Bad input to the aggregator: exit 2 with the file named, no traceback.
mkdir -p "$scratch/broken/seed-1"
echo '{"reference": ' >"$scratch/broken/seed-1/summary.json"
set +e
"$py" "$root/tools/plot_sweeps.py" seeds "$scratch/broken" >"$scratch/broken.out" 2>&1
rc=$?
set -e
[ "$rc" -eq 2 ] || fail "plot_sweeps on bad JSON: exit $rc"
grep -q "plot_sweeps: .*seed-1/summary.json: not valid JSON" "$scratch/broken.out" || fail "message"
! grep -q Traceback "$scratch/broken.out" || fail "traceback"
echo "sweeps: ok"
