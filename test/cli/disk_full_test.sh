#!/usr/bin/env bash
# A full disk (docs/RELIABILITY.md): a campaign, and an estimate with a checkpoint, whose
# output disk (a small tmpfs) fills while they run (a file is written to fill it once their
# first checkpoint is there) stop with one line naming the file and "No space left on device"
# (exit 2), leave no temporary file, and keep their last good checkpoint: copied to a disk with
# room, it resumes to the result of an uninterrupted run. Needs root (to mount the tmpfs):
# otherwise the test is skipped (exit 77).
set -u
bin="$1"
source "$(dirname "$0")/lib.sh"
mnt="$tmp/small"
mkdir -p "$mnt"
if [ "$(id -u)" != 0 ] || ! mount -t tmpfs -o size=16m tmpfs "$mnt" 2>/dev/null; then
  echo "skipped: mounting a small tmpfs needs root"
  exit 77
fi
trap 'umount "$mnt" 2>/dev/null; rm -rf "$tmp"' EXIT

full_stop() {  # full_stop what: the last command's stderr (in $tmp/err) ends in one error line about the full disk
  local last
  last=$(tr '\r' '\n' <"$tmp/err" | grep -v '^$' | tail -1)
  check "$1: the last line names the file and the full disk" "echo '$last' | grep -q '^mldm-ast: $mnt/.*No space left on device'"
  check "$1: exactly one error line" "[ \$(tr '\r' '\n' <'$tmp/err' | grep -c '^mldm-ast: ') -eq 1 ]"
  check "$1: no temporary file left" "! find '$mnt' -name '.*.tmp.*' | grep -q ."
}

# fill_when CONDITION: once it holds, the disk is filled (the command runs on).
fill_when() {
  wait_until 30 "$1" || bad "not there within 30 s: $1"
  dd if=/dev/zero of="$mnt/filler" bs=64k 2>/dev/null
}

# A campaign of seconds: the disk fills once its checkpoint lists a case.
walk=(--system walk1d --set threshold=8 --set horizon=20 --iterations 2000000 --tree-iterations 10000 --seed 7 --threads 2)
"$bin" search "${walk[@]}" --checkpoint-every 0.1 --out "$mnt/c" >/dev/null 2>"$tmp/err" &
pid=$!
fill_when "grep -q '\"file\":' '$mnt/c/checkpoint.json' 2>/dev/null"
wait "$pid"
check "search on a full disk: exit 2" "[ $? -eq 2 ]"
full_stop "search"
check "search: the last good checkpoint is whole" "python3 -c \"import json; json.load(open('$mnt/c/checkpoint.json'))\""
python3 - "$mnt/c" <<'PY' >"$tmp/listed" || bad "search: the checkpoint lists a case that is not there"
import json, os, sys
for c in json.load(open(sys.argv[1] + "/checkpoint.json"))["cases"]:
    p = os.path.join(sys.argv[1], c["file"])
    if not os.path.exists(p): sys.exit(1)
    print(p)
PY
while read -r c; do "$bin" replay "$c" >/dev/null 2>&1 && ok || bad "search: listed case $c does not replay"; done <"$tmp/listed"
cp -r "$mnt/c" "$tmp/c"
"$bin" search --resume "$tmp/c" >/dev/null 2>&1 && ok || bad "search: the kept checkpoint does not resume"
"$bin" search "${walk[@]}" --out "$tmp/straight" >/dev/null 2>&1
check "search: resumed elsewhere, the cases of an uninterrupted run" "diff -r '$tmp/straight/cases' '$tmp/c/cases' >/dev/null"
rm -rf "$mnt/c" "$mnt/filler"

# An estimate: the disk fills once its checkpoint holds records.
est=(--system walk1d --set threshold=12 --set horizon=40 --method ams --seed 3 --steps 8000000)
"$bin" estimate "${est[@]}" --checkpoint "$mnt/e.jsonl" --checkpoint-every 0.05 --json >/dev/null 2>"$tmp/err" &
pid=$!
fill_when "[ -s '$mnt/e.jsonl' ] && [ \$(wc -l < '$mnt/e.jsonl') -ge 2 ]"
wait "$pid"
check "estimate on a full disk: exit 2" "[ $? -eq 2 ]"
full_stop "estimate"
check "estimate: the last good checkpoint is whole and incomplete" "head -1 '$mnt/e.jsonl' | grep -q '\"complete\":false'"
cp "$mnt/e.jsonl" "$tmp/e.jsonl"
n=$(python3 -c "import json; print(sum(s['records'] for s in json.loads(open('$tmp/e.jsonl').readline())['stages']))")
check "estimate: the kept checkpoint holds splitting runs" "[ '$n' -gt 0 ]"
"$bin" estimate --resume "$tmp/e.jsonl" --json >"$tmp/resumed.json" 2>/dev/null && ok || bad "estimate: the kept checkpoint does not resume"
"$bin" estimate "${est[@]}" --json >"$tmp/straight.json" 2>/dev/null
figures() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); [d.pop(k, None) for k in ('wall_seconds','processes','checkpoint')]; print(json.dumps(d, sort_keys=True))" "$1"; }
check "estimate: resumed elsewhere, the uninterrupted estimate" "[ \"\$(figures '$tmp/straight.json')\" = \"\$(figures '$tmp/resumed.json')\" ]"
finish
