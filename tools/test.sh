#!/usr/bin/env bash
# Run the whole skinaid test suite: set up (packages, configure, build), then every CTest test
# except those labelled `hardware`. The last line is the summary: "N passed, M failed" (plus
# ", K skipped" when tests skipped themselves).
#   tools/test.sh                 # everything
#   tools/test.sh -R kinematics   # extra arguments go to ctest
set -uo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${BUILD_DIR:-$root/build}
"$root/tools/setup.sh" || { echo "0 passed, 1 failed (set-up or build failed)"; exit 1; }

log=$build_dir/logs/ctest.log
ctest --test-dir "$build_dir" --output-on-failure -LE hardware -j "$(nproc 2>/dev/null || echo 2)" \
  "$@" 2>&1 | tee "$log"
rc=${PIPESTATUS[0]}
total=$(sed -n 's/.*tests passed, \([0-9]*\) tests failed out of \([0-9]*\).*/\2/p' "$log" | tail -n 1)
failed=$(sed -n 's/.*tests passed, \([0-9]*\) tests failed out of \([0-9]*\).*/\1/p' "$log" | tail -n 1)
if [ -z "$total" ]; then
  echo "0 passed, 1 failed (ctest did not run)"
  exit 1
fi
# Tests that skipped themselves (GTEST_SKIP) are listed by ctest as "(Skipped)"; not counted as passed.
skipped=$(sed -n '/The following tests did not run:/,$p' "$log" | grep -c '(Skipped)' || true)
if [ "${skipped:-0}" -gt 0 ]; then
  echo "$((total - failed - skipped)) passed, $failed failed, $skipped skipped"
else
  echo "$((total - failed)) passed, $failed failed"
fi
exit "$rc"
