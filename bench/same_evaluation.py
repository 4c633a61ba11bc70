#!/usr/bin/env python3
"""Compares two evaluation.json files (mldm-ast evaluate) field by field, timing aside.

Usage: bench/same_evaluation.py REFERENCE.json NEW.json
Every field must be equal, numbers bit for bit (as JSON keeps them), except the episodes'
wall_seconds. Episodes are matched by (scenario, planner, seed). Exit status 1 on any difference.
"""
import json
import sys

TIMING = {"wall_seconds"}


def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items() if k not in TIMING}
    if isinstance(x, list):
        return [strip(v) for v in x]
    return x


def main():
    ref, new = (json.load(open(p)) for p in sys.argv[1:3])
    problems = []
    key = lambda e: (e["scenario"], e["planner"], e["seed"])
    ref_eps = {key(e): strip(e) for e in ref["episodes"]}
    new_eps = {key(e): strip(e) for e in new["episodes"]}
    if ref_eps.keys() != new_eps.keys():
        problems.append("different episodes: %s" % sorted(set(ref_eps) ^ set(new_eps)))
    for k in sorted(set(ref_eps) & set(new_eps)):
        if ref_eps[k] != new_eps[k]:
            fields = [f for f in ref_eps[k] if ref_eps[k].get(f) != new_eps[k].get(f)]
            problems.append("episode %s differs in %s" % (k, fields))
    for field in ref:
        if field != "episodes" and strip(ref[field]) != strip(new.get(field)):
            problems.append("field %s differs" % field)
    for p in problems:
        print(p)
    if not problems:
        print("identical: %d episodes and every other field (timing aside)" % len(ref_eps))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
