#!/usr/bin/env bash
# estimate and compare on walk1d: the JSON keys, the estimate near the exact value, the same
# result with 1 and 2 threads, and compare's table and chart.
set -u
bin="$1"
mode="${2:-}"
mpirun="${3:-mpirun}"
source "$(dirname "$0")/lib.sh"
# An estimate's JSON without what may differ between runs of the same estimate.
figures() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); [d.pop(k, None) for k in ('wall_seconds','processes','checkpoint')]; print(json.dumps(d, sort_keys=True))" "$1"; }

# Under mpirun (second argument "mpi"): 2 ranks give what 1 process gives, bit for bit.
if [ "$mode" = "mpi" ]; then
  as_root=()
  [ "$(id -u)" = 0 ] && as_root=(--allow-run-as-root)
  for m in mc is ams; do
    "$bin" estimate --system walk1d --set threshold=15 --method $m --steps 60000 --seed 5 --threads 2 --json >"$tmp/one-$m.json" 2>/dev/null
    "$mpirun" --oversubscribe "${as_root[@]}" -np 2 "$bin" estimate --system walk1d --set threshold=15 --method $m --steps 60000 \
      --seed 5 --threads 1 --json >"$tmp/two-$m.json" 2>"$tmp/two-$m.err"
    check "$m: mpirun -np 2 exits 0" "[ $? -eq 0 ]"
    check "$m: one JSON object from rank 0" "[ \$(grep -c '^{' '$tmp/two-$m.json') -eq 1 ]"
    check "$m: 2 ranks give what 1 process gives" "[ \"\$(figures '$tmp/one-$m.json')\" = \"\$(figures '$tmp/two-$m.json')\" ]"
  done
  "$mpirun" --oversubscribe "${as_root[@]}" -np 2 "$bin" compare threshold=8 threshold=10 --system walk1d --method mc --steps 20000 \
    --out "$tmp/c2.png" --table "$tmp/c2.md" >/dev/null 2>&1
  "$bin" compare threshold=8 threshold=10 --system walk1d --method mc --steps 20000 --out "$tmp/c1.png" --table "$tmp/c1.md" >/dev/null 2>&1
  check "compare under mpirun: the same table" "cmp -s '$tmp/c1.md' '$tmp/c2.md'"
  # Checkpoints under mpirun: kill -9 of mpirun and its ranks, then resume under mpirun: as one
  # process straight through.
  "$mpirun" --oversubscribe "${as_root[@]}" -np 2 "$bin" estimate --system walk1d --set threshold=15 --method ams --steps 3000000 \
    --seed 5 --threads 1 --checkpoint "$tmp/mck.jsonl" --checkpoint-every 0.1 >/dev/null 2>&1 &
  pid=$!
  wait_until 30 "[ -s '$tmp/mck.jsonl' ] && [ \$(wc -l < '$tmp/mck.jsonl') -ge 2 ]" || bad "mpirun: no checkpoint with records within 30 s"
  kill -9 $(pgrep -P "$pid") "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  check "mpirun: the killed checkpoint is not complete" "head -1 '$tmp/mck.jsonl' | grep -q '\"complete\":false'"
  "$bin" estimate --system walk1d --set threshold=15 --method ams --steps 3000000 --seed 5 --threads 2 --json >"$tmp/mck-one.json" 2>/dev/null
  "$mpirun" --oversubscribe "${as_root[@]}" -np 2 "$bin" estimate --resume "$tmp/mck.jsonl" --threads 1 --json >"$tmp/mck-two.json" 2>"$tmp/mck.err"
  check "mpirun: resume after kill -9 exits 0" "[ $? -eq 0 ]" || cat "$tmp/mck.err"
  check "mpirun: kill -9, then resume under mpirun: as one process straight through" "[ \"\$(figures '$tmp/mck-one.json')\" = \"\$(figures '$tmp/mck-two.json')\" ]"
  finish
fi

for m in mc is ams; do
  "$bin" estimate --system walk1d --method $m --steps 40000 --exact --threads 1 --json > "$tmp/$m-1.json" 2>/dev/null
  "$bin" estimate --system walk1d --method $m --steps 40000 --exact --threads 2 --json > "$tmp/$m-2.json" 2>/dev/null
  check "$m: keys" "python3 -c \"import json,sys; d=json.load(open('$tmp/$m-1.json')); sys.exit(0 if all(k in d for k in ['p','ci_low','ci_high','rel_error','sim_steps','by_kind']) else 1)\""
  check "$m: within 4 standard errors of the exact value" "python3 -c \"import json,sys; d=json.load(open('$tmp/$m-1.json')); sys.exit(0 if abs(d['p'] - d['exact']) <= 4 * d['std_error'] and d['rel_error'] < 0.15 and d['ci_low'] <= d['p'] <= d['ci_high'] and d['sim_steps'] >= (30000 if d['method'] == 'ams' else 40000) else 1)\""
  check "$m: threads do not matter" "python3 -c \"import json,sys; a=json.load(open('$tmp/$m-1.json')); b=json.load(open('$tmp/$m-2.json')); sys.exit(0 if (a['p'],a['sim_steps'],a['ci_high'])==(b['p'],b['sim_steps'],b['ci_high']) else 1)\""
done
"$bin" compare threshold=8 threshold=10 --system walk1d --method mc --steps 20000 --out "$tmp/c.png" --table "$tmp/c.md" > "$tmp/c.txt" 2>&1
check "compare: chart" "[ -s '$tmp/c.png' ]"
check "compare: table rows" "[ \$(grep -c '^| threshold=' '$tmp/c.md') -eq 2 ]"
check "compare: the lower threshold fails more" "python3 -c \"
import sys
rows=[l.split('|') for l in open('$tmp/c.md') if l.startswith('| threshold=')]
sys.exit(0 if float(rows[0][2]) > float(rows[1][2]) else 1)\""
"$bin" estimate --system walk1d --set threshold=20 --method is --steps 30000 --repeat 3 --exact --json > "$tmp/r.json" 2>/dev/null
check "repeat: study keys" "python3 -c \"import json,sys; d=json.load(open('$tmp/r.json')); sys.exit(0 if d['repeat']==3 and 'relative_rmse' in d and 'coverage' in d else 1)\""

# Marginal by default: a reset seed per episode (JSON reset_seed null), over layouts with
# --layouts; --reset-seed conditions on one. Splitting's runs fixed by --runs.
"$bin" estimate --scenario maze --layouts 2 --method mc --steps 360 --threads 2 --json > "$tmp/lay.json" 2>/dev/null
check "layouts: two layouts, marginal, said so" "python3 -c \"import json,sys; d=json.load(open('$tmp/lay.json')); sys.exit(0 if d['layouts']==['maze:1','maze:2'] and d['reset_seed'] is None and 'over 2 systems' in d['probability_of'] and 'per episode' in d['probability_of'] and sum(s['starts'] for s in d['by_system'])==d['episodes'] else 1)\""
"$bin" estimate --scenario maze:2-3 --method mc --steps 180 --threads 2 --json > "$tmp/range.json" 2>/dev/null
check "layouts: a seed range" "python3 -c \"import json,sys; d=json.load(open('$tmp/range.json')); sys.exit(0 if d['layouts']==['maze:2','maze:3'] else 1)\""
"$bin" estimate --system walk1d --method mc --steps 3000 --reset-seed 3 --json > "$tmp/cond.json" 2>/dev/null
check "--reset-seed: conditional, said so" "python3 -c \"import json,sys; d=json.load(open('$tmp/cond.json')); sys.exit(0 if d['reset_seed']==3 and 'given the system' in d['probability_of'] else 1)\""
"$bin" estimate --system walk1d --method ams --runs 3 --steps 1 --json > "$tmp/runs.json" 2>"$tmp/runs.err"
check "--runs: that many splitting runs, no pilot" "python3 -c \"import json,sys; d=json.load(open('$tmp/runs.json')); sys.exit(0 if d['splitting']['runs']==3 and d['splitting']['pilot_runs']==0 and d['splitting']['interval']=='bootstrap-t over runs' else 1)\""
check "--runs: few runs are warned of" "grep -q 'only 3 splitting runs' '$tmp/runs.err'"
for bad in "--scenario cave:5-2" "--scenario cave:1-x" "--scenario cave:1-3 --layouts 2" "--system walk1d --layouts 2" "--system walk1d --runs 2"; do
  "$bin" estimate $bad --steps 10 >/dev/null 2>"$tmp/bad.err"
  check "bad: $bad exits 2 with one line" "[ $? -eq 2 ] && [ \$(wc -l < '$tmp/bad.err') -eq 1 ]"
done

# Checkpoints: kill -9 at a checkpoint, then --resume, ends where a straight run ends, whatever
# the threads; so does Ctrl-C then --resume; a finished checkpoint resumed gives it again.
walk=(--system walk1d --set threshold=12 --set horizon=40)
# Budgets of about a second each (the kill comes a tenth of a second in).
declare -A budget=([mc]=10000000 [is]=6000000 [ams]=4000000)
for m in mc is ams; do
  "$bin" estimate "${walk[@]}" --method $m --steps ${budget[$m]} --seed 3 --threads 2 --json >"$tmp/ck-$m-straight.json" 2>/dev/null
  "$bin" estimate "${walk[@]}" --method $m --steps ${budget[$m]} --seed 3 --threads 2 --checkpoint "$tmp/ck-$m.jsonl" --checkpoint-every 0.05 \
    >/dev/null 2>&1 &
  pid=$!
  wait_until 30 "[ -s '$tmp/ck-$m.jsonl' ] && [ \$(wc -l < '$tmp/ck-$m.jsonl') -ge 2 ]" || bad "$m: no checkpoint with records within 30 s"
  kill -9 "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  check "$m: after kill -9 the checkpoint is whole and not complete" "head -1 '$tmp/ck-$m.jsonl' | grep -q '\"complete\":false'"
  "$bin" estimate --resume "$tmp/ck-$m.jsonl" --threads 1 --json >"$tmp/ck-$m-resumed.json" 2>"$tmp/ck-$m.err"
  check "$m: resume exits 0" "[ $? -eq 0 ]" || cat "$tmp/ck-$m.err"
  check "$m: kill -9, then resume on 1 thread: the straight estimate" "[ \"\$(figures '$tmp/ck-$m-straight.json')\" = \"\$(figures '$tmp/ck-$m-resumed.json')\" ]"
  check "$m: the resumed checkpoint is complete" "head -1 '$tmp/ck-$m.jsonl' | grep -q '\"complete\":true'"
  check "$m: no temporary file left" "! ls -A '$tmp' | grep -q '^\.ck-$m.jsonl.tmp'"
done
"$bin" estimate --resume "$tmp/ck-mc.jsonl" --json >"$tmp/ck-again.json" 2>/dev/null
check "a finished checkpoint resumed: the same estimate" "[ \"\$(figures '$tmp/ck-mc-straight.json')\" = \"\$(figures '$tmp/ck-again.json')\" ]"
"$bin" estimate "${walk[@]}" --method mc --steps 100000000000 --threads 2 --checkpoint "$tmp/ck-int.jsonl" --json >"$tmp/ck-int.json" 2>"$tmp/ck-int.err" &
pid=$!
wait_until 30 "[ -s '$tmp/ck-int.jsonl' ]" || bad "no checkpoint within 30 s"
sleep 0.5
interrupt "$pid"
check "Ctrl-C with a checkpoint: exit 130" "[ $? -eq 130 ]"
check "Ctrl-C with a checkpoint: it says how to resume" "grep -q -- '--resume' '$tmp/ck-int.err'"
check "Ctrl-C with a checkpoint: the checkpoint holds the episodes done" "python3 -c \"
import json,sys
d=json.load(open('$tmp/ck-int.json')); h=json.loads(open('$tmp/ck-int.jsonl').readline())
sys.exit(0 if not h['complete'] and h['stages'][0]['records'] >= d['episodes'] > 0 else 1)\""
expect_error "resume with --method" "--method" -- estimate --resume "$tmp/ck-mc.jsonl" --method is
expect_error "resume with --set" "--set" -- estimate --resume "$tmp/ck-mc.jsonl" --set threshold=3
expect_error "resume of no file" "nothing.jsonl" -- estimate --resume "$tmp/nothing.jsonl"
expect_error "resume of a case file" "format" -- estimate --resume "$tmp/ck-mc-straight.json"
expect_error "a checkpoint there already" "--resume" -- estimate "${walk[@]}" --steps 100 --checkpoint "$tmp/ck-mc.jsonl"
expect_error "a checkpoint with --repeat" "--repeat" -- estimate "${walk[@]}" --steps 100 --repeat 2 --checkpoint "$tmp/new.jsonl"
expect_error "a checkpoint where nothing can be written" "/sys/kernel" -- estimate "${walk[@]}" --steps 100 --checkpoint /sys/kernel/ck.jsonl
expect_error "bad --checkpoint-every" "--checkpoint-every" -- estimate "${walk[@]}" --steps 100 --checkpoint "$tmp/new.jsonl" --checkpoint-every 0

# Ctrl-C: exit 130, and the estimate over the episodes finished, said to be interrupted.
"$bin" estimate --system walk1d --set threshold=20 --method mc --steps 100000000000 --threads 2 --json >"$tmp/int.json" 2>"$tmp/int.err" &
pid=$!
sleep 1
interrupt "$pid"
check "Ctrl-C: exit 130" "[ $? -eq 130 ]"
check "Ctrl-C: an interrupted estimate over what was done" "python3 -c \"import json,sys; d=json.load(open('$tmp/int.json')); sys.exit(0 if d['interrupted'] and 0 < d['sim_steps'] < d['budget']['sim_steps'] and d['episodes'] > 0 and d['ci_high'] > 0 else 1)\""
check "Ctrl-C: a warning says so" "grep -q 'warning: interrupted' '$tmp/int.err'"
finish
