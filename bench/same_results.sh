#!/usr/bin/env bash
# Checks that a build gives bit for bit the same episodes as a recorded reference (for speed
# work, which must not change behaviour). Runs `explore` for every planner x scenario x seeds
# 1..3 at 20 minutes, two at a time, and keeps every JSON field except the timing ones
# (wall_seconds, real_time_factor); with --logs, also the MLDM maze episodes' full logs
# (every sample and decision record), hashed, the summary's timing removed.
#
#   bench/same_results.sh record DIR [BUILD_DIR]   # write the reference into DIR
#   bench/same_results.sh check DIR [BUILD_DIR]    # compare with it; exit 1 on any difference
set -eu
cd "$(dirname "$0")/.."
mode=$1
ref=$2
build=${3:-build}
bin=$build/app/mldm-ast
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

jobs=()
# Every registered planner kind (planner/registry.h), as planner.kind's choices list them.
planners=$("$bin" config --markdown | awk -F'|' '/`planner.kind`/ {print $4}' | tr -d ' ' | tr ',' ' ')
for planner in $planners; do
  for scenario in subway maze cave; do
    for seed in 1 2 3; do
      jobs+=("$planner $scenario $seed")
    done
  done
done

run_one() {
  set -- $1
  local name="$1-$2-$3"
  local log=""
  if [ "$1" = mldm ] && [ "$2" = maze ]; then log="--log $out/$name.jsonl"; fi
  "$bin" explore --scenario "$2" --planner "$1" --seed "$3" --minutes 20 --json $log |
    python3 -c "import json, sys; d = json.load(sys.stdin); [d.pop(k, None) for k in ('wall_seconds', 'real_time_factor', 'log')]; print(json.dumps(d, sort_keys=True))" \
      > "$out/$name.json"
  if [ -n "$log" ]; then
    python3 - "$out/$name.jsonl" > "$out/$name.loghash" <<'EOF'
import hashlib, json, sys
h = hashlib.sha256()
for line in open(sys.argv[1]):
    rec = json.loads(line)
    if isinstance(rec.get("summary"), dict):
        for key in ("wall_seconds", "real_time_factor", "log"):
            rec["summary"].pop(key, None)
    h.update(json.dumps(rec, sort_keys=True).encode())
print(h.hexdigest())
EOF
    rm -f "$out/$name.jsonl"
  fi
}
export -f run_one
export bin out
printf '%s\n' "${jobs[@]}" | xargs -P 2 -I{} bash -c 'run_one "{}"'

if [ "$mode" = record ]; then
  mkdir -p "$ref"
  cp "$out"/*.json "$out"/*.loghash "$ref"/
  echo "recorded $(ls "$ref"/*.json | wc -l) episodes in $ref"
  exit 0
fi
status=0
for f in "$ref"/*.json "$ref"/*.loghash; do
  name=$(basename "$f")
  if ! cmp -s "$f" "$out/$name"; then
    echo "DIFFERENT: $name"
    diff "$f" "$out/$name" | head -5
    status=1
  fi
done
[ $status = 0 ] && echo "identical: $(ls "$ref"/*.json | wc -l) episodes, $(ls "$ref"/*.loghash | wc -l) full logs"
exit $status
