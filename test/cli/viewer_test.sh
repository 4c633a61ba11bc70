#!/usr/bin/env bash
# The episode viewer in a real browser (headless Chromium, docs/USAGE.md "Watching a failure"):
# `view` writes a page of a few MB at most that loads with no script error; moving the time
# changes what the map shows (screenshots at two times); the decision panel shows the recorded
# values of a chosen planning cycle; a search's report.html sorts and filters its clusters.
# Without Chromium the test fails with the command that installs it.
set -u
bin="$1"
src="$2"
source "$(dirname "$0")/lib.sh"
check_py="$(dirname "$0")/viewer_check.py"

browser=""
for b in chromium chromium-browser google-chrome; do
  if command -v "$b" >/dev/null 2>&1; then browser=$b; break; fi
done
if [ -z "$browser" ]; then
  bad "no Chromium: install it with 'make deps' (or: sudo apt-get install chromium)"
  finish
fi
# --no-sandbox: the test may run as root in a container.
run_browser() { timeout 120 "$browser" --headless --no-sandbox --disable-gpu --hide-scrollbars --no-first-run \
  --user-data-dir="$tmp/profile" --virtual-time-budget=4000 "$@" 2>/dev/null; }

case_file="$src/results/regression/maze-mldm-collision-a2c471c09e175a67.json"
"$bin" view "$case_file" --out "$tmp/case.html" >/dev/null 2>"$tmp/view.err"
check "view writes the page" '[ $? -eq 0 ] && [ -s "$tmp/case.html" ]'
size=$(stat -c %s "$tmp/case.html")
check "the page of a 128 s episode is under 3 MB ($size bytes)" '[ "$size" -lt 3000000 ]'
check "the page needs no network" '! grep -qE "(src|href)=\"https?://" "$tmp/case.html"'

run_browser --dump-dom "file://$tmp/case.html#t=20" >"$tmp/dom20.html"
check "the page loads and runs" 'grep -q "data-ready=\"1\"" "$tmp/dom20.html"'
check "no script error" '! grep -q "data-error=" "$tmp/dom20.html"'
check "the page shows the time asked for" 'grep -q "data-time=\"20.0\"" "$tmp/dom20.html"'

# Two times, two pictures of the map (the box below the header, left of the side panel).
run_browser --window-size=1400,1000 --screenshot="$tmp/t10.png" "file://$tmp/case.html#t=10" >/dev/null
run_browser --window-size=1400,1000 --screenshot="$tmp/t120.png" "file://$tmp/case.html#t=120" >/dev/null
check "screenshots written" '[ -s "$tmp/t10.png" ] && [ -s "$tmp/t120.png" ]'
changed=$(python3 "$check_py" diff "$tmp/t10.png" "$tmp/t120.png" 20 120 1000 990)
check "the map changes between 10 s and 120 s ($changed pixels)" '[ "${changed:-0}" -gt 2000 ]'
run_browser --window-size=1400,1000 --screenshot="$tmp/t120b.png" "file://$tmp/case.html#t=120" >/dev/null
same=$(python3 "$check_py" diff "$tmp/t120.png" "$tmp/t120b.png" 20 120 1000 990)
check "the same time draws the same map ($same pixels differ)" '[ "${same:-1}" -eq 0 ]'

# The decision panel at planning cycles 5 and 60 shows what was recorded.
for k in 5 60; do
  run_browser --dump-dom "file://$tmp/case.html#cycle=$k" >"$tmp/cycle$k.html"
  out=$(python3 "$check_py" panel "$tmp/cycle$k.html" "$tmp/case.html" $k)
  check "cycle $k: the panel shows the recorded U, h, J, D, P and reason ($out)" '[ $? -eq 0 ] && grep -q "data-cycle=\"$((k - 1))\"" "$tmp/cycle$k.html"'
done

# A search's report.html: a row per cluster, sorted and filtered through the page.
"$bin" search --scenario maze:3 --planner mldm --solver mcts --iterations 60 --tree-iterations 20 --seed 1 --threads 2 \
  --set stress.horizon_s=60 --set stress.stuck_window_s=10 --out "$tmp/se" >/dev/null 2>&1
check "search writes report.html" '[ -s "$tmp/se/report.html" ] && grep -q "report.html" "$tmp/se/report.md"'
nclusters=$(python3 -c "import json; print(len(json.load(open('$tmp/se/report.json'))['clusters']))")
run_browser --dump-dom "file://$tmp/se/report.html#sort=count&desc=1" >"$tmp/report.html"
check "report.html loads with no error" 'grep -q "data-ready=\"1\"" "$tmp/report.html" && ! grep -q "data-error=" "$tmp/report.html"'
python3 "$check_py" rows "$tmp/report.html" >"$tmp/rows.txt"
check "a row per cluster ($nclusters)" '[ "$(wc -l <"$tmp/rows.txt")" -eq "$nclusters" ]'
want=$(python3 -c "
import json; c = json.load(open('$tmp/se/report.json'))['clusters']
print(' '.join(str(i + 1) for i in sorted(range(len(c)), key=lambda i: -c[i]['count'])))")
got=$(awk '{print $2}' "$tmp/rows.txt" | tr '\n' ' ' | sed 's/ $//')
check "sorted by count, most first ($got; want $want)" '[ "$got" = "$want" ]'
kind=$(awk 'NR == 1 {print $1}' "$tmp/rows.txt")
run_browser --dump-dom "file://$tmp/se/report.html#kind=$kind" >"$tmp/report-kind.html"
python3 "$check_py" rows "$tmp/report-kind.html" >"$tmp/rows-kind.txt"
check "filtered by kind $kind" '[ -s "$tmp/rows-kind.txt" ] && ! grep -qv "^$kind " "$tmp/rows-kind.txt"'
run_browser --dump-dom "file://$tmp/se/report.html#kind=nothing-such" >"$tmp/report-none.html"
python3 "$check_py" rows "$tmp/report-none.html" >"$tmp/rows-none.txt"
check "a kind with no cluster shows no row" '[ ! -s "$tmp/rows-none.txt" ]'

"$bin" stress --system walk1d --solver random --iterations 300 --seed 1 --out "$tmp/walk" >/dev/null 2>&1
walk_case=$(ls "$tmp/walk"/case-*.json | head -1)
expect_error "view of a walk1d case" "the viewer plays robot cases only" -- view "$walk_case" --out "$tmp/w.html"
check "no page written for it" '[ ! -e "$tmp/w.html" ]'
expect_error "view of no case" "none.json" -- view "$tmp/none.json" --out "$tmp/w.html"
finish
