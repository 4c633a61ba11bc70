#!/usr/bin/env bash
# evaluate: a small run writes the table (one row per scenario and planner), the episodes JSON
# and one chart per scenario; the same run with one thread gives the same table.
set -u
bin="$1"
src="$2"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
room="$src/scenarios/examples/conformance-room.json"
run() { "$bin" evaluate --scenarios "$room" --planners mldm,hfe --seeds 1,2 --minutes 0.5 --out "$1" --threads "$2" >"$1.stdout" 2>"$1.stderr"; }
run "$tmp/a" 2 || { echo "FAIL: evaluate exited $?"; cat "$tmp/a.stderr"; fail=1; }
for f in table.md evaluation.json coverage-conformance-room.png; do
  [ -s "$tmp/a/$f" ] || { echo "FAIL: $f missing"; fail=1; }
done
rows=$(grep -c '^| conformance-room |' "$tmp/a/table.md")
[ "$rows" -eq 2 ] || { echo "FAIL: $rows table rows, expected 2"; cat "$tmp/a/table.md"; fail=1; }
grep -q '"format":"mldm-ast/evaluation@1"' <(tr -d ' \n' <"$tmp/a/evaluation.json") || { echo "FAIL: evaluation.json format"; fail=1; }
[ "$(grep -c '\] conformance-room' "$tmp/a.stderr")" -eq 4 ] || { echo "FAIL: expected 4 progress lines"; cat "$tmp/a.stderr"; fail=1; }
run "$tmp/b" 1 || { echo "FAIL: evaluate --threads 1 exited $?"; fail=1; }
cmp -s "$tmp/a/table.md" "$tmp/b/table.md" || { echo "FAIL: the table depends on the thread count"; diff "$tmp/a/table.md" "$tmp/b/table.md"; fail=1; }
if [ "$fail" -eq 0 ]; then echo "1 passed, 0 failed"; else echo "0 passed, 1 failed"; fi
exit "$fail"
