"""Per-step cost of the closed loop, and start-up of the command line from the compile cache.

Run: ``python benchmarks/bench_step.py``. Reports the median over repeated runs of the
10 s Section 3.1 scenario at 1 ms (10 000 RK4 steps, each with the controller of Eq. (6)),
in microseconds per step, and the wall time of two consecutive ``cablerobot simulate`` runs.
"""

import statistics
import subprocess
import sys
import tempfile
import time

import cablerobot as cr


def per_step_us(scenario, repeats=15):
    """Median wall time of one RK4 step with its control update [µs] (after compilation)."""
    cr.simulate(scenario)  # compile or load from the cache
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        cr.simulate(scenario)
        times.append(time.perf_counter() - t0)
    return 1e6 * statistics.median(times) / scenario.n_steps, statistics.median(times)


def cli_runs(name="sec31-qz50", runs=2):
    """Wall times of consecutive ``cablerobot simulate`` processes [s]."""
    out = []
    with tempfile.TemporaryDirectory() as d:
        for _ in range(runs):
            t0 = time.perf_counter()
            done = subprocess.run(
                [sys.executable, "-m", "cablerobot", "simulate", name, "--out", d, "--no-figures"],
                capture_output=True,
            )  # fmt: skip
            # exit 1 is a completed run whose verdict fails (sec31-qz50's torque and accuracy
            # limits, as in the paper); anything else did not run
            if done.returncode not in (0, 1):
                raise RuntimeError(done.stderr.decode())
            out.append(time.perf_counter() - t0)
    return out


def main():
    sc = cr.load_scenario("sec31-qz50")
    us, run = per_step_us(sc)
    print(f"closed-loop RK4 step (plant + controller): {us:.2f} us median; 10 s run: {run:.3f} s")
    us_m, run_m = per_step_us(sc.with_changes(plant="motor"))
    print(f"same, motor-driven plant: {us_m:.2f} us median; 10 s run: {run_m:.3f} s")
    runs = cli_runs()
    print("cablerobot simulate, two consecutive runs: " + ", ".join(f"{t:.2f} s" for t in runs))


if __name__ == "__main__":
    main()
