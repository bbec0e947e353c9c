"""Per-step cost of this tree's closed loop against a git revision's, in one process.

Run: ``python benchmarks/bench_interleaved.py REV [--rounds N] [--keep DIR]``. The
revision's package is copied under another name (``cablerobot_rev``: the package imports itself
only relatively), so both compiled loops live in one process and their runs alternate call by
call; machine load then falls on both alike. Prints the median and the minimum per-step time of
the Section 3.1 regulator (no obstacles) and of the Section 3.2 O1 case with three obstacles and
avoidance on, and the ratios this tree / REV. The loop is timed through ``simulate`` (what a
user calls). ``--keep DIR`` keeps the copy and its compile cache for the next comparison.
"""

import argparse
import importlib
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

HERE = Path(__file__).resolve().parent.parent


def scenarios(cr):
    from importlib import import_module

    Obstacle = import_module(cr.__name__ + ".obstacles").Obstacle
    plain = cr.load_scenario("sec31-qz50")
    sc = cr.load_scenario("sec32-ee-o1")
    three = sc.with_changes(
        obstacles=(
            *sc.obstacles,
            Obstacle.moving([0.3, 0.0, 0.2], [-0.1, 0.0, 0.0], 0.025),
            Obstacle.path([0.0, 5.0], [[0.0, -0.3, 0.3], [0.0, 0.1, 0.2]], 0.025),
        )
    )
    return {"plain": (plain, False), "three_obstacles": (three, True)}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("rev")
    p.add_argument("--rounds", type=int, default=30)
    p.add_argument(
        "--keep",
        metavar="DIR",
        help="keep the revision's copy (and its compile cache) in DIR for later runs",
    )
    args = p.parse_args(argv)
    warnings.simplefilter("ignore")
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(args.keep or tmp)
        if not (d / "cablerobot_rev").is_dir():
            d.mkdir(parents=True, exist_ok=True)
            tar = d / "rev.tar"
            git = ["git", "-C", str(HERE), "archive", "--format=tar", "-o", str(tar)]
            subprocess.run([*git, args.rev, "src/cablerobot"], check=True)
            shutil.unpack_archive(d / "rev.tar", d / "x")
            shutil.move(str(d / "x" / "src" / "cablerobot"), str(d / "cablerobot_rev"))
        sys.path.insert(0, str(d))
        sys.path.insert(0, str(HERE / "src"))
        trees = {"this tree": importlib.import_module("cablerobot"),
                 args.rev: importlib.import_module("cablerobot_rev")}  # fmt: skip
        cases = {name: scenarios(cr) for name, cr in trees.items()}
        for name, cr in trees.items():
            for sc, av in cases[name].values():
                cr.simulate(sc, avoidance=av, warn=False)  # compile, or load the cache
        times = {(t, c): [] for t in trees for c in cases["this tree"]}
        for _ in range(args.rounds):
            for c in cases["this tree"]:
                for name, cr in trees.items():
                    sc, av = cases[name][c]
                    t0 = time.perf_counter()
                    cr.simulate(sc, avoidance=av, warn=False)
                    times[(name, c)].append(1e6 * (time.perf_counter() - t0) / sc.n_steps)
    for c in cases["this tree"]:
        a, b = times[("this tree", c)], times[(args.rev, c)]
        ma, mb = statistics.median(a), statistics.median(b)
        print(f"{c:16s} this tree median {ma:6.2f} min {min(a):6.2f} us/step | {args.rev} "
              f"median {mb:6.2f} min {min(b):6.2f} | ratio median {ma / mb:.3f}, "
              f"min {min(a) / min(b):.3f}")  # fmt: skip


if __name__ == "__main__":
    main()
