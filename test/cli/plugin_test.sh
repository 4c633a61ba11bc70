#!/usr/bin/env bash
# User systems through plugins (ast/plugin.h, docs/AST.md "Plugins"): the example's ring walk
# loaded with --plugin by every command that takes --system or reads cases, its parameters set
# with --set and a configuration file, its cases replayed with the same plugin; and the plugins
# a loader must refuse, each with one line and exit 2.
# Arguments: mldm-ast, the directory of the plugins built by test/CMakeLists.txt.
set -u
bin="$1" dir="$2"
source "$(dirname "$0")/lib.sh"
ring="$dir/libplugin_ring_walk.so"
walk=(--plugin "$ring" --system ring_walk)

# stress: CEM finds the ring's most likely escape, within 0.1 of the exact -17.29.
"$bin" stress "${walk[@]}" --solver cem --steps 30000 --out "$tmp/cem" --json >"$tmp/cem.json" 2>"$tmp/cem.err"
check "stress --solver cem ran" "[ $? -eq 0 ]"
check "cem: within 0.1 of the exact optimum" "python3 -c \"import json,sys; d=json.load(open('$tmp/cem.json')); sys.exit(0 if abs(d['best_log_likelihood'] + 17.2906) < 0.1 else 1)\""
# Without --solver, the one the plugin names (cem for the ring walk).
"$bin" stress "${walk[@]}" --steps 2000 --out "$tmp/default" --json >"$tmp/default.json" 2>/dev/null
check "stress: the plugin's default solver" "python3 -c \"import json,sys; sys.exit(0 if json.load(open('$tmp/default.json'))['solver'] == 'cem' else 1)\""
# MCTS too, and each case replays with the same plugin, and only with it.
"$bin" stress "${walk[@]}" --solver mcts --steps 20000 --out "$tmp/mcts" --json >"$tmp/mcts.json" 2>/dev/null
check "stress --solver mcts ran" "[ $? -eq 0 ]"
case1=$(ls "$tmp/mcts"/case-001-*.json 2>/dev/null | head -1)
check "mcts found a case" "[ -n '$case1' ]"
check "the case names the plugin's system" "python3 -c \"import json,sys; d=json.load(open('$case1')); sys.exit(0 if d['system'] == 'ring_walk' and d['configuration'] == {'radius': 9.0, 'horizon': 12, 'sigma': 1.0} else 1)\""
"$bin" replay --plugin "$ring" "$case1" >"$tmp/replay.out"
check "replay with the plugin reproduces the case" "[ $? -eq 0 ]"
n=0
for c in "$tmp"/cem/case-*.json; do "$bin" replay --plugin "$ring" "$c" >/dev/null || n=$((n + 1)); done
check "every cem case replays" "[ $n -eq 0 ]"
expect_error "replay without the plugin" "--plugin" -- replay "$case1"
# render draws a plugin's case as its distance to failure along the episode.
"$bin" render --plugin "$ring" "$case1" --out "$tmp/case1.png" >/dev/null
check "render a plugin's case" "[ $? -eq 0 ] && [ -s '$tmp/case1.png' ]"
# A changed fingerprint is caught: the same actions on a wider ring do not escape.
python3 -c "import json; d=json.load(open('$case1')); d['configuration']['radius']=30.0; json.dump(d, open('$tmp/wider.json','w'))"
"$bin" replay --plugin "$ring" "$tmp/wider.json" >"$tmp/wider.out" 2>&1
check "replay of a changed system differs (exit 1)" "[ $? -eq 1 ]"

# --set and configuration files take the plugin's keys; bad ones name the key.
"$bin" stress "${walk[@]}" --set radius=4 --set horizon=6 --solver cem --steps 20000 --out "$tmp/r4" --json >"$tmp/r4.json" 2>/dev/null
check "--set radius=4: the optimum of a radius-4 ring (-7.68 at T = 2)" "python3 -c \"import json,sys; d=json.load(open('$tmp/r4.json')); sys.exit(0 if abs(d['best_log_likelihood'] + 7.6758) < 0.1 else 1)\""
printf '{"format": "mldm-ast/config@1", "radius": 5, "ast": {"top_k": 3}}\n' >"$tmp/ring-config.json"
"$bin" stress "${walk[@]}" --config "$tmp/ring-config.json" --solver cem --steps 20000 --out "$tmp/cfg" --json >"$tmp/cfg.json" 2>/dev/null
check "a configuration file with the plugin's and the solver's keys" "python3 -c \"import json,sys; d=json.load(open('$tmp/cfg.json')); c=json.load(open(sorted(d['cases'])[0])); sys.exit(0 if c['configuration']['radius'] == 5.0 and len(d['cases']) <= 3 else 1)\""
expect_error "an unknown key of the plugin" "radios" -- stress "${walk[@]}" --set radios=3 --steps 100 --out "$tmp/x"
expect_error "a key out of its range" "radius" -- stress "${walk[@]}" --set radius=-1 --steps 100 --out "$tmp/x"
expect_error "--scenario with a plugin system" "--scenario" -- stress "${walk[@]}" --scenario maze --steps 100 --out "$tmp/x"

# search: a campaign on the plugin's system, its clusters' cases replaying.
"$bin" search "${walk[@]}" --iterations 2000 --tree-iterations 500 --threads 2 --out "$tmp/camp" --json >"$tmp/camp.json" 2>/dev/null
check "search ran" "[ $? -eq 0 ] && [ -f '$tmp/camp/report.md' ]"
check "the report places a plugin's failures by their step" "grep -q '^| 1 | escape | step [0-9]* |' '$tmp/camp/report.md'"
best=$(ls "$tmp"/camp/cases/*.json 2>/dev/null | head -1)
check "search kept cases" "[ -n '$best' ]"
"$bin" replay --plugin "$ring" "$best" >/dev/null
check "a campaign's case replays" "[ $? -eq 0 ]"
# ... and resumes with the plugin given again.
"$bin" search --plugin "$ring" --resume "$tmp/camp" --json >/dev/null 2>&1
check "search --resume with the plugin" "[ $? -eq 0 ]"

# estimate: P(escape) within 12 steps of a radius-9 ring, by Monte Carlo and splitting. The
# exact value is 0.0446 (a 24-million-episode reference, issue 18); each interval must hold it.
for m in mc ams; do
  "$bin" estimate "${walk[@]}" --method $m --steps 600000 --seed 3 --json >"$tmp/est-$m.json" 2>/dev/null
  check "estimate --method $m ran" "[ $? -eq 0 ]"
  check "estimate --method $m: the interval holds 0.0447" "python3 -c \"import json,sys; d=json.load(open('$tmp/est-$m.json')); sys.exit(0 if d['ci_low'] <= 0.04467 <= d['ci_high'] and d['system'] == 'ring_walk' else 1)\""
done
# compare: configurations of the plugin's parameters.
"$bin" compare radius=8 radius=10 "${walk[@]}" --method mc --steps 100000 --out "$tmp/cmp.png" --json >"$tmp/cmp.json" 2>/dev/null
check "compare over the plugin's parameters" "[ $? -eq 0 ] && [ -s '$tmp/cmp.png' ]"
check "compare: a wider ring is safer" "python3 -c \"import json,sys; d=json.load(open('$tmp/cmp.json')); r=d['estimates']; sys.exit(0 if r[0]['p'] > r[1]['p'] else 1)\""
# stress-compare: solvers on the plugin's system.
"$bin" stress-compare "${walk[@]}" --solvers mcts,cem --seeds 1,2 --steps 5000 --out "$tmp/sc.png" >/dev/null 2>&1
check "stress-compare" "[ $? -eq 0 ] && [ -s '$tmp/sc.png' ]"
# regress: a suite holding a plugin's case.
"$bin" regress --plugin "$ring" add "$case1" --dir "$tmp/suite" >/dev/null 2>&1
check "regress add" "[ $? -eq 0 ]"
"$bin" regress --plugin "$ring" run --dir "$tmp/suite" >/dev/null 2>&1
check "regress run" "[ $? -eq 0 ]"
"$bin" regress check "$(ls "$tmp"/suite/*.json | head -1)" --plugin "$ring" >/dev/null 2>&1
check "regress check, --plugin after the case" "[ $? -eq 0 ]"

# Plugins that must be refused: one line naming --plugin and the file, exit 2.
expect_error "a missing plugin" "no such file" -- stress --plugin "$dir/libnone.so" --system ring_walk --out "$tmp/x"
expect_error "the wrong version" "interface version" -- stress --plugin "$dir/libplugin_wrong_version.so" --system x --out "$tmp/x"
expect_error "a plugin that registers nothing" "registers no system" -- estimate --plugin "$dir/libplugin_registers_nothing.so" --system x
expect_error "a library that is not a plugin" "not an mldm-ast plugin" -- replay --plugin "$dir/libplugin_not_a_plugin.so" "$case1"
expect_error "a system named as a built-in one" "built-in" -- stress --plugin "$dir/libplugin_clashing_name.so" --system walk1d --out "$tmp/x"
expect_error "a plugin key in the solver's namespace" "ast.top_k" -- stress --plugin "$dir/libplugin_bad_keys.so" --system bad_keys --out "$tmp/x"
echo "not a library" >"$tmp/garbage.so"
expect_error "a file that is not a library" "cannot be loaded" -- stress --plugin "$tmp/garbage.so" --system x --out "$tmp/x"
expect_error "a system no plugin registers" "ring_walk" -- stress --plugin "$ring" --system ring_wlak --out "$tmp/x"
finish
