"""Per-step cost of obstacle avoidance with three obstacles against the plain regulator.

Run: ``python benchmarks/bench_avoidance.py``. Both runs are the 10 s Section 3.2 O1 case at
1 ms; the avoidance run adds two more obstacles (one moving, one on a waypoint path), all three
within reach of the end-effector or the cables during the motion. Median of repeated runs,
measured in the same process: first through ``simulate`` (the summaries of three obstacles'
clearances included), then the compiled loop alone with the runs alternating: plain, three
obstacles monitored, avoidance on (the scenario's guarded law), and the barrier-function filter
over it (``law = "cbf"``).
"""

import dataclasses
import statistics
import time

import cablerobot as cr
from cablerobot.obstacles import Obstacle


def loop_only(scenario, avoidance):
    """A call of the compiled loop alone for ``scenario`` (no summary, no verdict)."""
    import numpy as np

    from cablerobot.core import integrator

    sc = scenario
    ci = sc.core_inputs(avoidance)
    args = (sc.start, np.zeros(6), ci.plant, ci.model_hat, ci.dist, sc.goal, ci.K, ci.obstacles,
            ci.avoid, ci.loop)  # fmt: skip
    return lambda: integrator.run_closed_loop(*args)


def median_loop(runs, repeats=15):
    """Median time of each zero-argument call in ``runs``, the calls alternating [s]."""
    for run in runs:
        run()
    times = [[] for _ in runs]
    for _ in range(repeats):
        for run, ts in zip(runs, times, strict=True):
            t0 = time.perf_counter()
            run()
            ts.append(time.perf_counter() - t0)
    return [statistics.median(ts) for ts in times]


def median_run(scenario, avoidance, repeats=15):
    cr.simulate(scenario, avoidance=avoidance, warn=False)  # compile or load the cache
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        cr.simulate(scenario, avoidance=avoidance, warn=False)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main():
    sc = cr.load_scenario("sec32-ee-o1")
    three = sc.with_changes(
        obstacles=(
            *sc.obstacles,
            Obstacle.moving([0.3, 0.0, 0.2], [-0.1, 0.0, 0.0], 0.025),
            Obstacle.path([0.0, 5.0], [[0.0, -0.3, 0.3], [0.0, 0.1, 0.2]], 0.025),
        )
    )
    plain = cr.load_scenario("sec31-qz50")
    t_plain = median_run(plain, False)
    t_off = median_run(three, False)
    t_on = median_run(three, True)
    n = plain.n_steps
    print(f"plain regulator, no obstacles:          {1e6 * t_plain / n:.2f} us/step")
    print(f"3 obstacles monitored, avoidance off:   {1e6 * t_off / n:.2f} us/step")
    print(f"3 obstacles, avoidance on:              {1e6 * t_on / n:.2f} us/step "
          f"({t_on / t_plain - 1:+.0%} against the plain regulator)")  # fmt: skip
    # the step itself: the compiled loop alone, the runs alternating in one process
    cbf = three.with_changes(avoidance=dataclasses.replace(three.avoidance, law="cbf"))
    c_plain, c_off, c_on, c_cbf = median_loop(
        [loop_only(plain, False), loop_only(three, False), loop_only(three, True),
         loop_only(cbf, True)]
    )  # fmt: skip
    print(
        f"compiled loop alone (alternating): plain {1e6 * c_plain / n:.2f}, monitored "
        f"{1e6 * c_off / n:.2f}, avoidance on {1e6 * c_on / n:.2f} us/step "
        f"({c_on / c_plain - 1:+.0%} against the plain regulator), barrier filter "
        f"{1e6 * c_cbf / n:.2f} us/step ({c_cbf / c_plain - 1:+.0%})"
    )


if __name__ == "__main__":
    main()
