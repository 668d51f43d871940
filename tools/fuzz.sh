#!/usr/bin/env bash
# Run every libFuzzer target of tests/fuzz for a while, one after the other, and print per target
# the executions, executions per second, coverage (cov/ft of libFuzzer's final status line) and
# whether it found a crash.
#
#   tools/fuzz.sh [seconds-per-target] [target...]     (default 120 s, all targets)
#   BUILD_DIR=out tools/fuzz.sh 600 fuzz_cloud
#
# Builds the fuzz targets first (configuring the build directory if it does not exist yet; the
# targets need clang++ and libclang-rt-dev, see tests/fuzz/CMakeLists.txt; FUZZ_NO_BUILD=1
# skips this, e.g. while another build runs in the same directory). New interesting
# inputs go to <build>/tests/fuzz/corpus_work_<name>/ (kept between runs), crash reproducers to
# <build>/tests/fuzz/<target>-crash-* and the full libFuzzer output to
# <build>/tests/fuzz/logs/<target>.log. Exit status 1 if any target crashed.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build_dir=${BUILD_DIR:-$root/build}
seconds=${1:-120}
shift $(( $# > 0 ? 1 : 0 ))
fuzz_dir=$build_dir/tests/fuzz
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(fuzz_link_frame fuzz_yaml_config fuzz_urdf fuzz_scene fuzz_skin_layout fuzz_weight_set
           fuzz_cloud fuzz_run_log fuzz_input_script fuzz_visp_camera fuzz_evdev fuzz_command_gate
           fuzz_time_sync fuzz_partial)
fi

if [ ! -f "$build_dir/CMakeCache.txt" ]; then
  cmake -S "$root" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release
fi
if [ "${FUZZ_NO_BUILD:-0}" != 1 ]; then
  build_targets=()
  for t in "${targets[@]}"; do build_targets+=("build_$t"); done
  cmake --build "$build_dir" -j "${JOBS:-2}" --target "${build_targets[@]}"
fi

mkdir -p "$fuzz_dir/logs"
crashed=0
rows=()
for t in "${targets[@]}"; do
  corpus=${t#fuzz_}
  work=$fuzz_dir/corpus_work_$corpus
  log=$fuzz_dir/logs/$t.log
  mkdir -p "$work"
  before=$(ls "$fuzz_dir" | grep -c "^$t-\(crash\|leak\|timeout\|oom\)-" || true)
  echo "== $t: ${seconds} s" >&2
  rc=0
  "$fuzz_dir/$t" -max_total_time="$seconds" -max_len=16384 -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$fuzz_dir/$t-" "$work" \
    "$root/tests/fuzz/corpus/$corpus" >"$log" 2>&1 || rc=$?
  after=$(ls "$fuzz_dir" | grep -c "^$t-\(crash\|leak\|timeout\|oom\)-" || true)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  status=$(grep -E '^#[0-9]+.*cov: [0-9]+ ft: [0-9]+' "$log" | tail -1 || true)
  cov=$(sed -n 's/.*cov: \([0-9]*\).*/\1/p' <<<"$status")
  ft=$(sed -n 's/.*ft: \([0-9]*\).*/\1/p' <<<"$status")
  crashes=$((after - before))
  if [ "$rc" -ne 0 ] && [ "$crashes" -eq 0 ]; then crashes="rc=$rc"; fi
  if [ "$rc" -ne 0 ]; then crashed=1; fi
  rows+=("$(printf '%-18s %6s %10s %8s %6s %7s  %s' "$t" "$seconds" "${execs:-?}" "${rate:-?}" \
    "${cov:-?}" "${ft:-?}" "$crashes")")
done

printf '%-18s %6s %10s %8s %6s %7s  %s\n' target seconds execs exec/s cov ft crashes
printf '%s\n' "${rows[@]}"
exit $crashed
