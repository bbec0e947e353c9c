"""Per-run overhead of a sweep on a Dask LocalCluster against the local process pool.

Both engines run the same sweep of short runs (0.05 s of simulated time, so the overhead of
submitting, pickling and collecting dominates) in one process, alternating, three times each;
the medians of the wall time per run are printed with their ratio.

    python benchmarks/bench_sweep.py [--runs 60] [--workers 2]
"""

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from cablerobot.engine import DaskEngine, LocalEngine
from cablerobot.sweep import run_sweep
from cablerobot.sweep_spec import load_spec


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--runs", type=int, default=60)
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        spec_path = Path(tmp) / "bench.toml"
        spec_path.write_text(
            'base = "sec31-qz50"\n[grid]\nduration = [0.05]\n'
            f"[random]\nn = {args.runs}\nseed = 1\npayload = {{uniform = [0.5, 2.0]}}\n"
        )
        spec = load_spec(spec_path)
        local = LocalEngine(args.workers)
        dask = DaskEngine(n_workers=args.workers)
        times = {"local": [], "dask": []}
        try:
            for eng in (local, dask):  # warm-up: workers start and load the compiled core
                run_sweep(spec, Path(tmp) / f"warm-{eng.name}", engine=eng, progress=False)
            for rep in range(3):
                for eng in (local, dask):
                    t0 = time.perf_counter()
                    run_sweep(spec, Path(tmp) / f"{eng.name}-{rep}", engine=eng, progress=False)
                    times[eng.name].append((time.perf_counter() - t0) / args.runs)
        finally:
            dask.close()
    lo, da = (statistics.median(times[k]) for k in ("local", "dask"))
    print(f"{args.runs} runs of 0.05 s, {args.workers} workers, median of 3:")
    print(f"  local pool   {1e3 * lo:7.2f} ms per run")
    print(f"  Dask (Local) {1e3 * da:7.2f} ms per run   ratio {da / lo:.2f}")


if __name__ == "__main__":
    main()
