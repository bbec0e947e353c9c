"""Wall time of a 1000-run standard avoidance campaign on this machine's cores.

The campaign of ``cablerobot campaign --runs 1000`` (12 s runs at 1 ms, one obstacle each, the
guarded law): cases drawn, run in compiled batches (:func:`cablerobot.batch.simulate_batch`) on a
local process pool of two workers, summarised. Printed: the whole call with the pool's start
(workers importing cablerobot and loading the compiled cache), and the same campaign again on
the already running pool; the median of three of the latter. The compiled cache is warmed first.

    python benchmarks/bench_campaign.py [RUNS]
"""

import statistics
import sys
import time

from cablerobot.campaign import draw_cases, run_campaign, summarize_campaign
from cablerobot.engine import LocalEngine


def main():
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 1000
    cases = draw_cases(runs)
    run_campaign(cases[:2], n_workers=1)  # compile or load the cache in this process
    t0 = time.perf_counter()
    with LocalEngine(2) as engine:
        rows = run_campaign(cases, engine=engine)
        cold = time.perf_counter() - t0
        warm = []
        for _ in range(3):
            t1 = time.perf_counter()
            again = run_campaign(cases, engine=engine)
            warm.append(time.perf_counter() - t1)
    assert again == rows, "a campaign run twice gave different rows"
    s = summarize_campaign(rows)
    steps = runs * 12000
    w = statistics.median(warm)
    print(f"{runs} runs ({steps} closed-loop steps), 2 workers:")
    print(f"  with the pool's start   {cold:6.1f} s")
    per_core = 1e6 * 2 * w / steps
    print(f"  on a running pool       {w:6.1f} s (median of 3; {per_core:.2f} us/step/core)")
    print(f"  success {s['successes']} / {s['runs']}, collisions {s['collisions']}")
    print("  (target: 1000 runs in <= 30 s)")


if __name__ == "__main__":
    main()
