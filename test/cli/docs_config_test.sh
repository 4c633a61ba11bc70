#!/usr/bin/env bash
# docs/CONFIG.md's parameter table must be what the program prints: the docs stay true.
set -u
bin="$1"
doc="$2/docs/CONFIG.md"
table=$(sed -n '/^| key | default/,$p' "$doc")
if [ "$table" != "$("$bin" config --markdown)" ]; then
  echo "docs/CONFIG.md is out of date: regenerate its table with 'mldm-ast config --markdown'"
  diff <(echo "$table") <("$bin" config --markdown) | head -20
  echo "0 passed, 1 failed"
  exit 1
fi
echo "1 passed, 0 failed"
