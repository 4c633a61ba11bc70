#!/usr/bin/env bash
# Runs every libFuzzer target (docs/RELIABILITY.md) on a copy of its seed corpus, for SECONDS
# each, or until RUNS executions when RUNS is given (then SECONDS is only a time limit; 0: none).
# Prints one line a target: executions, executions a second, the corpus grown to. Exit status 1
# as soon as a target finds a crash, a leak, a sanitizer report or a time-out; its input is
# kept in ARTIFACTS (default: build-fuzz/artifacts) and printed as a command that reproduces it.
#
#   test/fuzz/run.sh BUILD_DIR SECONDS [RUNS] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/../.."
build=$1
seconds=$2
runs=${3:-0}
shift $(( $# >= 3 ? 3 : $# ))
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(scenario map config case checkpoint estimate_checkpoint episode_log regression)
artifacts=${ARTIFACTS:-$build/artifacts}
mkdir -p "$artifacts"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf '%-12s %12s %10s %8s\n' target executions "exec/s" corpus
for t in "${targets[@]}"; do
  bin=$build/test/fuzz/fuzz_$t
  [ -x "$bin" ] || { echo "run.sh: no $bin: build the fuzz targets first (make fuzz)" >&2; exit 2; }
  mkdir -p "$work/$t"
  limits=(-timeout=20 -rss_limit_mb=2560 -max_len=16384 -print_final_stats=1 -artifact_prefix="$artifacts/$t-")
  [ "$seconds" != 0 ] && limits+=(-max_total_time="$seconds")
  [ "$runs" != 0 ] && limits+=(-runs="$runs")
  if ! "$bin" "${limits[@]}" "$work/$t" "test/fuzz/corpus/$t" >"$work/$t.log" 2>&1; then
    tail -n 40 "$work/$t.log" >&2
    echo "run.sh: fuzz_$t found a problem; its input: $(ls -t "$artifacts/$t-"* 2>/dev/null | head -1)" >&2
    echo "reproduce: $bin $(ls -t "$artifacts/$t-"* 2>/dev/null | head -1)" >&2
    exit 1
  fi
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/$t.log")
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$work/$t.log")
  units=$(( $(ls "$work/$t" | wc -l) + $(ls "test/fuzz/corpus/$t" | wc -l) ))
  printf '%-12s %12s %10s %8s\n' "$t" "$execs" "$rate" "$units"
done
