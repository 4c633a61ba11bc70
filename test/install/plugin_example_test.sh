#!/usr/bin/env bash
# A user's plugin against the installed package: install into a prefix under the build tree,
# build examples/plugin against it alone (find_package(mldm_ast), mldm::ast, the compiler's
# default C++ standard), and run it with the installed mldm-ast: a search that finds the ring
# walk's exact most likely failure, and a replay of its case.
# Arguments: cmake, the build tree, the source tree, the C++ compiler, extra compile flags.
set -eu
cmake="$1" build="$2" src="$3" cxx="$4" flags="${5:-}"
work="$build/install-plugin-test"
rm -rf "$work"
mkdir -p "$work"
"$cmake" --install "$build" --prefix "$work/prefix" >"$work/install.log"
[ -x "$work/prefix/bin/mldm-ast" ] || { echo "FAIL: mldm-ast is not installed"; exit 1; }
[ -f "$work/prefix/include/ast/plugin.h" ] || { echo "FAIL: ast/plugin.h is not installed"; exit 1; }
"$cmake" -S "$src/examples/plugin" -B "$work/plugin" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_MODULE_LINKER_FLAGS="$flags" >"$work/configure.log" \
  || { cat "$work/configure.log"; exit 1; }
"$cmake" --build "$work/plugin" -j 2 >"$work/build.log" || { cat "$work/build.log"; exit 1; }
lib="$work/plugin/libring_walk.so"
[ -f "$lib" ] || { echo "FAIL: no $lib"; exit 1; }
# Only the two entry points are exported: no function of the plugin's or of the package's.
exported=$(nm -D --defined-only "$lib" | awk '$2 == "T" || $2 == "W" {print $3}' | sort | tr '\n' ' ')
[ "$exported" = "mldm_ast_plugin_abi_version mldm_ast_plugin_register " ] || { echo "FAIL: exported: $exported"; exit 1; }
mldm="$work/prefix/bin/mldm-ast"
"$mldm" stress --plugin "$lib" --system ring_walk --solver cem --steps 30000 --out "$work/found" --json >"$work/found.json"
python3 - "$work/found.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
best = d["best_log_likelihood"]
if abs(best + 17.2906) > 0.1:
    sys.exit(f"FAIL: best log-likelihood {best}, the exact optimum is -17.29")
print(f"cem on the installed plugin: best log-likelihood {best:.3f} (exact -17.291)")
PY
case1=$(ls "$work"/found/case-001-*.json | head -1)
"$mldm" replay --plugin "$lib" "$case1"
echo "1 passed, 0 failed"
