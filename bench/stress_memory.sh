#!/usr/bin/env bash
# The resident set of a long robot search under the MCTS byte cap (docs/PERFORMANCE.md,
# "Memory"): runs `stress` on the cave (MLDM, MCTS, one thread) for SECONDS with
# ast.mcts.max_snapshot_mb = CAP, samples its resident set every 10 s, and writes OUT.csv
# (seconds, resident MB) and OUT.svg (the curve, with the cap drawn), and prints the search's
# snapshot statistics. Further `--set` assignments may follow the build directory (for example
# ast.mcts.snapshot_every=1, so that every node keeps a snapshot and the cap binds sooner).
#
#   bench/stress_memory.sh SECONDS CAP_MB OUT [BUILD_DIR [KEY=VALUE...]]
set -eu
cd "$(dirname "$0")/.."
seconds=$1
cap=$2
out=$3
build=${4:-build}
sets=()
for kv in "${@:5}"; do sets+=(--set "$kv"); done
bin=$build/app/mldm-ast
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$bin" stress --scenario cave --planner mldm --solver mcts --seconds "$seconds" --seed 1 \
  --set ast.mcts.max_snapshot_mb="$cap" "${sets[@]}" --out "$dir/cases" --json >"$dir/summary.json" 2>"$dir/progress.txt" &
pid=$!
start=$(date +%s)
echo "seconds,resident_mb" >"$out.csv"
while kill -0 "$pid" 2>/dev/null; do
  rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
  [ -n "$rss" ] && echo "$(( $(date +%s) - start )),$(echo "scale=1; $rss / 1024" | bc)" >>"$out.csv"
  sleep 10
done
wait "$pid"
python3 - "$out" "$cap" "$dir/summary.json" <<'PY'
import csv, json, sys
out, cap, summary = sys.argv[1], float(sys.argv[2]), sys.argv[3]
rows = [(float(a), float(b)) for a, b in list(csv.reader(open(out + ".csv")))[1:]]
s = json.load(open(summary))
stats = s.get("stats", s)
peak = max(b for _, b in rows)
print("peak resident set %.0f MB (cap %.0f MB); %s" % (peak, cap,
      ", ".join("%s %s" % (k, stats[k]) for k in ("iterations", "tree_nodes", "sim_steps", "replay_steps", "stored_snapshots", "stored_snapshot_bytes") if k in stats)))
if stats.get("tree_nodes"):
    nodes = stats["tree_nodes"]
    print("per tree node: %.1f KB of snapshots; %.1f KB of resident set above the first sample (%.1f MB)" % (
          stats.get("stored_snapshot_bytes", 0) / 1024.0 / nodes, (peak - rows[0][1]) * 1024.0 / nodes, rows[0][1]))
W, H, L, B = 640, 360, 60, 40
tmax = max(a for a, _ in rows) or 1.0
ymax = max(peak, cap) * 1.1
X = lambda t: L + (W - L - 20) * t / tmax
Y = lambda m: H - B - (H - B - 20) * m / ymax
pts = " ".join("%.1f,%.1f" % (X(a), Y(b)) for a, b in rows)
svg = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif" font-size="12">' % (W, H),
       '<rect width="100%" height="100%" fill="white"/>',
       '<line x1="%d" y1="%d" x2="%d" y2="%d" stroke="#333"/>' % (L, H - B, W - 20, H - B),
       '<line x1="%d" y1="20" x2="%d" y2="%d" stroke="#333"/>' % (L, L, H - B),
       '<line x1="%d" y1="%.1f" x2="%d" y2="%.1f" stroke="#d62728" stroke-dasharray="6 4"/>' % (L, Y(cap), W - 20, Y(cap)),
       '<text x="%d" y="%.1f" fill="#d62728">cap %.0f MB</text>' % (W - 120, Y(cap) - 5, cap),
       '<polyline fill="none" stroke="#1f77b4" stroke-width="2" points="%s"/>' % pts]
for k in range(6):
    t = tmax * k / 5
    svg.append('<text x="%.1f" y="%d" text-anchor="middle">%.0f</text>' % (X(t), H - B + 16, t / 60))
    m = ymax * k / 5
    svg.append('<text x="%d" y="%.1f" text-anchor="end">%.0f</text>' % (L - 6, Y(m) + 4, m))
svg.append('<text x="%d" y="%d" text-anchor="middle">minutes</text>' % ((W + L) / 2, H - 6))
svg.append('<text x="14" y="%d" transform="rotate(-90 14 %d)" text-anchor="middle">resident set (MB)</text>' % (H / 2, H / 2))
svg.append('</svg>')
open(out + ".svg", "w").write("\n".join(svg) + "\n")
PY
