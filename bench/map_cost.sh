#!/usr/bin/env bash
# What a large occupancy map costs (docs/PERFORMANCE.md, "Occupancy-grid maps"): draws a
# 2000 x 2000 cell map (100 x 100 m at 0.05 m: a warehouse of aisles and offices, with unknown
# space outside it), then times reading it into a world (`scenario`, best of 3) and a 20-minute
# MLDM episode on it (`explore`, its own wall time and real-time factor), on one core.
#
#   bench/map_cost.sh [BUILD_DIR]
set -eu
cd "$(dirname "$0")/.."
build=${1:-build}
bin=$build/app/mldm-ast
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
python3 - "$out" <<'PY'
import sys
out = sys.argv[1]
n, res = 2000, 0.05
FREE, OCC, UNKNOWN = 254, 0, 205
img = bytearray([UNKNOWN]) * (n * n)
def rect(x0, y0, x1, y1, v):  # metres, y up
    i0, i1 = int(x0 / res), int(x1 / res)
    for j in range(int(y0 / res), int(y1 / res)):
        r = (n - 1 - j) * n
        img[r + i0:r + i1] = bytes([v]) * (i1 - i0)
rect(2, 2, 98, 98, OCC)
rect(2.3, 2.3, 97.7, 97.7, FREE)
for k in range(9):  # shelving aisles: racks 1 m deep, 60 m long, gaps at both ends and the middle
    x = 8 + 6 * k
    rect(x, 8, x + 1, 38, OCC)
    rect(x, 42, x + 1, 70, OCC)
for k in range(6):  # offices along the top
    x = 4 + 15 * k
    rect(x, 78, x + 0.2, 97.7, OCC)
    rect(x, 78, x + 15, 78.2, OCC)
    rect(x + 5, 77.9, x + 6.2, 78.3, FREE)
for k in range(40):  # pillars in the open bay
    rect(62 + 4 * (k % 8), 10 + 12 * (k // 8), 62.4 + 4 * (k % 8), 10.4 + 12 * (k // 8), OCC)
with open(out + "/big.pgm", "wb") as f:
    f.write(b"P5\n%d %d\n255\n" % (n, n))
    f.write(bytes(img))
with open(out + "/big.yaml", "w") as f:
    f.write("image: big.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
PY
echo "map: 2000 x 2000 cells at 0.05 m ($(du -h "$out/big.pgm" | cut -f1) PGM)"
best=""
for k in 1 2 3; do
  s=$(date +%s.%N)
  "$bin" scenario "$out/big.yaml" --json >"$out/sc.json"
  e=$(date +%s.%N)
  t=$(echo "$e - $s" | bc)
  if [ -z "$best" ] || [ "$(echo "$t < $best" | bc)" -eq 1 ]; then best=$t; fi
done
echo "load (scenario: read, classify, trace, build the world): best of 3 $best s"
python3 -c "import json,sys; d=json.load(open('$out/sc.json')); print('walls %d, free %.0f m2' % (d['walls'], d['free_area_m2']))"
/usr/bin/time -f "peak resident set %M KB" "$bin" explore --scenario "$out/big.yaml" --minutes 20 --json >"$out/ex.json" 2>"$out/time.txt"
python3 -c "import json; d=json.load(open('$out/ex.json')); print('20-minute MLDM episode: %.2f s wall (real-time factor %.0f), covered %.0f m2' % (d['wall_seconds'], d['real_time_factor'], d['covered_m2']))"
tail -1 "$out/time.txt"
