#!/usr/bin/env python3
"""The compile flags that keep results the same across builds (docs/RELIABILITY.md,
"Determinism across builds"): every compile command of the project's own sources has
-ffp-contract=off (no fused multiply-add, which would round a*b+c once instead of twice), and
none asks for arithmetic that may be reordered or approximated (-ffast-math, -Ofast,
-funsafe-math-optimizations, -fassociative-math, -freciprocal-math) or for instructions of one
machine (-march, -mfma), which would make results depend on the optimizer or the CPU.

    determinism_flags.py BUILD/compile_commands.json SOURCE_DIR
"""
import json
import os
import shlex
import sys

FORBIDDEN = ("-ffast-math", "-Ofast", "-funsafe-math-optimizations", "-fassociative-math", "-freciprocal-math", "-mfma")

commands = json.load(open(sys.argv[1]))
source = os.path.realpath(sys.argv[2])
checked, problems = 0, []
for c in commands:
    f = os.path.realpath(os.path.join(c["directory"], c["file"]))
    if not f.startswith(source + os.sep) or "/test/fuzz/" in f:
        continue
    args = c["arguments"] if "arguments" in c else shlex.split(c["command"])
    checked += 1
    if "-ffp-contract=off" not in args:
        problems.append("%s: no -ffp-contract=off" % f)
    for a in args:
        if a in FORBIDDEN or a.startswith("-march="):
            problems.append("%s: %s" % (f, a))
if checked < 50:
    problems.append("only %d compile commands of the project's sources in %s" % (checked, sys.argv[1]))
for p in problems[:20]:
    print("FAIL: " + p)
print("%d compile commands checked, %d problems" % (checked, len(problems)))
sys.exit(1 if problems else 0)
