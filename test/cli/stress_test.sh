#!/usr/bin/env bash
# stress, replay and render through the command line, on walk1d and on the robot: a search
# writes its cases and summary; every case replays (exit 0); the same seed writes the same
# files; a tampered case does not replay (exit 1, with what differs); bad input exits 2 with one
# line and writes nothing; Ctrl-C stops a search and still leaves whole, valid files (exit 130).
set -u
bin="$1"
source "$(dirname "$0")/lib.sh"
has_key() { grep -q "\"$2\":" "$1"; }

# A search, as JSON.
"$bin" stress --system walk1d --set threshold=10 --set horizon=30 --solver mcts --iterations 3000 --seed 3 \
  --out "$tmp/a" --json >"$tmp/a.json" 2>"$tmp/a.err"
rc=$?
if [ "$rc" -eq 0 ]; then ok; else bad "stress exited $rc"; cat "$tmp/a.err"; fi
for k in failures best_log_likelihood iterations sim_steps cases failures_by_kind; do
  if has_key "$tmp/a.json" "$k"; then ok; else bad "stress --json lacks $k"; cat "$tmp/a.json"; fi
done
if grep -q '"iterations":3000' "$tmp/a.json"; then ok; else bad "not 3000 iterations"; fi
if grep -q 'walk1d, mcts: .* 3000 iterations' "$tmp/a.err"; then ok; else bad "no progress line on stderr"; cat "$tmp/a.err"; fi
[ -s "$tmp/a/summary.json" ] && ok || bad "no summary.json"
ncases=$(ls "$tmp/a"/case-*-crossing.json 2>/dev/null | wc -l)
if [ "$ncases" -eq 10 ]; then ok; else bad "$ncases case files, expected 10 (ast.top_k)"; ls "$tmp/a"; fi

# Every case replays.
for c in "$tmp/a"/case-*.json; do
  if "$bin" replay "$c" >"$tmp/replay.out" 2>&1 && grep -q "reproduced" "$tmp/replay.out"; then ok; else bad "replay of $c"; cat "$tmp/replay.out"; fi
done
"$bin" replay "$tmp/a/case-001-crossing.json" --json >"$tmp/replay.json"
if grep -q '"reproduced":true' "$tmp/replay.json"; then ok; else bad "replay --json"; cat "$tmp/replay.json"; fi

# The same seed, the same cases; the human summary names them.
"$bin" stress --system walk1d --solver mcts --iterations 3000 --seed 3 --out "$tmp/b" >"$tmp/b.out" 2>/dev/null
for c in "$tmp/a"/case-*.json; do
  cmp -s "$c" "$tmp/b/$(basename "$c")" && ok || bad "$(basename "$c") differs between two runs with the same seed"
done
if grep -q "case-001-crossing.json" "$tmp/b.out" && grep -q "most likely: crossing at step" "$tmp/b.out"; then ok; else bad "human summary"; cat "$tmp/b.out"; fi
# A rerun into the same directory with fewer cases leaves no stale ones.
"$bin" stress --system walk1d --solver random --iterations 500 --seed 3 --set ast.top_k=3 --out "$tmp/b" >/dev/null 2>&1
n=$(ls "$tmp/b"/case-*.json | wc -l)
[ "$n" -eq 3 ] && ok || bad "$n case files after a rerun with top_k 3"

# A tampered case (one action changed) does not replay: exit 1 and what differs.
awk 'f == 1 { sub(/"[0-9]+"/, "\"12345\""); f = 2 } /"actions": \[/ { f = 1 } { print }' "$tmp/a/case-001-crossing.json" >"$tmp/tampered.json"
if cmp -s "$tmp/a/case-001-crossing.json" "$tmp/tampered.json"; then bad "tampering changed nothing"; fi
"$bin" replay "$tmp/tampered.json" >"$tmp/t.out" 2>&1
rc=$?
if [ "$rc" -eq 1 ]; then ok; else bad "tampered case: exit $rc, expected 1"; cat "$tmp/t.out"; fi
if grep -q "does not reproduce" "$tmp/t.out" && grep -q "fingerprint: expected [0-9a-f]\{16\}, got [0-9a-f]\{16\}" "$tmp/t.out"; then ok; else bad "tampered case: no differences shown"; cat "$tmp/t.out"; fi

# render draws a walk1d case.
"$bin" render "$tmp/a/case-001-crossing.json" --out "$tmp/case.png" >/dev/null 2>"$tmp/r.err"
if [ -s "$tmp/case.png" ]; then ok; else bad "render of a case"; cat "$tmp/r.err"; fi

# The cross-entropy method's cases keep their proposals and replay.
"$bin" stress --system walk1d --solver cem --steps 20000 --seed 2 --out "$tmp/cem" >/dev/null 2>&1 || bad "cem stress"
if grep -q '"proposals"' "$tmp/cem/case-001-crossing.json" && "$bin" replay "$tmp/cem/case-001-crossing.json" >/dev/null; then ok; else bad "cem case"; fi

# Bad input: exit 2, one line on stderr, nothing written.
before_error() { rm -rf "$tmp/out"; }
after_error() { if [ -e "$tmp/out" ]; then echo "wrote $tmp/out"; return 1; fi; }
printf '{"format": "mldm-ast/case@1", "system": ' >"$tmp/malformed.json"
sed 's/"fingerprint": "[0-9a-f]*"/"fingerprint": "xyz"/' "$tmp/a/case-001-crossing.json" >"$tmp/badfp.json"
sed 's/"system": "walk1d"/"system": "boat"/' "$tmp/a/case-001-crossing.json" >"$tmp/badsys.json"
sed 's/"threshold": [0-9.]*/"threshold": -3/' "$tmp/a/case-001-crossing.json" >"$tmp/badcfg.json"
expect_error "replay: missing case" "$tmp/none.json" -- replay "$tmp/none.json"
expect_error "replay: malformed case" "malformed JSON" -- replay "$tmp/malformed.json"
expect_error "replay: bad fingerprint" "field 'fingerprint' = \"xyz\"" -- replay "$tmp/badfp.json"
expect_error "replay: bad system" "field 'system' = \"boat\"" -- replay "$tmp/badsys.json"
expect_error "replay: bad configuration" "field 'threshold' = -3" -- replay "$tmp/badcfg.json"
expect_error "render: bad case" "field 'fingerprint'" -- render "$tmp/badfp.json" --out "$tmp/out/x.png"
expect_error "stress: walk1d with a scenario" "--scenario" -- stress --system walk1d --scenario cave --out "$tmp/out"
expect_error "stress: no scenario" "--scenario" -- stress --out "$tmp/out"
expect_error "stress: unknown key" "nonsense" -- stress --system walk1d --set nonsense=1 --out "$tmp/out"
expect_error "stress: robot key on walk1d" "planner.mldm.j_max" -- stress --system walk1d --set planner.mldm.j_max=3 --out "$tmp/out"
expect_error "stress: bad solver parameter" "ast.mcts.c' = -1" -- stress --system walk1d --set ast.mcts.c=-1 --out "$tmp/out"
expect_error "stress: bad walk" "start" -- stress --system walk1d --set start=12 --out "$tmp/out"
expect_error "stress: unknown solver" "--solver" -- stress --system walk1d --solver dfs --out "$tmp/out"
expect_error "stress: negative iterations" "--iterations" -- stress --system walk1d --iterations -5 --out "$tmp/out"
expect_error "stress: NaN seconds" "--seconds" -- stress --system walk1d --seconds nan --out "$tmp/out"
# Every budget 0: the default of 1000 iterations, not a search without end.
"$bin" stress --system walk1d --set ast.budget.iterations=0 --out "$tmp/nobudget" --json >"$tmp/nobudget.json" 2>/dev/null
check "stress: all budgets 0 run the default 1000 iterations" "grep -q '\"iterations\":1000,' '$tmp/nobudget.json'"
# Without --solver: the one measured best for the kind of system (the cross-entropy method on walk1d).
check "stress: walk1d's default solver is cem" "python3 -c \"import json,sys; sys.exit(0 if json.load(open('$tmp/nobudget.json'))['solver'] == 'cem' else 1)\""
# A step budget alone: no hidden iteration limit.
"$bin" stress --system walk1d --solver mcts --set ast.budget.sim_steps=60000 --out "$tmp/steps" --json >"$tmp/steps.json" 2>/dev/null
check "stress: a step budget alone is the limit" "python3 -c \"import json,sys; d=json.load(open('$tmp/steps.json')); sys.exit(0 if d['iterations'] > 1000 and d['sim_steps'] + d['terminal_revisits'] >= 60000 else 1)\""
expect_error "stress: no --out" "--out" -- stress --system walk1d
expect_error "stress: missing config" "$tmp/none-cfg.json" -- stress --system walk1d --config "$tmp/none-cfg.json" --out "$tmp/out"
expect_error "stress-compare: bad solver" "--solvers" -- stress-compare --system walk1d --solvers mcts,dfs --out "$tmp/out/c.png"

# Ctrl-C: the search stops, the files are whole and valid, exit 130.
"$bin" stress --system walk1d --set threshold=14 --solver mcts --seconds 60 --out "$tmp/int" >"$tmp/int.out" 2>"$tmp/int.err" &
pid=$!
sleep 1.5
kill -INT "$pid"
wait "$pid"
rc=$?
if [ "$rc" -eq 130 ]; then ok; else bad "interrupted stress: exit $rc, expected 130"; cat "$tmp/int.err"; fi
if grep -q '"complete": false' "$tmp/int/summary.json"; then ok; else bad "interrupted summary not marked incomplete"; fi
if ls -A "$tmp/int" | grep -q '\.tmp'; then bad "a temporary file was left"; else ok; fi
for c in "$tmp/int"/case-*.json; do
  [ -e "$c" ] || { bad "the interrupted search wrote no case"; break; }
  "$bin" replay "$c" >/dev/null 2>&1 && ok || bad "interrupted search's $c does not replay"
done

# The robot: a short MCTS search in a generated maze (short episodes, a short stuck window).
"$bin" stress --scenario maze:3 --planner mldm --solver mcts --iterations 12 --seed 1 \
  --set stress.horizon_s=30 --set stress.stuck_window_s=3 --out "$tmp/robot" --json >"$tmp/robot.json" 2>"$tmp/robot.err"
rc=$?
if [ "$rc" -eq 0 ] && [ -s "$tmp/robot/case-001-stuck.json" ]; then ok; else bad "robot stress: exit $rc"; cat "$tmp/robot.err"; ls "$tmp/robot"; fi
for c in "$tmp/robot"/case-*.json; do
  "$bin" replay "$c" >/dev/null 2>&1 && ok || bad "robot case $c does not replay"
done
awk 'f == 1 { sub(/"[0-9]+"/, "\"12345\""); f = 2 } /"actions": \[/ { f = 1 } { print }' "$tmp/robot/case-001-stuck.json" >"$tmp/robot-tampered.json"
"$bin" replay "$tmp/robot-tampered.json" >"$tmp/rt.out" 2>&1
rc=$?
if [ "$rc" -eq 1 ] && grep -q "fingerprint: expected" "$tmp/rt.out"; then ok; else bad "tampered robot case: exit $rc"; cat "$tmp/rt.out"; fi
"$bin" render "$tmp/robot/case-001-stuck.json" --out "$tmp/robot.png" >/dev/null 2>"$tmp/rr.err"
if [ -s "$tmp/robot.png" ]; then ok; else bad "render of a robot case"; cat "$tmp/rr.err"; fi
expect_error "stress: robot with a bad --set" "stress.horizon_s" -- stress --scenario maze --set stress.horizon_s=0 --out "$tmp/out"
expect_error "stress: unknown scenario" "$tmp/none.json" -- stress --scenario "$tmp/none.json" --out "$tmp/out"

# stress-compare: a chart and a table.
"$bin" stress-compare --system walk1d --solvers mcts,random --seeds 1,2 --steps 2000 --out "$tmp/cmp.png" --table "$tmp/cmp.md" >/dev/null 2>&1
if [ -s "$tmp/cmp.png" ] && grep -q '^| mcts |' "$tmp/cmp.md" && grep -q '^| random |' "$tmp/cmp.md"; then ok; else bad "stress-compare"; fi

for sub in stress replay stress-compare; do
  "$bin" $sub --help >/dev/null 2>&1 && ok || bad "$sub --help"
done

finish
