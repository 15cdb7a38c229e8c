#!/usr/bin/env bash
# Runs every libFuzzer target of a TRICAM_BUILD_FUZZERS build for a bounded time, JOBS at a time, each on a
# copy of its seed and regression corpora (the committed corpora stay as they are).
#   usage: run_all.sh BIN_DIR WORK_DIR SECONDS [JOBS] [TARGET...]
# A crash, leak, an input over 1 s (-timeout) or over 1 GB (-rss_limit_mb) fails the run; the failing input is
# left in WORK_DIR/findings/<target>/ and named in the output. With TRICAM_FUZZ_RUNS=N each target instead
# runs N inputs from the fixed seed TRICAM_FUZZ_SEED (default 1), SECONDS still capping it: the same inputs on
# every machine, so a run that passed once passes again (the set-up's CI run does this).
set -uo pipefail
bin=$1; work=$2; seconds=$3; jobs=${4:-2}
shift 4 2>/dev/null || shift $#
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(rig hardware scene mesh recording view_cloud calibration)
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work" && mkdir -p "$work"

run_one() {
  local t=$1 d
  case $t in
    rig|hardware|scene) d=yaml ;;
    mesh) d=ply ;;
    view_cloud) d=pcd ;;
    *) d=recording ;;
  esac
  local corpus="$work/corpus/$t" findings="$work/findings/$t"
  mkdir -p "$corpus" "$findings"
  cp -r "$here/corpus/$t/." "$corpus/"
  [ -d "$here/regressions/$t" ] && cp -r "$here/regressions/$t/." "$corpus/"
  local fixed=()
  [ -n "${TRICAM_FUZZ_RUNS:-}" ] && fixed=(-runs="$TRICAM_FUZZ_RUNS" -seed="${TRICAM_FUZZ_SEED:-1}")
  if "$bin/tricam-fuzz-$t" "$corpus" "${fixed[@]}" -dict="$here/dict/$d.dict" -max_total_time="$seconds" -timeout=1 \
       -rss_limit_mb=1024 -malloc_limit_mb=1024 -artifact_prefix="$findings/" -print_final_stats=1 \
       > "$work/$t.log" 2>&1; then
    echo "fuzz $t: $(grep -ao 'number_of_executed_units: *[0-9]*' "$work/$t.log" | grep -o '[0-9]*$') executions, no finding"
  else
    echo "fuzz $t: FINDING $(ls "$findings" | head -1) (log: $work/$t.log)"
    grep -m4 -E 'ERROR|finding:|SUMMARY|Test unit written' "$work/$t.log"
    return 1
  fi
}
export -f run_one
export bin work seconds here TRICAM_FUZZ_RUNS TRICAM_FUZZ_SEED
printf '%s\n' "${targets[@]}" | xargs -P "$jobs" -I{} bash -c 'run_one {}'
