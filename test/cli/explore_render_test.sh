#!/usr/bin/env bash
# End to end: explore writes a log and the JSON summary; render draws it to PNG and SVG.
set -eu
bin="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
json=$("$bin" explore --scenario cave --seed 3 --minutes 2 --log "$tmp/cave.log" --json)
for key in covered_m2 rate_m2_per_min distance_m sim_seconds wall_seconds events; do
  echo "$json" | grep -q "\"$key\"" || { echo "FAIL: JSON lacks $key: $json"; exit 1; }
done
# The same seed gives the same summary (bar the wall clock).
again=$("$bin" explore --scenario cave --seed 3 --minutes 2 --json)
strip() { sed -E 's/"(wall_seconds|real_time_factor|log)":[^,}]*,?//g'; }
[ "$(echo "$json" | strip)" = "$(echo "$again" | strip)" ] || { echo "FAIL: not deterministic"; exit 1; }
"$bin" render "$tmp/cave.log" --out "$tmp/cave.png" >/dev/null
"$bin" render --scenario maze --out "$tmp/maze.svg" >/dev/null
[ "$(head -c 4 "$tmp/cave.png" | tail -c 3)" = "PNG" ] || { echo "FAIL: not a PNG"; exit 1; }
grep -q "<svg" "$tmp/maze.svg" || { echo "FAIL: not an SVG"; exit 1; }
echo "4 passed, 0 failed"
