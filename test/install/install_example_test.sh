#!/usr/bin/env bash
# The installed package works for a user: install into a prefix under the build tree, build
# examples/custom_simulation against it alone (find_package(mldm_ast)) with the compiler's default
# C++ standard, run it.
# Arguments: cmake, the build tree, the source tree, the C++ compiler, extra compile flags.
set -eu
cmake="$1" build="$2" src="$3" cxx="$4" flags="${5:-}"
work="$build/install-test"
rm -rf "$work"
mkdir -p "$work"
"$cmake" --install "$build" --prefix "$work/prefix" >"$work/install.log"
for t in base sim planner ast search; do
  grep -q "add_library(mldm::$t " "$work/prefix/lib/cmake/mldm_ast/mldm_astTargets.cmake" || { echo "FAIL: no mldm::$t"; exit 1; }
done
# The targets carry their C++ standard: the example sets none, so it builds with the
# compiler's default standard (C++17 for GCC 12) plus what the targets require.
n=$(grep -c 'INTERFACE_COMPILE_FEATURES "cxx_std_20"' "$work/prefix/lib/cmake/mldm_ast/mldm_astTargets.cmake")
[ "$n" -eq 5 ] || { echo "FAIL: $n of the 5 targets carry cxx_std_20"; exit 1; }
if grep -q CMAKE_CXX_STANDARD "$src/examples/custom_simulation/CMakeLists.txt"; then
  echo "FAIL: the example sets a C++ standard: it would not show that the targets carry theirs"
  exit 1
fi
# Nothing of the package may point back into the source or build tree.
if grep -rq -e "$src" -e "$build" "$work/prefix/lib/cmake/mldm_ast"; then
  echo "FAIL: the package refers to the source or build tree"
  exit 1
fi
"$cmake" -S "$src/examples/custom_simulation" -B "$work/example" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" >"$work/configure.log" \
  || { cat "$work/configure.log"; exit 1; }
"$cmake" --build "$work/example" -j 2 >"$work/build.log" || { cat "$work/build.log"; exit 1; }
# mldm::ast alone, for search and estimation: nothing of the robot is linked.
link=$(find "$work/example" -name link.txt | head -1)
if grep -qE 'libmldm_(sim|planner|search)|box2d|cairo|nlopt' "$link"; then
  echo "FAIL: the example links the robot stack: $(cat "$link")"
  exit 1
fi
out=$("$work/example/custom_simulation") || { echo "FAIL: the example exited with $?: $out"; exit 1; }
echo "$out"
for solver in mcts cem; do
  echo "$out" | grep -q "^$solver .*most likely: log-likelihood" || { echo "FAIL: $solver found no failure"; exit 1; }
done
echo "$out" | grep -q "^is .*P(collision) = " || { echo "FAIL: no estimate from mldm::ast alone"; exit 1; }
echo "1 passed, 0 failed"
