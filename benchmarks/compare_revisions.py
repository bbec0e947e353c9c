"""Per-step cost of this working tree against another git revision, measured in one run.

Run: ``python benchmarks/compare_revisions.py REV [--rounds N]``. The revision is checked out
into a temporary git worktree; both trees then run the same measurement in fresh processes,
alternating round by round so that machine load falls on both alike. Each measurement is the
median of repeated 10 s runs at 1 ms (after compilation) of the Section 3.1 regulator and of
the Section 3.2 O1 case with three obstacles and avoidance on (the scenario's guarded law, then
the barrier filter, ``law = "cbf"``); the script prints each tree's median over the rounds and
the ratio this tree / REV.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent.parent

MEASURE = r"""
import dataclasses, json, statistics, time, warnings
warnings.simplefilter("ignore")
import cablerobot as cr
from cablerobot.obstacles import Obstacle

def med(sc, avoidance, repeats=9):
    cr.simulate(sc, avoidance=avoidance, warn=False)
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        cr.simulate(sc, avoidance=avoidance, warn=False)
        ts.append(time.perf_counter() - t0)
    return 1e6 * statistics.median(ts) / sc.n_steps

plain = cr.load_scenario("sec31-qz50")
sc = cr.load_scenario("sec32-ee-o1")
three = sc.with_changes(obstacles=(*sc.obstacles,
    Obstacle.moving([0.3, 0.0, 0.2], [-0.1, 0.0, 0.0], 0.025),
    Obstacle.path([0.0, 5.0], [[0.0, -0.3, 0.3], [0.0, 0.1, 0.2]], 0.025)))
cbf = three.with_changes(avoidance=dataclasses.replace(three.avoidance, law="cbf"))
print(json.dumps({"plain": med(plain, False), "three_obstacles": med(three, True),
                  "barrier_filter": med(cbf, True)}))
"""


def measure(src):
    env = dict(os.environ, PYTHONPATH=str(src))
    out = subprocess.run([sys.executable, "-c", MEASURE], env=env, check=True,
                         capture_output=True, text=True).stdout  # fmt: skip
    return json.loads(out.strip().splitlines()[-1])


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("rev", help="git revision to compare against (e.g. HEAD, main~3)")
    p.add_argument("--rounds", type=int, default=5)
    args = p.parse_args(argv)
    with tempfile.TemporaryDirectory() as d:
        wt = Path(d) / "rev"
        subprocess.run(["git", "-C", str(HERE), "worktree", "add", "--detach", str(wt), args.rev],
                       check=True, capture_output=True)  # fmt: skip
        try:
            trees = {"this tree": HERE / "src", args.rev: wt / "src"}
            for src in trees.values():
                measure(src)  # compile both into their own caches first
            got = {k: [] for k in trees}
            for _ in range(args.rounds):
                for name, src in trees.items():
                    got[name].append(measure(src))
        finally:
            subprocess.run(["git", "-C", str(HERE), "worktree", "remove", "--force", str(wt)],
                           check=False, capture_output=True)  # fmt: skip
    for key in ("plain", "three_obstacles", "barrier_filter"):
        med = {k: statistics.median(r[key] for r in v) for k, v in got.items()}
        a, b = med["this tree"], med[args.rev]
        print(f"{key:16s} this tree {a:6.2f} us/step   {args.rev} {b:6.2f} us/step   "
              f"ratio {a / b:.3f}")  # fmt: skip


if __name__ == "__main__":
    main()
