#!/usr/bin/env python3
"""Coverage by policy phase: for each episode log (explore --log), the share of planning cycles
each policy was chosen, and the area covered, the distance driven and the time spent while it
was followed, with the area per metre and per minute. docs/PLANNER.md uses it to trace why a
planner covers less ("Departures from the paper").

usage: bench/policy_phases.py LOG.jsonl [LOG.jsonl ...]
"""
import bisect
import json
import math
import sys


def phases(path):
    samples, decisions = [], []
    with open(path) as f:
        for line in f:
            r = json.loads(line)
            if r.get("type") == "sample":
                samples.append(r)
            elif r.get("type") == "decision":
                decisions.append(r)
    if not samples or not decisions:
        raise SystemExit(f"{path}: no samples or decisions (record the log with explore --log and a planner)")
    times = [d["t"] for d in decisions]
    chosen = {}
    for d in decisions:
        chosen[d["chosen"]] = chosen.get(d["chosen"], 0) + 1
    acc = {}
    for a, b in zip(samples, samples[1:]):
        i = bisect.bisect_right(times, a["t"]) - 1
        policy = decisions[i]["chosen"] if i >= 0 else "none"
        x = acc.setdefault(policy, [0.0, 0.0, 0.0])
        x[0] += b["covered_m2"] - a["covered_m2"]
        x[1] += math.dist((a["x"], a["y"]), (b["x"], b["y"]))
        x[2] += b["t"] - a["t"]
    slow = sum(1 for s in samples if abs(s["v"]) < 0.2) / len(samples)
    speed = sum(abs(s["v"]) for s in samples) / len(samples)
    return len(decisions), chosen, acc, slow, speed, samples[-1]["covered_m2"]


def main():
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    print("| log | covered (m2) | mean speed (m/s) | time under 0.2 m/s | policy | cycles | m2 | m | s | m2 per m | m2 per min |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for path in sys.argv[1:]:
        n, chosen, acc, slow, speed, covered = phases(path)
        for policy, (m2, metres, seconds) in sorted(acc.items()):
            print(f"| {path} | {covered:.0f} | {speed:.2f} | {100 * slow:.0f}% | {policy} | {100 * chosen.get(policy, 0) / n:.0f}% | "
                  f"{m2:.0f} | {metres:.0f} | {seconds:.0f} | {m2 / max(metres, 1e-9):.1f} | {60 * m2 / max(seconds, 1e-9):.0f} |")


if __name__ == "__main__":
    main()
