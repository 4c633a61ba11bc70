#!/usr/bin/env bash
# estimate and compare on walk1d: the JSON keys, the estimate near the exact value, the same
# result with 1 and 2 threads, and compare's table and chart.
set -u
bin="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passed=0 fail=0
check() { if eval "$2"; then passed=$((passed + 1)); else echo "FAIL: $1"; fail=$((fail + 1)); fi; }

for m in mc is ams; do
  "$bin" estimate --system walk1d --method $m --budget 40000 --exact --threads 1 --json > "$tmp/$m-1.json" 2>/dev/null
  "$bin" estimate --system walk1d --method $m --budget 40000 --exact --threads 2 --json > "$tmp/$m-2.json" 2>/dev/null
  check "$m: keys" "python3 -c \"import json,sys; d=json.load(open('$tmp/$m-1.json')); sys.exit(0 if all(k in d for k in ['p','ci_low','ci_high','rel_error','sim_steps','by_kind']) else 1)\""
  check "$m: within 4 standard errors of the exact value" "python3 -c \"import json,sys; d=json.load(open('$tmp/$m-1.json')); sys.exit(0 if abs(d['p'] - d['exact']) <= 4 * d['std_error'] and d['ci_low'] <= d['p'] <= d['ci_high'] and d['sim_steps'] >= 40000 else 1)\""
  check "$m: threads do not matter" "python3 -c \"import json,sys; a=json.load(open('$tmp/$m-1.json')); b=json.load(open('$tmp/$m-2.json')); sys.exit(0 if (a['p'],a['sim_steps'],a['ci_high'])==(b['p'],b['sim_steps'],b['ci_high']) else 1)\""
done
"$bin" compare threshold=8 threshold=10 --system walk1d --method mc --budget 20000 --out "$tmp/c.png" --table "$tmp/c.md" > "$tmp/c.txt" 2>&1
check "compare: chart" "[ -s '$tmp/c.png' ]"
check "compare: table rows" "[ \$(grep -c '^| threshold=' '$tmp/c.md') -eq 2 ]"
check "compare: the lower threshold fails more" "python3 -c \"
import sys
rows=[l.split('|') for l in open('$tmp/c.md') if l.startswith('| threshold=')]
sys.exit(0 if float(rows[0][2]) > float(rows[1][2]) else 1)\""
"$bin" estimate --system walk1d --set threshold=20 --method is --budget 30000 --repeat 3 --exact --json > "$tmp/r.json" 2>/dev/null
check "repeat: study keys" "python3 -c \"import json,sys; d=json.load(open('$tmp/r.json')); sys.exit(0 if d['repeat']==3 and 'relative_rmse' in d and 'coverage' in d else 1)\""
echo "$passed passed, $fail failed"
[ "$fail" -eq 0 ]
