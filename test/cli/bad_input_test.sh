#!/usr/bin/env bash
# Bad input to the command line: one line on stderr naming the file/field/value, exit
# status 2, and nothing written.
set -u
bin="$1"
source "$(dirname "$0")/lib.sh"

# The commands below that would write, write $tmp/out.png or $tmp/out.log: bad input must not.
before_error() { rm -f "$tmp/out.png" "$tmp/out.log"; }
after_error() {
  if [ -e "$tmp/out.png" ] || [ -e "$tmp/out.log" ] || ls -A "$tmp" | grep -q '\.tmp\.'; then echo "a file was written"; return 1; fi
}

printf '{"format": "mldm-ast/scenario@1", "bounds": ' >"$tmp/malformed.json"
printf '{"format": "mldm-ast/scenario@1", "bounds": {"min": [0, 0], "max": [10, 10]}, "start": {"x": "five", "y": 5}}' >"$tmp/wrongtype.json"
printf '{"format": "mldm-ast/scenario@1", "bounds": {"min": [0, 0], "max": [10, 10]}, "start": {"x": 5, "y": 5}, "obstacles": [{"circle": {"center": [2, 2], "radius": 0}}]}' >"$tmp/zero.json"
printf '{"format": "mldm-ast/scenario@1", "generator": {"family": "volcano"}}' >"$tmp/gen.json"
printf '{"format": "mldm-ast/scenario@1", "generator": {"family": "maze", "params": {"rows": -4}}}' >"$tmp/param.json"
printf '{"format": "mldm-ast/scenario@1", "bounds": {"min": [0, 0], "max": [10, 10]}, "start": {"x": 5, "y": 5}, "rocks": []}' >"$tmp/unknown.json"
printf '{"format": "mldm-ast/scenario@1", "bounds": {"min": [0, 0], "max": [10, 10]}, "start": {"x": 5, "y": 5, "theta": NaN}}' >"$tmp/nan.json"
printf 'not a log\n' >"$tmp/bad.log"
printf '{"format": "mldm-ast/config@1", "planner": {"mldm": {"j_mux": 3}}}' >"$tmp/cfg-unknown.json"
printf '{"format": "mldm-ast/config@1", "planner": {"kino": {"steps": "eight"}}}' >"$tmp/cfg-type.json"
printf '{"planner": {}}' >"$tmp/cfg-noformat.json"

expect_error "missing file" "$tmp/none.json" -- explore --scenario "$tmp/none.json" --log "$tmp/out.log"
expect_error "malformed JSON" "malformed JSON" -- explore --scenario "$tmp/malformed.json" --log "$tmp/out.log"
expect_error "wrong type" "field 'start.x' = \"five\"" -- explore --scenario "$tmp/wrongtype.json" --log "$tmp/out.log"
expect_error "zero size" "field 'obstacles[0].circle.radius' = 0" -- explore --scenario "$tmp/zero.json" --log "$tmp/out.log"
expect_error "unknown generator" "field 'generator.family' = \"volcano\"" -- explore --scenario "$tmp/gen.json" --log "$tmp/out.log"
expect_error "bad generator parameter" "generator.params.rows" -- explore --scenario "$tmp/param.json" --log "$tmp/out.log"
expect_error "unknown field" "field 'rocks'" -- explore --scenario "$tmp/unknown.json" --log "$tmp/out.log"
expect_error "NaN in JSON" "malformed JSON" -- explore --scenario "$tmp/nan.json" --log "$tmp/out.log"
expect_error "unknown option" "--speed" -- explore --scenario maze --speed 3 --log "$tmp/out.log"
expect_error "negative minutes" "--minutes" -- explore --scenario maze --minutes -1 --log "$tmp/out.log"
expect_error "NaN minutes" "--minutes" -- explore --scenario maze --minutes nan --log "$tmp/out.log"
expect_error "negative seed" "--seed" -- explore --scenario maze --seed -5 --log "$tmp/out.log"
expect_error "unknown scenario seed" "maze:x" -- explore --scenario maze:x --log "$tmp/out.log"
expect_error "bad log" "$tmp/bad.log" -- render "$tmp/bad.log" --out "$tmp/out.png"
expect_error "bad picture type" "--out" -- render --scenario maze --out "$tmp/out.gif"
expect_error "no subcommand" "subcommand" --
expect_error "unknown planner" "--planner" -- explore --scenario maze --planner rrt --log "$tmp/out.log"
expect_error "unknown --set key" "planner.mldm.j_mux" -- explore --scenario maze --set planner.mldm.j_mux=3 --log "$tmp/out.log"
expect_error "out-of-range --set" "planner.local.discount' = 2" -- explore --scenario maze --set planner.local.discount=2 --log "$tmp/out.log"
expect_error "NaN --set" "planner.mldm.j_max" -- explore --scenario maze --set planner.mldm.j_max=nan --log "$tmp/out.log"
expect_error "malformed --set" "expected key=value" -- explore --scenario maze --set planner.mldm.j_max --log "$tmp/out.log"
expect_error "missing config" "$tmp/none-cfg.json" -- explore --scenario maze --config "$tmp/none-cfg.json" --log "$tmp/out.log"
expect_error "config unknown key" "field 'planner.mldm.j_mux'" -- explore --scenario maze --config "$tmp/cfg-unknown.json" --log "$tmp/out.log"
expect_error "config wrong type" "field 'planner.kino.steps' = \"eight\"" -- explore --scenario maze --config "$tmp/cfg-type.json" --log "$tmp/out.log"
expect_error "config without format" "field 'format'" -- explore --scenario maze --config "$tmp/cfg-noformat.json" --log "$tmp/out.log"
expect_error "bad region" "--region" -- render --scenario maze --region 5,5,1,1 --out "$tmp/out.png"
expect_error "evaluate: unknown planner" "--planners" -- evaluate --planners mldm,foo --out "$tmp/ev"
expect_error "evaluate: bad minutes" "--minutes" -- evaluate --minutes -1 --out "$tmp/ev"
expect_error "evaluate: bad scenario" "$tmp/none.json" -- evaluate --scenarios "$tmp/none.json" --out "$tmp/ev"
expect_error "evaluate: bad --set" "planner.mldm.j_mux" -- evaluate --set planner.mldm.j_mux=3 --out "$tmp/ev"
expect_error "estimate: bad method" "--method" -- estimate --system walk1d --method guess --steps 100
expect_error "estimate: zero budget" "--steps" -- estimate --system walk1d --method mc --steps 0
expect_error "estimate: zero budget, by the older name" "--steps" -- estimate --system walk1d --method mc --budget 0
expect_error "estimate: bad walk parameter" "threshold" -- estimate --system walk1d --set threshold=-3 --steps 100
expect_error "estimate: --exact on the robot" "--exact" -- estimate --scenario maze --method mc --steps 10 --exact
expect_error "compare: neither file nor key=value" "nonsense" -- compare nonsense --system walk1d --steps 100 --out "$tmp/c.png"
expect_error "compare: bad key" "planner.kind" -- compare planner.kind=teleport --scenario maze --steps 100 --out "$tmp/c.png"
# Found before any estimate runs (this one would take hours).
expect_error "compare: chart type" "must end in .png or .svg" -- compare threshold=8 --system walk1d --steps 100000000000 --out "$tmp/c.jpg"
expect_error "compare: table folder" "no such directory" -- compare threshold=8 --system walk1d --steps 100000000000 --out "$tmp/c.png" --table "$tmp/none/t.md"

# An output directory that cannot be written fails at once, before any search: sysfs lets no
# one create files, root included. (This robot campaign would take minutes.)
expect_error "search: read-only --out" "cannot write files there" -- search --scenario cave --planner mldm --iterations 1000 --out /sys/kernel
expect_error "stress: read-only --out" "cannot write files there" -- stress --scenario cave --planner mldm --iterations 1000 --out /sys/kernel
expect_error "evaluate: read-only --out" "cannot write files there" -- evaluate --seeds 1,2,3 --out /sys/kernel
expect_error "regress: read-only --dir" "cannot write files there" -- regress add "$(dirname "$0")/../../test/fuzz/corpus/regression/walk1d-crossing-8fa2de57ba9181be.json" --dir /sys/kernel

# --help works everywhere and exits 0.
for sub in "" explore render scenario config estimate compare; do
  if "$bin" $sub --help >/dev/null 2>&1; then ok; else bad "$sub --help"; fi
done

finish
