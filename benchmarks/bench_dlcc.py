"""Wall time of one DLCC search of the Section 4.1 case to 0.01 kg (runs over both cores).

Run: ``python benchmarks/bench_dlcc.py``. Median of 5 searches after a warm-up (compilation).
"""

import statistics
import time

import cablerobot as cr
from cablerobot.dlcc import dlcc
from cablerobot.parallel import workers


def main():
    for name in ("sec41-table4", "sec41-optimized"):
        sc = cr.load_scenario(name)
        dlcc(sc)
        times, res = [], None
        for _ in range(5):
            t0 = time.perf_counter()
            res = dlcc(sc, resolution=0.01)
            times.append(time.perf_counter() - t0)
        print(f"{name}: DLCC {res.dlcc:.3f} kg in {res.runs} runs, "
              f"{statistics.median(times):.2f} s median on {workers()} workers")  # fmt: skip


if __name__ == "__main__":
    main()
