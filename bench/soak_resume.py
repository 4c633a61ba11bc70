#!/usr/bin/env python3
"""Crash-and-resume soak (docs/SEARCH.md, "Crash and resume"): runs a search campaign or an
estimate, kills it with SIGKILL at random moments (its whole process group: mpirun and its ranks
too, as when a machine is lost), resumes it after each kill, and at the end checks that

  - every case a checkpoint listed at a kill, and every case file there at a kill, is still
    there and replays (`mldm-ast replay`);
  - no file was ever half-written: after every kill each JSON file parses, each PNG is whole,
    each estimate checkpoint line parses; and no temporary file is left at the end;
  - the final clusters (report.json without its timing, and every case file) equal those of an
    uninterrupted run of the same campaign; for an estimate, its figures equal the straight one's.

    bench/soak_resume.py MODE [--kills 20] [--build build] [--seed 1] [--system walk1d|robot]

MODE: search-1, search-2 (threads), search-mpi (mpirun -np 2, a thread each), estimate-2,
estimate-mpi. The kill moments are drawn from --seed: the same run kills at the same moments.
Prints one Markdown table row (the table in docs/SEARCH.md); exit 1 if a check failed.
"""
import argparse
import glob
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# The campaigns and estimates: long enough that 20 kills all come before the end.
WORK = {
    ("search", "walk1d"): ["search", "--system", "walk1d", "--set", "threshold=8", "--set", "horizon=20", "--iterations",
                           "6000000", "--tree-iterations", "10000", "--seed", "7"],
    ("search", "robot"): ["search", "--scenario", "maze:3", "--planner", "mldm", "--iterations", "480", "--tree-iterations",
                          "3", "--seed", "3", "--set", "stress.horizon_s=30", "--set", "stress.stuck_window_s=3"],
    ("estimate", "walk1d"): ["estimate", "--system", "walk1d", "--set", "threshold=14", "--set", "horizon=40", "--method",
                             "ams", "--particles", "200", "--steps", "60000000", "--seed", "3"],
    ("estimate", "robot"): ["estimate", "--scenario", "maze:3", "--planner", "mldm", "--method", "mc", "--steps", "200000",
                            "--set", "stress.horizon_s=30", "--seed", "3"],
}
# Kill moments: uniform in [lo, hi] seconds after a session starts.
DELAYS = {"walk1d": (0.3, 1.5), "robot": (1.5, 6.0)}


def mpirun():
    cmd = ["mpirun", "--oversubscribe", "-np", "2"]
    if os.geteuid() == 0:
        cmd.append("--allow-run-as-root")
    return cmd


class Soak:
    def __init__(self, args):
        self.a = args
        self.kind, self.how = args.mode.split("-")
        self.bin = os.path.join(ROOT, args.build, "app", "mldm-ast")
        self.work = tempfile.mkdtemp(prefix="mldm-soak-")
        self.problems = []
        self.mpi = self.how == "mpi"
        self.threads = "1" if self.how in ("1", "mpi") else "2"

    def fail(self, what):
        self.problems.append(what)
        print("FAIL: " + what, file=sys.stderr)

    def command(self, extra):
        return (mpirun() if self.mpi else []) + [self.bin] + extra + ["--threads", self.threads]

    def run(self, extra, **kw):
        return subprocess.run(self.command(extra), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)

    # --- what must hold after every kill ---------------------------------------------------
    def check_whole(self, where):
        for path in glob.glob(os.path.join(where, "**", "*"), recursive=True):
            name = os.path.basename(path)
            if ".tmp." in name or not os.path.isfile(path):
                continue  # an atomic write's temporary file: never under the real name
            try:
                if name.endswith(".json"):
                    json.load(open(path))
                elif name.endswith(".jsonl"):
                    for line in open(path):
                        json.loads(line)
                elif name.endswith(".png"):
                    data = open(path, "rb").read()
                    if not data.startswith(b"\x89PNG") or not data.endswith(b"IEND\xaeB`\x82"):
                        raise ValueError("not a whole PNG")
            except (ValueError, UnicodeDecodeError) as e:
                self.fail("%s half-written after a kill: %s" % (path, e))

    def listed_cases(self, out):
        cases = set()
        for ck in glob.glob(os.path.join(out, "checkpoint*.json")):
            try:
                for c in json.load(open(ck))["cases"]:
                    cases.add(os.path.join(out, c["file"]))
            except ValueError:
                pass  # reported by check_whole
        for c in glob.glob(os.path.join(out, "cases*", "*.json")):
            cases.add(c)
        return cases

    def started(self, target):
        if self.kind == "estimate":
            return os.path.exists(target)
        return bool(glob.glob(os.path.join(target, "checkpoint*.json")))

    # --- the soak --------------------------------------------------------------------------
    def soak(self):
        work = WORK[(self.kind, self.a.system)]
        straight = os.path.join(self.work, "straight")
        target = os.path.join(self.work, "soak" + (".jsonl" if self.kind == "estimate" else ""))
        t0 = time.time()
        if self.kind == "search":
            r = subprocess.run([self.bin] + work + ["--threads", "2", "--out", straight, "--json"], stdout=subprocess.PIPE,
                               stderr=subprocess.DEVNULL, text=True)
        else:
            r = subprocess.run([self.bin] + work + ["--threads", "2", "--json"], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                               text=True)
        straight_s = time.time() - t0
        if r.returncode != 0:
            self.fail("the uninterrupted run exited %d" % r.returncode)
            return None
        straight_json = r.stdout
        rng = random.Random(self.a.seed)
        lo, hi = DELAYS[self.a.system]
        first = work + (["--out", target] if self.kind == "search" else ["--checkpoint", target])
        first += ["--checkpoint-every", "0.2" if self.a.system == "walk1d" else "1"]
        resume = [self.kind, "--resume", target]
        kills, fresh_starts, ended_early, seen = 0, 0, 0, set()
        records = 0
        t0 = time.time()
        while kills < self.a.kills:
            args = resume if self.started(target) else first
            if args is first:
                fresh_starts += 1
                if os.path.exists(target):
                    shutil.rmtree(target) if os.path.isdir(target) else os.remove(target)
            p = subprocess.Popen(self.command(args), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
            delay = rng.uniform(lo, hi)
            try:
                p.wait(timeout=delay)
                ended_early += 1  # it finished before its kill: the campaign is done
                break
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
                kills += 1
            if self.kind == "search":
                self.check_whole(target)
                seen |= self.listed_cases(target)
            elif os.path.exists(target):
                self.check_whole(os.path.dirname(target))
                with open(target) as f:
                    header = json.loads(f.readline())
                n = sum(s["records"] for s in header["stages"])
                if n < records:
                    self.fail("the checkpoint lost records: %d after %d" % (n, records))
                records = n
        # The last session, to the end.
        r = self.run((resume if self.started(target) else first) + ["--json"])
        soak_s = time.time() - t0
        if r.returncode != 0:
            self.fail("the final resume exited %d: %s" % (r.returncode, r.stderr.strip()[-300:]))
            return None
        # The checks at the end.
        same = True
        if self.kind == "search":
            a, b = (json.load(open(os.path.join(d, "report.json"))) for d in (straight, target))
            for d in (a, b):
                d.pop("timing", None)
            if a != b:
                same = False
                self.fail("the final clusters differ from the uninterrupted run's (report.json)")
            if subprocess.run(["diff", "-r", os.path.join(straight, "cases"), os.path.join(target, "cases")],
                              stdout=subprocess.DEVNULL).returncode != 0:
                same = False
                self.fail("the final case files differ from the uninterrupted run's")
            for c in sorted(seen):
                if not os.path.exists(c):
                    self.fail("case %s, there at a kill, is gone" % c)
                elif subprocess.run([self.bin, "replay", c], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode != 0:
                    self.fail("case %s, there at a kill, does not replay" % c)
            left = [f for f in glob.glob(os.path.join(target, "**", ".*"), recursive=True) if ".tmp." in f]
        else:
            fig = []
            for text in (straight_json, r.stdout):
                d = json.loads(text.strip().splitlines()[-1])
                for k in ("wall_seconds", "processes", "checkpoint"):
                    d.pop(k, None)
                fig.append(d)
            if fig[0] != fig[1]:
                same = False
                self.fail("the resumed estimate differs from the uninterrupted one")
            left = [f for f in os.listdir(os.path.dirname(target)) if ".tmp." in f]
        if left:
            self.fail("temporary files left at the end: %s" % left)
        return {
            "kills": kills,
            "fresh": fresh_starts,
            "ended_early": ended_early,
            "cases": len(seen),
            "records": records,
            "same": same,
            "straight_s": straight_s,
            "soak_s": soak_s,
        }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=["search-1", "search-2", "search-mpi", "estimate-2", "estimate-mpi"])
    ap.add_argument("--kills", type=int, default=20)
    ap.add_argument("--build", default="build")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--system", choices=["walk1d", "robot"], default="walk1d")
    ap.add_argument("--keep", action="store_true", help="keep the work directory")
    a = ap.parse_args()
    s = Soak(a)
    try:
        r = s.soak()
    finally:
        if not a.keep:
            shutil.rmtree(s.work, ignore_errors=True)
        else:
            print("work directory: " + s.work, file=sys.stderr)
    if r is not None:
        what = "%d cases checked" % r["cases"] if s.kind == "search" else "%d records kept" % r["records"]
        print("| %s | %s | %d of %d | %d | %s | %s | %s | %.0f s | %.0f s |" %
              (a.mode, a.system, r["kills"], a.kills, r["fresh"], what, "yes" if r["same"] else "**no**",
               "none" if not s.problems else "%d" % len(s.problems), r["straight_s"], r["soak_s"]))
        if r["kills"] < a.kills:
            s.fail("the run ended after %d kills, before the %d asked for: give it more work" % (r["kills"], a.kills))
    sys.exit(1 if s.problems else 0)


if __name__ == "__main__":
    main()
