#!/usr/bin/env bash
# The installed package works for a user: install into a prefix under the build tree, then
# build against it alone (find_package(mldm_ast)), with the compiler's default C++ standard, and
# run: the complete minimal system of docs/AST.md (the exact text between its
# <!-- user-system:begin --> and <!-- user-system:end --> lines, which must be one ```cpp block
# of 40 to 60 lines), and examples/custom_simulation.
# Arguments: cmake, the build tree, the source tree, the C++ compiler, extra compile flags.
set -eu
cmake="$1" build="$2" src="$3" cxx="$4" flags="${5:-}"

# extract_user_system DOC OUT: writes the code of DOC's user-system block to OUT, or says what
# is wrong with the block and returns 1.
extract_user_system() {
  local doc="$1" out="$2" begin end first last lines
  [ -r "$doc" ] || { echo "FAIL: cannot read $doc"; return 1; }
  begin=$(grep -c -x '<!-- user-system:begin -->' "$doc" || true)
  end=$(grep -c -x '<!-- user-system:end -->' "$doc" || true)
  if [ "$begin" != 1 ] || [ "$end" != 1 ]; then
    echo "FAIL: $doc must hold one '<!-- user-system:begin -->' line and one '<!-- user-system:end -->' line (found $begin and $end)"
    return 1
  fi
  begin=$(grep -n -x '<!-- user-system:begin -->' "$doc" | cut -d: -f1)
  end=$(grep -n -x '<!-- user-system:end -->' "$doc" | cut -d: -f1)
  if [ "$end" -le $((begin + 2)) ]; then
    echo "FAIL: $doc: the user-system block (lines $begin to $end) holds no code block"
    return 1
  fi
  first=$(sed -n "$((begin + 1))p" "$doc")
  last=$(sed -n "$((end - 1))p" "$doc")
  if [ "$first" != '```cpp' ] || [ "$last" != '```' ]; then
    echo "FAIL: $doc: the user-system block (lines $begin to $end) must be exactly one fenced \`\`\`cpp block"
    return 1
  fi
  lines=$((end - begin - 3))
  if [ "$lines" -lt 40 ] || [ "$lines" -gt 60 ]; then
    echo "FAIL: $doc: the user system has $lines lines of code; it must have 40 to 60"
    return 1
  fi
  sed -n "$((begin + 2)),$((end - 2))p" "$doc" >"$out"
}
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

# The complete minimal system of docs/AST.md. The extraction refuses a block that is too short
# or unterminated (checked on edited copies of the file), then takes the real one.
user="$work/user-system"
mkdir -p "$user"
# A copy whose block keeps only its first 10 lines of code (and its fences).
awk '/^<!-- user-system:begin -->$/ { inside = 1; n = 0 } /^<!-- user-system:end -->$/ { inside = 0 }
     { if (inside && ++n > 12 && $0 != "```") next; print }' "$src/docs/AST.md" >"$user/short.md"
if extract_user_system "$user/short.md" "$user/short.cpp" >/dev/null; then
  echo "FAIL: a user-system block of fewer than 40 lines was accepted"
  exit 1
fi
grep -v -x '<!-- user-system:end -->' "$src/docs/AST.md" >"$user/unterminated.md"
if extract_user_system "$user/unterminated.md" "$user/unterminated.cpp" >/dev/null; then
  echo "FAIL: a user-system block without its end line was accepted"
  exit 1
fi
extract_user_system "$src/docs/AST.md" "$user/main.cpp" || exit 1
printf '%s\n' 'cmake_minimum_required(VERSION 3.25)' 'project(user_system LANGUAGES CXX)' \
  'find_package(mldm_ast REQUIRED)' 'add_executable(room main.cpp)' 'target_link_libraries(room PRIVATE mldm::ast)' \
  'target_compile_options(room PRIVATE -Wall -Wextra -ffp-contract=off)' >"$user/CMakeLists.txt"
"$cmake" -S "$user" -B "$user/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" >"$user/configure.log" 2>&1 \
  || { cat "$user/configure.log"; exit 1; }
"$cmake" --build "$user/build" >"$user/build.log" 2>&1 \
  || { echo "FAIL: the user system of docs/AST.md does not build:"; cat "$user/build.log"; exit 1; }
if grep -q "warning:" "$user/build.log"; then
  echo "FAIL: the user system of docs/AST.md builds with warnings:"
  cat "$user/build.log"
  exit 1
fi
link=$(find "$user/build" -name link.txt | head -1)
if grep -qE 'libmldm_(sim|planner|search)|box2d|cairo|nlopt' "$link"; then
  echo "FAIL: the user system of docs/AST.md links the robot stack: $(cat "$link")"
  exit 1
fi
out=$("$user/build/room") || { echo "FAIL: the user system of docs/AST.md exited with $?: $out"; exit 1; }
echo "docs/AST.md's user system: $out"
echo "$out" | grep -qE '^most likely failure: too_cold at minute [0-9]+, log-likelihood -[0-9]+\.[0-9]+, replays: yes$' \
  || { echo "FAIL: the user system of docs/AST.md found no failure that replays"; exit 1; }

out=$("$work/example/custom_simulation") || { echo "FAIL: the example exited with $?: $out"; exit 1; }
echo "$out"
for solver in mcts cem; do
  echo "$out" | grep -q "^$solver .*most likely: log-likelihood" || { echo "FAIL: $solver found no failure"; exit 1; }
done
echo "$out" | grep -q "^is .*P(collision) = " || { echo "FAIL: no estimate from mldm::ast alone"; exit 1; }
echo "2 passed (the user system of docs/AST.md, examples/custom_simulation), 0 failed"
