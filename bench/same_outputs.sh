#!/usr/bin/env bash
# Checks that a build gives bit for bit the same search, stress, estimate and regression
# results as a recorded reference (for changes that must not alter behaviour; explore episodes
# are bench/same_results.sh's, evaluate's bench/same_evaluation.py's). It runs a fixed set of
# commands with fixed seeds, small budgets (about 3 minutes on 2 cores) and both 1 and 2 threads
# where the result must not depend on them, and keeps every output: the JSON each prints, and
# every file a campaign or a stress run writes (checkpoints, reports, cases), with the timing
# fields removed and the output folder's path replaced by OUT.
#
#   bench/same_outputs.sh record DIR [BUILD_DIR]   # write the reference into DIR
#   bench/same_outputs.sh check DIR [BUILD_DIR]    # compare with it; exit 1 on any difference
set -eu
cd "$(dirname "$0")/.."
mode=$1
ref=$2
build=${3:-build}
bin=$(realpath "$build/app/mldm-ast")
root=$(mktemp -d)
trap 'rm -rf "$root"' EXIT
out=$root/out
mkdir -p "$out"

# Prints a JSON document with the timing fields removed and $root replaced by OUT.
normalize() {
  python3 - "$1" "$root" <<'EOF'
import json, sys
TIMING = {"wall_seconds", "elapsed_s", "session_s", "iterations_per_s", "sim_steps_per_s", "remaining_s",
          "real_time_factor", "threads", "seconds"}
def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items() if k not in TIMING}
    if isinstance(x, list):
        return [strip(v) for v in x]
    if isinstance(x, str):
        return x.replace(sys.argv[2], "OUT")
    return x
print(json.dumps(strip(json.load(open(sys.argv[1]))), sort_keys=True))
EOF
}

# run NAME ARGS...: runs the command in a folder of its own, keeps its stdout and exit status,
# then every JSON file it wrote.
run() {
  local name=$1
  shift
  local dir=$root/$name
  mkdir -p "$dir"
  local status=0
  (cd "$dir" && "$bin" "$@" > "$root/$name.stdout" 2> "$root/$name.stderr") || status=$?
  echo "$status" > "$out/$name.status"
  if python3 -c "import json,sys; json.load(open(sys.argv[1]))" "$root/$name.stdout" 2> /dev/null; then
    normalize "$root/$name.stdout" > "$out/$name.stdout.json"
  else
    sed "s|$root|OUT|g" "$root/$name.stdout" > "$out/$name.stdout.txt"
  fi
  (cd "$dir" && find . -name '*.json' | sort) | while read -r f; do
    normalize "$dir/$f" > "$out/$name.$(echo "${f#./}" | tr / _)"
  done
}

# Campaigns: walk1d (MCTS, 1 and 2 threads: the same clusters), the robot on the maze (MCTS,
# short stuck window so that it finds failures) and on the cave (random search).
run search-walk1d-t1 search --system walk1d --iterations 3000 --tree-iterations 300 --seed 3 --threads 1 --out c --json
run search-walk1d-t2 search --system walk1d --iterations 3000 --tree-iterations 300 --seed 3 --threads 2 --out c --json
run search-maze-mldm search --scenario maze --planner mldm --iterations 120 --tree-iterations 30 --seed 1 --threads 2 \
  --set stress.stuck_window_s=25 --pictures 0 --out c --json
run search-cave-hcp search --scenario cave --planner hcp --solver random --iterations 24 --tree-iterations 12 --seed 2 \
  --set stress.stuck_window_s=20 --pictures 0 --out c --json
# Stress runs: MCTS and CEM on the robot, CEM on walk1d.
run stress-maze-hfe stress --scenario maze --planner hfe --solver mcts --iterations 40 --seed 4 \
  --set stress.stuck_window_s=20 --out s --json
run stress-subway-nbv stress --scenario subway --planner nbv --solver cem --iterations 30 --seed 5 \
  --set stress.horizon_s=60 --out s --json
run stress-walk1d stress --system walk1d --solver cem --iterations 2000 --seed 6 --out s --json
# Estimates: every method on walk1d (2 threads), and on the robot (1 and 2 threads for one).
for method in mc is ams; do
  run estimate-walk1d-$method estimate --system walk1d --method $method --steps 40000 --seed 7 --threads 2 --json
done
run estimate-maze-mc-t1 estimate --scenario maze --planner mldm --method mc --steps 6000 --set stress.horizon_s=60 \
  --set stress.stuck_window_s=20 --threads 1 --json
run estimate-maze-mc-t2 estimate --scenario maze --planner mldm --method mc --steps 6000 --set stress.horizon_s=60 \
  --set stress.stuck_window_s=20 --threads 2 --json
run estimate-maze-ams estimate --scenario maze --planner hcp --method ams --particles 8 --steps 6000 \
  --set stress.horizon_s=60 --set stress.stuck_window_s=20 --threads 2 --json
run estimate-cave-is estimate --scenario cave --planner mldm --method is --population 10 --steps 4000 \
  --set stress.horizon_s=40 --threads 2 --json
# The regression suite, replayed.
run regress regress run --dir "$PWD/results/regression" --json

if [ "$mode" = record ]; then
  rm -rf "$ref"
  mkdir -p "$ref"
  cp "$out"/* "$ref"/
  echo "recorded $(ls "$ref" | wc -l) outputs in $ref"
  exit 0
fi
status=0
for f in "$ref"/*; do
  name=$(basename "$f")
  if ! cmp -s "$f" "$out/$name"; then
    echo "DIFFERENT: $name"
    diff <(python3 -m json.tool "$f" 2> /dev/null || cat "$f") \
      <(python3 -m json.tool "$out/$name" 2> /dev/null || cat "$out/$name" 2> /dev/null) | head -8
    status=1
  fi
done
for f in "$out"/*; do
  [ -e "$ref/$(basename "$f")" ] || { echo "NEW: $(basename "$f")"; status=1; }
done
[ $status = 0 ] && echo "identical: $(ls "$ref" | wc -l) outputs"
exit $status
