#!/usr/bin/env bash
# search through the command line: a walk1d campaign prints one JSON object and writes its
# report, pictures, cases and checkpoint; the same master seed and budget give the same report
# and cases with 1 and 2 threads; Ctrl-C then --resume, and kill -9 then --resume, end where a
# straight run ends, and a kill -9 never loses a case its checkpoint lists; an hours budget;
# bad input exits 2 with one line; a robot campaign draws its episodes. With MPI (second
# argument "mpi"): 2 ranks give what 1 process gives.
set -u
bin="$1"
mode="${2:-}"
mpirun="${3:-mpirun}"
source "$(dirname "$0")/lib.sh"

# report.json without its timing, and the case files, of two campaign directories must agree.
same_results() {  # same_results DIR1 DIR2 what
  if python3 - "$1/report.json" "$2/report.json" <<'EOF'; then ok; else bad "$3: reports differ"; fi
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for d in (a, b):
    d.pop("timing")
sys.exit(0 if a == b else 1)
EOF
  if diff -r "$1/cases" "$2/cases" >/dev/null; then ok; else bad "$3: case files differ"; fi
}

walk=(--system walk1d --set threshold=8 --set horizon=20)

if [ "$mode" = "mpi" ]; then
  as_root=()
  [ "$(id -u)" = 0 ] && as_root=(--allow-run-as-root)
  "$bin" search "${walk[@]}" --iterations 12000 --tree-iterations 1000 --seed 4 --threads 1 --out "$tmp/one" >/dev/null 2>&1 ||
    bad "1-process search"
  "$mpirun" --oversubscribe "${as_root[@]}" -np 2 "$bin" search "${walk[@]}" --iterations 12000 --tree-iterations 1000 \
    --seed 4 --threads 1 --out "$tmp/two" --json >"$tmp/two.json" 2>"$tmp/two.err"
  rc=$?
  if [ "$rc" -eq 0 ]; then ok; else bad "mpirun -np 2: exit $rc"; cat "$tmp/two.err"; fi
  [ -s "$tmp/two/checkpoint-rank-0-of-2.json" ] && [ -s "$tmp/two/checkpoint-rank-1-of-2.json" ] && ok || bad "no rank checkpoints"
  if [ "$(grep -c '^{' "$tmp/two.json")" -eq 1 ] && grep -q '"clusters":' "$tmp/two.json"; then ok; else bad "not one JSON object from rank 0"; cat "$tmp/two.json"; fi
  same_results "$tmp/one" "$tmp/two" "MPI 2 ranks against 1 process"
  # Each rank wrote the cases of its own clusters as it went; they replay.
  for r in 0 1; do
    n=$(ls "$tmp/two/cases-rank-$r-of-2"/*.json 2>/dev/null | wc -l)
    [ "$n" -ge 1 ] && ok || bad "rank $r wrote no cases of its own"
    for c in "$tmp/two/cases-rank-$r-of-2"/*.json; do
      "$bin" replay "$c" >/dev/null 2>&1 && ok || bad "replay of $c"
    done
  done
  # The merged checkpoint holds every rank's trees: one process resumes it (nothing left to do).
  "$bin" search --resume "$tmp/two" --json >"$tmp/two-resumed.json" 2>/dev/null && ok || bad "resume of an MPI campaign"
  same_results "$tmp/one" "$tmp/two" "MPI campaign resumed by one process"
  # Ctrl-C to mpirun, then resume under mpirun: as one process straight through.
  long=(--iterations 2000000 --tree-iterations 20000 --seed 7)
  "$bin" search "${walk[@]}" "${long[@]}" --threads 2 --out "$tmp/straight" >/dev/null 2>&1 || bad "straight long search"
  # One SIGINT (a second makes mpirun abort the job), once both ranks have checkpointed.
  "$mpirun" --oversubscribe "${as_root[@]}" -np 2 "$bin" search "${walk[@]}" "${long[@]}" --threads 1 --checkpoint-every 0.2 \
    --out "$tmp/mint" >/dev/null 2>"$tmp/mint.err" &
  pid=$!
  wait_until 30 "[ -s '$tmp/mint/checkpoint-rank-0-of-2.json' ] && [ -s '$tmp/mint/checkpoint-rank-1-of-2.json' ]" ||
    bad "no rank checkpoints within 30 s"
  kill -INT "$pid" 2>/dev/null
  wait "$pid"
  [ -s "$tmp/mint/report.md" ] && ok || { bad "no report after Ctrl-C to mpirun"; cat "$tmp/mint.err"; }
  grep -q '"complete":false' "$tmp/mint/checkpoint.json" && ok || bad "Ctrl-C to mpirun: the merged checkpoint is complete"
  "$mpirun" --oversubscribe "${as_root[@]}" -np 2 "$bin" search --resume "$tmp/mint" --threads 1 >/dev/null 2>"$tmp/mres.err" &&
    ok || { bad "resume under mpirun"; cat "$tmp/mres.err"; }
  same_results "$tmp/straight" "$tmp/mint" "Ctrl-C to mpirun, then resume under mpirun"
  # kill -9 of mpirun and its ranks (a machine lost): every case a rank checkpoint lists is
  # there and replays, and resuming under mpirun ends as one process straight through.
  "$mpirun" --oversubscribe "${as_root[@]}" -np 2 "$bin" search "${walk[@]}" "${long[@]}" --threads 1 --checkpoint-every 0.2 \
    --out "$tmp/mk9" >/dev/null 2>&1 &
  pid=$!
  wait_until 30 "[ -s '$tmp/mk9/checkpoint-rank-0-of-2.json' ] && [ -s '$tmp/mk9/checkpoint-rank-1-of-2.json' ] &&
    grep -q '\"file\":' '$tmp/mk9'/checkpoint-rank-*-of-2.json 2>/dev/null" || bad "no rank checkpoint listing a case within 30 s"
  kill -9 $(pgrep -P "$pid") "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  if [ -s "$tmp/mk9/checkpoint-rank-0-of-2.json" ] && [ -s "$tmp/mk9/checkpoint-rank-1-of-2.json" ] && [ ! -e "$tmp/mk9/report.md" ]; then
    ok
    python3 - "$tmp/mk9" <<'EOF' >"$tmp/mk9.cases" || bad "a rank checkpoint after kill -9 is not valid JSON"
import json, sys
for r in (0, 1):
    for c in json.load(open("%s/checkpoint-rank-%d-of-2.json" % (sys.argv[1], r)))["cases"]:
        print(sys.argv[1] + "/" + c["file"])
EOF
    [ -s "$tmp/mk9.cases" ] && ok || bad "the rank checkpoints list no cases"
    while read -r c; do
      "$bin" replay "$c" >/dev/null 2>&1 && ok || bad "listed case $c missing or not replaying after kill -9"
    done <"$tmp/mk9.cases"
    "$mpirun" --oversubscribe "${as_root[@]}" -np 2 "$bin" search --resume "$tmp/mk9" --threads 1 >/dev/null 2>"$tmp/mk9.err" &&
      ok || { bad "resume under mpirun after kill -9"; cat "$tmp/mk9.err"; }
    same_results "$tmp/straight" "$tmp/mk9" "kill -9 of mpirun, then resume under mpirun"
  else
    bad "kill -9 of mpirun did not stop a running campaign with rank checkpoints"
  fi
  finish
fi

# A campaign, as JSON.
"$bin" search "${walk[@]}" --iterations 8000 --tree-iterations 1000 --seed 2 --threads 2 --out "$tmp/a" --json \
  >"$tmp/a.json" 2>"$tmp/a.err"
rc=$?
if [ "$rc" -eq 0 ]; then ok; else bad "search exited $rc"; cat "$tmp/a.err"; fi
for k in clusters failures iterations report cases; do
  grep -q "\"$k\":" "$tmp/a.json" && ok || bad "search --json lacks $k"
done
grep -q '"iterations":8000' "$tmp/a.json" && ok || bad "not 8000 iterations"
grep -q 'walk1d, mcts: .* trees 8 of 8' "$tmp/a.err" && ok || { bad "no progress line on stderr"; cat "$tmp/a.err"; }
for f in report.md report.json checkpoint.json; do [ -s "$tmp/a/$f" ] && ok || bad "no $f"; done
n=$(ls "$tmp/a"/cases/*.json | wc -l)
np=$(ls "$tmp/a"/pictures/*.png | wc -l)
[ "$n" -ge 2 ] && [ "$n" -eq "$np" ] && ok || bad "$n cases, $np pictures"
rows=$(grep -c '^| [0-9]* | crossing |' "$tmp/a/report.md")
[ "$rows" -eq "$n" ] && ok || bad "report.md has $rows cluster rows for $n clusters"
for c in "$tmp/a"/cases/*.json; do
  "$bin" replay "$c" >/dev/null 2>&1 && ok || bad "replay of $c"
done

# The thread count changes nothing.
"$bin" search "${walk[@]}" --iterations 8000 --tree-iterations 1000 --seed 2 --threads 1 --out "$tmp/b" >"$tmp/b.out" 2>/dev/null
same_results "$tmp/a" "$tmp/b" "1 thread against 2"
grep -q "report: $tmp/b/report.md" "$tmp/b.out" && grep -q "^most likely: crossing" "$tmp/b.out" && ok || { bad "human summary"; cat "$tmp/b.out"; }

# Ctrl-C, then --resume: the same as straight through. The campaign runs for seconds; it is
# interrupted once its first checkpoint is there.
long=(--iterations 2000000 --tree-iterations 10000 --seed 7 --checkpoint-every 0.2)
"$bin" search "${walk[@]}" "${long[@]}" --threads 2 --out "$tmp/straight" >/dev/null 2>&1 || bad "straight long search"
"$bin" search "${walk[@]}" "${long[@]}" --threads 2 --out "$tmp/int" >/dev/null 2>"$tmp/int.err" &
pid=$!
wait_until 30 "[ -s '$tmp/int/checkpoint.json' ]" || bad "no checkpoint within 30 s"
interrupt "$pid"
rc=$?
if [ "$rc" -eq 130 ]; then ok; else bad "interrupted search: exit $rc"; cat "$tmp/int.err"; fi
grep -q '"complete":false' "$tmp/int/checkpoint.json" && ok || bad "interrupted checkpoint not incomplete"
grep -q 'Not complete' "$tmp/int/report.md" && ok || bad "interrupted report does not say so"
ls -A "$tmp/int" "$tmp/int/cases" | grep -q '\.tmp' && bad "a temporary file was left" || ok
"$bin" search --resume "$tmp/int" --threads 1 >/dev/null 2>&1 && ok || bad "resume after Ctrl-C"
same_results "$tmp/straight" "$tmp/int" "Ctrl-C then resume"

# kill -9, once a checkpoint lists a case: the last checkpoint's cases are all there and
# replay; resume ends the same.
"$bin" search "${walk[@]}" "${long[@]}" --threads 2 --out "$tmp/k9" >/dev/null 2>&1 &
pid=$!
wait_until 30 "grep -q '\"file\":' '$tmp/k9/checkpoint.json' 2>/dev/null" || bad "no checkpoint listing a case within 30 s"
kill -9 "$pid"
wait "$pid" 2>/dev/null
if [ -s "$tmp/k9/checkpoint.json" ] && grep -q '"complete":false' "$tmp/k9/checkpoint.json" && [ ! -e "$tmp/k9/report.md" ]; then
  ok
  python3 - "$tmp/k9" <<'EOF' >"$tmp/k9.cases" || bad "checkpoint after kill -9 is not valid JSON"
import json, sys
for c in json.load(open(sys.argv[1] + "/checkpoint.json"))["cases"]:
    print(sys.argv[1] + "/" + c["file"])
EOF
  while read -r c; do
    "$bin" replay "$c" >/dev/null 2>&1 && ok || bad "listed case $c missing or not replaying after kill -9"
  done <"$tmp/k9.cases"
  "$bin" search --resume "$tmp/k9" >/dev/null 2>&1 && ok || bad "resume after kill -9"
  ls -A "$tmp/k9" "$tmp/k9/cases" | grep -q '\.tmp\.' && bad "resume left a killed write's temporary file" || ok
  same_results "$tmp/straight" "$tmp/k9" "kill -9 then resume"
else
  bad "kill -9 did not stop a running campaign with a checkpoint"
fi

# An hours budget: full trees until the time is up.
"$bin" search "${walk[@]}" --hours 0.0002 --tree-iterations 500 --threads 2 --out "$tmp/h" --json >"$tmp/h.json" 2>/dev/null
grep -q '"complete":true' "$tmp/h.json" && ok || { bad "hours campaign not complete"; cat "$tmp/h.json"; }

# Bad input: exit 2, one line on stderr.
expect_error "no budget" "--iterations" -- search "${walk[@]}" --out "$tmp/x"
expect_error "two budgets" "exactly one" -- search "${walk[@]}" --iterations 10 --hours 1 --out "$tmp/x"
expect_error "bad cell" "--cell" -- search "${walk[@]}" --iterations 10 --cell -1 --out "$tmp/x"
expect_error "bad tree budget" "--tree-iterations" -- search "${walk[@]}" --iterations 10 --tree-iterations -3 --out "$tmp/x"
expect_error "no --out" "--out" -- search "${walk[@]}" --iterations 10
expect_error "a campaign there" "--resume" -- search "${walk[@]}" --iterations 10 --out "$tmp/a"
expect_error "resume with a scenario" "--scenario" -- search --resume "$tmp/a" --scenario cave
expect_error "resume elsewhere" "--out" -- search --resume "$tmp/a" --out "$tmp/elsewhere"
expect_error "resume of no campaign" "checkpoint" -- search --resume "$tmp"
expect_error "unknown key" "nonsense" -- search "${walk[@]}" --set nonsense=1 --iterations 10 --out "$tmp/x"
expect_error "bad --pictures" "--pictures" -- search "${walk[@]}" --iterations 10 --pictures -7 --out "$tmp/x"
# An --out that cannot hold the case folder: one line and status 2, not a crash.
mkdir -p "$tmp/ro" && touch "$tmp/ro/cases"
expect_error "case folder not creatable" "cannot create the folder" -- search "${walk[@]}" --iterations 2000 --tree-iterations 1000 --out "$tmp/ro"
mkdir -p "$tmp/badck" && sed 's/"tree_iterations":1000/"tree_iterations":-4/' "$tmp/a/checkpoint.json" >"$tmp/badck/checkpoint.json"
expect_error "bad checkpoint" "tree_iterations" -- search --resume "$tmp/badck"
# A representative's proposals of the wrong size (a cross-entropy campaign's checkpoint, edited).
"$bin" search "${walk[@]}" --solver cem --iterations 2000 --tree-iterations 1000 --threads 2 --out "$tmp/cem" >/dev/null 2>&1 || bad "cem campaign"
mkdir -p "$tmp/badq" && python3 - "$tmp/cem/checkpoint.json" "$tmp/badq/checkpoint.json" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
for c in d["clusters"]["clusters"]:
    for q in c["best"]["trace"].get("proposals", []):
        q["mean"].append(0.0)
        q["stddev"].append(1.0)
json.dump(d, open(sys.argv[2], "w"))
EOF
grep -q '"proposals"' "$tmp/badq/checkpoint.json" && ok || bad "the cem campaign kept no proposals"
expect_error "proposals of the wrong size" "proposal has 2 values" -- search --resume "$tmp/badq"

# The robot: a short campaign in a generated maze draws its representatives' episodes.
"$bin" search --scenario maze:3 --planner mldm --iterations 12 --tree-iterations 3 --seed 3 --threads 2 \
  --set stress.horizon_s=30 --set stress.stuck_window_s=3 --out "$tmp/robot" --json >"$tmp/robot.json" 2>"$tmp/robot.err"
rc=$?
if [ "$rc" -eq 0 ] && ls "$tmp/robot"/pictures/stuck-*.png >/dev/null 2>&1; then ok; else bad "robot search: exit $rc"; cat "$tmp/robot.err"; fi
grep -q '"state":"\(local\|global\|none\)"' "$tmp/robot.json" && ok || bad "robot clusters lack the policy"
for c in "$tmp/robot"/cases/*.json; do "$bin" replay "$c" >/dev/null 2>&1 && ok || bad "robot case $c"; done

"$bin" search --help >/dev/null 2>&1 && ok || bad "search --help"
finish
