#!/usr/bin/env python3
"""Compares two evaluation.json files (mldm-ast evaluate) field by field, timing aside.

Usage: bench/same_evaluation.py REFERENCE.json NEW.json
Every field must be equal, numbers bit for bit (as JSON keeps them), except the episodes'
wall_seconds. Episodes are matched by (scenario, layout, planner, seed). Exit status 1 on any
difference; with --shared, only the fields both files have are compared (for a reference
written before fields were added).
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


def shared(a, b):
    if isinstance(a, dict) and isinstance(b, dict):
        keys = a.keys() & b.keys()
        return {k: shared(a[k], b[k])[0] for k in keys}, {k: shared(a[k], b[k])[1] for k in keys}
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        pairs = [shared(x, y) for x, y in zip(a, b)]
        return [p[0] for p in pairs], [p[1] for p in pairs]
    return a, b


def main():
    args = [a for a in sys.argv[1:] if a != "--shared"]
    ref, new = (json.load(open(p)) for p in args[:2])
    if "--shared" in sys.argv:
        ref_eps = {(e["scenario"], e.get("layout", 1), e["planner"], e["seed"]): e for e in ref["episodes"]}
        for e in new["episodes"]:
            k = (e["scenario"], e.get("layout", 1), e["planner"], e["seed"])
            if k in ref_eps:
                ref_eps[k], e2 = shared(ref_eps[k], e)
                e.clear()
                e.update(e2)
        ref["episodes"] = list(ref_eps.values())
        for f in list(ref.keys()):
            if f != "episodes" and f not in new:
                del ref[f]
        for f in list(new.keys()):
            if f != "episodes" and f not in ref:
                del new[f]
        for f in ref:
            if f != "episodes":
                ref[f], new[f] = shared(ref[f], new[f])
    problems = []
    key = lambda e: (e["scenario"], e.get("layout", 1), e["planner"], e["seed"])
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
