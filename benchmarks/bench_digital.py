"""Wall time of the 10 s experiment-like runs of Section 5 (after compilation).

Run: ``python benchmarks/bench_digital.py``. Median of repeated runs of ``sec5-regulation`` and
``sec5-obstacle`` (digital two-rate loop, DC motors, elastic cables, backlash, modelled sensors;
RK4 at 1 ms), beside the continuous run of the same scenario.
"""

import statistics
import time
import warnings

import cablerobot as cr


def median_run(sc, repeats=9):
    cr.simulate(sc, warn=False)  # compile, or load the cache
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        cr.simulate(sc, warn=False)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main():
    warnings.simplefilter("ignore")
    for name in ("sec5-regulation", "sec5-obstacle"):
        sc = cr.load_scenario(name)
        t_dig = median_run(sc)
        t_con = median_run(sc.with_changes(digital=None, sensors=None, hardware=None))
        print(f"{name:16s} experiment-like {t_dig:.3f} s, continuous {t_con:.3f} s "
              f"({1e6 * t_dig / sc.n_steps:.1f} us per step)")  # fmt: skip


if __name__ == "__main__":
    main()
