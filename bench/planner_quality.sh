#!/usr/bin/env bash
# Planner quality at a glance: covered area in the maze after 5 simulated minutes for seeds
# 1 to 8, and the share of the conformance room covered in 6 minutes, for every planner.
# Usage: bench/planner_quality.sh [BUILD_DIR] [--set key=value ...]
set -eu
cd "$(dirname "$0")/.."
build=build
if [ $# -gt 0 ] && [ -d "$1" ]; then build=$1; shift; fi
bin=$build/app/mldm-ast
# Every registered planner kind (planner/registry.h), as planner.kind's choices list them.
planners=$("$bin" config --markdown | awk -F'|' '/`planner.kind`/ {print $4}' | tr -d ' ' | tr ',' ' ')
for planner in $planners; do
  total=0
  line="$planner:"
  for seed in 1 2 3 4 5 6 7 8; do
    c=$("$bin" explore --scenario maze --planner $planner --seed $seed --minutes 5 --json "$@" |
        python3 -c "import json, sys; print(round(json.load(sys.stdin)['covered_m2']))")
    line="$line $c"
    total=$((total + c))
  done
  room=$("$bin" explore --scenario scenarios/examples/conformance-room.json --planner $planner --seed 7 --minutes 6 --json "$@" |
         python3 -c "import json, sys; d = json.load(sys.stdin); print(round(100 * d['covered_m2'] / d['free_area_m2']))")
  echo "$line  mean $((total / 8)) m2   room ${room}%"
done
