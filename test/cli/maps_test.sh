#!/usr/bin/env bash
# Occupancy-grid maps through every command (docs/SIMULATOR.md, "Occupancy-grid maps"): explore,
# render, stress, replay (from another directory), search, estimate and compare take a map_server
# YAML or a scenario JSON that names one; a map that changed since a case was recorded is
# refused; bad maps exit 2 with one line naming the file and the field.
set -u
bin="$1"
src="$2"
source "$(dirname "$0")/lib.sh"
maps="$src/scenarios/maps"

# Copies of the shipped maps, so that the test can change them.
mkdir -p "$tmp/site"
cp "$maps"/rooms.yaml "$maps"/rooms.pgm "$tmp/site/"
cat >"$tmp/site/site.json" <<JSON
{"format": "mldm-ast/scenario@1", "occupancy": {"yaml": "rooms.yaml"}, "start": {"x": 2.5, "y": 2.0, "theta": 1.0},
 "fences": [{"chain": [[7.0, 1.0], [7.0, 2.0]]}],
 "terrain": {"regions": [{"circle": {"center": [8.0, 5.0], "radius": 0.6}, "lethal": true}]}}
JSON

"$bin" explore --scenario "$tmp/site/rooms.yaml" --minutes 1 --json >"$tmp/ex.json" 2>"$tmp/ex.err"
check "explore on a map YAML" '[ $? -eq 0 ] && grep -q "\"covered_m2\"" "$tmp/ex.json"'
"$bin" explore --scenario "$tmp/site/site.json" --minutes 1 --log "$tmp/site.jsonl" >/dev/null 2>"$tmp/ex2.err"
check "explore on a scenario naming a map (relative to the JSON)" '[ $? -eq 0 ] && [ -s "$tmp/site.jsonl" ]'
"$bin" render "$tmp/site.jsonl" --out "$tmp/site.png" >/dev/null 2>&1
check "render of a map episode" '[ -s "$tmp/site.png" ]'
"$bin" render --scenario "$tmp/site/rooms.yaml" --out "$tmp/rooms.svg" >/dev/null 2>&1
check "render of a map" '[ -s "$tmp/rooms.svg" ]'
"$bin" scenario "$tmp/site/site.json" --json >"$tmp/sc.json" 2>&1
check "scenario names the start given" 'grep -q "\"start\":\[2.5,2.0,1.0\]" "$tmp/sc.json"'
check "scenario counts the lethal region" 'grep -q "\"lethal_cells\":[1-9]" "$tmp/sc.json"'

# stress on the map; its cases replay from another directory; a changed map is refused.
"$bin" stress --scenario "$tmp/site/rooms.yaml" --planner mldm --solver random --iterations 6 --seed 2 \
  --set stress.horizon_s=20 --set stress.stuck_window_s=3 --out "$tmp/st" --json >"$tmp/st.json" 2>"$tmp/st.err"
check "stress on a map" '[ $? -eq 0 ] && ls "$tmp/st"/case-*.json >/dev/null 2>&1'
case1=$(ls "$tmp/st"/case-*.json | head -1)
check "a case names the map by its absolute path" 'grep -q "\"yaml\": *\"$tmp/site/rooms.yaml\"" "$case1"'
(cd / && "$bin" replay "$case1" >"$tmp/rp.out" 2>&1)
check "the case replays from another directory" '[ $? -eq 0 ] && grep -q reproduced "$tmp/rp.out"'
printf '\x00' | dd of="$tmp/site/rooms.pgm" bs=1 seek=4000 conv=notrunc 2>/dev/null
expect_error "replay on a changed map" "the map has changed" -- replay "$case1"
cp "$maps"/rooms.pgm "$tmp/site/"

# search, estimate and compare on the map.
"$bin" search --scenario "$tmp/site/rooms.yaml" --planner hcp --solver random --iterations 8 --tree-iterations 4 --seed 1 \
  --threads 1 --set stress.horizon_s=20 --set stress.stuck_window_s=3 --out "$tmp/se" >/dev/null 2>"$tmp/se.err"
check "search on a map" '[ $? -eq 0 ] && [ -s "$tmp/se/report.md" ]'
"$bin" estimate --scenario "$tmp/site/rooms.yaml" --method mc --steps 200 --set stress.horizon_s=20 --json >"$tmp/es.json" 2>/dev/null
check "estimate on a map" '[ $? -eq 0 ] && grep -q "\"probability_of\"" "$tmp/es.json"'
"$bin" compare planner.kind=mldm planner.kind=hcp --scenario "$tmp/site/rooms.yaml" --method mc --steps 100 \
  --set stress.horizon_s=20 --out "$tmp/cmp.png" >/dev/null 2>&1
check "compare on a map" '[ -s "$tmp/cmp.png" ]'

# Bad maps: one line naming the file and the field, exit 2.
base="image: rooms.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"
badmap() { printf "$2" >"$tmp/site/$1.yaml"; }
badmap noimage "resolution: 0.05\norigin: [0, 0, 0]\n"
badmap lost "image: lost.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"
badmap res0 "image: rooms.pgm\nresolution: 0\norigin: [0, 0, 0]\n"
badmap thresh "${base}occupied_thresh: 1.2\n"
badmap order "${base}occupied_thresh: 0.2\nfree_thresh: 0.3\n"
badmap mode "${base}mode: grey\n"
printf 'P5\n2 2\n255\n\x00\x00\x00\x00' >"$tmp/site/black.pgm"
badmap black "image: black.pgm\nresolution: 0.5\norigin: [0, 0, 0]\n"
printf 'not an image' >"$tmp/site/junk.pgm"
badmap junk "image: junk.pgm\nresolution: 0.5\norigin: [0, 0, 0]\n"
printf 'P5\n6000 6000\n255\n' >"$tmp/site/huge.pgm"
badmap huge "image: huge.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"
expect_error "no image field" "noimage.yaml: field 'image': missing" -- explore --scenario "$tmp/site/noimage.yaml"
expect_error "missing image" "lost.yaml: field 'image' = lost.pgm" -- explore --scenario "$tmp/site/lost.yaml"
expect_error "zero resolution" "field 'resolution'" -- explore --scenario "$tmp/site/res0.yaml"
expect_error "threshold above 1" "field 'occupied_thresh'" -- explore --scenario "$tmp/site/thresh.yaml"
expect_error "free above occupied" "must be below occupied_thresh" -- explore --scenario "$tmp/site/order.yaml"
expect_error "unknown mode" "field 'mode'" -- explore --scenario "$tmp/site/mode.yaml"
expect_error "no free cell" "the map has no free cell" -- explore --scenario "$tmp/site/black.yaml"
expect_error "not an image" "not a PGM (P5 or P2) or PNG image" -- explore --scenario "$tmp/site/junk.yaml"
expect_error "too large" "more cells than the limit of 25000000" -- explore --scenario "$tmp/site/huge.yaml"
printf 'image: [a\n' >"$tmp/site/broken.yaml"
expect_error "an image instead of its YAML" "give the map_server YAML" -- explore --scenario "$tmp/site/rooms.pgm"
expect_error "broken YAML" "broken.yaml: not valid YAML" -- explore --scenario "$tmp/site/broken.yaml"
echo '{"format": "mldm-ast/scenario@1", "occupancy": {"yaml": "rooms.yaml"}, "walls": []}' >"$tmp/site/walls.json"
expect_error "walls with a map" "field 'walls'" -- explore --scenario "$tmp/site/walls.json"
echo '{"format": "mldm-ast/scenario@1", "occupancy": {"yaml": "rooms.yaml"}, "start": {"x": 0.05, "y": 3}}' >"$tmp/site/wallstart.json"
expect_error "start on a wall" "start lies on an occupied cell" -- explore --scenario "$tmp/site/wallstart.json"

finish
