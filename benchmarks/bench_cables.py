"""Per-step cost of the closed loop with 8 cables (tension distribution) against 6 cables.

Run: ``python benchmarks/bench_cables.py``. All runs in one process, alternating, median of
repeated 10 s runs at 1 ms after compilation: ICaSbot's Section 3.1 case and the NIST
RoboCrane (6 cables, exact inverse), and CoGiRo and IPAnema 1 (8 cables, the quadratic
programme and the improved closed form). Prints µs per step and each 8-cable ratio against
ICaSbot.
"""

import statistics
import time
import warnings

import cablerobot as cr


def main(rounds=9):
    warnings.simplefilter("ignore")
    cases = {
        "icasbot sec31 (6, exact)": cr.load_scenario("sec31-qz50"),
        "robocrane (6, exact)": cr.load_scenario("robocrane-regulation"),
        "cogiro (8, qp)": cr.load_scenario("cogiro-regulation"),
        "cogiro (8, closed form)": cr.load_scenario("cogiro-regulation").with_changes(
            tension_distribution="closed-form"
        ),
        "ipanema1 (8, qp)": cr.load_scenario("ipanema1-regulation"),
        "ipanema1 (8, closed form)": cr.load_scenario("ipanema1-regulation").with_changes(
            tension_distribution="closed-form"
        ),
    }
    for sc in cases.values():
        cr.simulate(sc, warn=False)  # compile, or load the cache
    times = {k: [] for k in cases}
    for _ in range(rounds):
        for k, sc in cases.items():
            t0 = time.perf_counter()
            cr.simulate(sc, warn=False)
            times[k].append(1e6 * (time.perf_counter() - t0) / sc.n_steps)
    base = statistics.median(times["icasbot sec31 (6, exact)"])
    for k, v in times.items():
        m = statistics.median(v)
        print(f"{k:28s} {m:6.2f} us/step   ratio to ICaSbot {m / base:.2f}")


if __name__ == "__main__":
    main()
