#!/usr/bin/env bash
# Campaign throughput with 1 and 2 worker threads (docs/PERFORMANCE.md): the same campaign
# (the same trees) run twice, iterations and simulator steps per second of each, and the ratio;
# with MPI=1 in the environment, also under `mpirun -np 2` (one thread per process), against
# 2 threads.
#   [MPI=1] bench/search_scaling.sh [BIN] [ITERATIONS] [TREE_ITERATIONS] [SCENARIO]
# Defaults: build/app/mldm-ast, 80 iterations in trees of 2 of MLDM on the cave. Run it on a
# quiet machine (see `uptime`): other work on the cores shows as a lower ratio. The CPU time
# of each run is printed too: steps per CPU-second do not depend on other work on the machine,
# and their ratio shows what running two trees at once costs each of them.
set -eu
bin="${1:-build/app/mldm-ast}"
iterations="${2:-80}"
tree="${3:-2}"
scenario="${4:-cave}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "load before: $(uptime)"
stat() { head -1 /proc/stat; }
for threads in 1 2; do
  stat >"$tmp/t$threads.stat0"
  /usr/bin/time -f "%U %S" -o "$tmp/t$threads.cpu" "$bin" search --scenario "$scenario" --planner mldm \
    --iterations "$iterations" --tree-iterations "$tree" --seed 1 --threads "$threads" --pictures 0 \
    --out "$tmp/t$threads" --json >"$tmp/t$threads.json" 2>/dev/null
  stat >"$tmp/t$threads.stat1"
  echo "load after $threads thread(s): $(uptime)"
done
if [ "${MPI:-0}" = 1 ]; then
  stat >"$tmp/mpi.stat0"
  /usr/bin/time -f "%U %S" -o "$tmp/mpi.cpu" mpirun --allow-run-as-root --oversubscribe -np 2 "$bin" search --scenario "$scenario" \
    --planner mldm --iterations "$iterations" --tree-iterations "$tree" --seed 1 --threads 1 --pictures 0 \
    --out "$tmp/mpi" --json >"$tmp/mpi.json" 2>/dev/null
  stat >"$tmp/mpi.stat1"
  echo "load after mpirun -np 2: $(uptime)"
fi
python3 - "$tmp" <<'PY'
import json, sys
d = sys.argv[1]
r = {t: json.load(open(f"{d}/t{t}.json")) for t in (1, 2)}
cpu = {t: sum(map(float, open(f"{d}/t{t}.cpu").read().split())) for t in (1, 2)}
import os
def others(t):  # cores busy with other work during run t: all busy time less ours
    a, b = ([int(x) for x in open(f"{d}/t{t}.stat{k}").read().split()[1:]] for k in (0, 1))
    delta = [y - x for x, y in zip(a, b)]
    busy = (sum(delta) - delta[3] - delta[4]) / sum(delta) * os.cpu_count()
    wall = sum(delta) / os.cpu_count() / os.sysconf("SC_CLK_TCK")  # the window's seconds
    return max(0.0, busy - cpu[t] / wall)
for t in (1, 2):
    m = r[t]["timing"]
    print(f"{t} thread(s): {r[t]['iterations']} iterations, {r[t]['sim_steps']} simulator steps in {m['session_s']:.1f} s: "
          f"{m['iterations_per_s']:.2f} iterations/s, {m['sim_steps_per_s']:.0f} steps/s; "
          f"{cpu[t]:.1f} CPU s, {r[t]['sim_steps'] / cpu[t]:.0f} steps per CPU-second; "
          f"other work kept {others(t):.2f} of {os.cpu_count()} cores busy")
assert r[1]["clusters"] == r[2]["clusters"], "the clusters differ between 1 and 2 threads"
print(f"2 threads / 1 thread: {r[2]['timing']['sim_steps_per_s'] / r[1]['timing']['sim_steps_per_s']:.2f} "
      f"(steps/s), {r[2]['timing']['iterations_per_s'] / r[1]['timing']['iterations_per_s']:.2f} (iterations/s); "
      f"steps per CPU-second {(r[2]['sim_steps'] / cpu[2]) / (r[1]['sim_steps'] / cpu[1]):.2f}; same clusters")
if os.path.exists(f"{d}/mpi.json"):
    m = json.loads(open(f"{d}/mpi.json").read().strip().splitlines()[-1])
    assert m["clusters"] == r[1]["clusters"], "the clusters differ between MPI and threads"
    print(f"mpirun -np 2: {m['sim_steps']} simulator steps in {m['timing']['session_s']:.1f} s: "
          f"{m['timing']['sim_steps_per_s']:.0f} steps/s, {m['timing']['sim_steps_per_s'] / r[2]['timing']['sim_steps_per_s']:.2f} "
          f"of 2 threads; same clusters")
PY
