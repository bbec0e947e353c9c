"""Per-step cost of obstacle avoidance with three obstacles against the plain regulator.

Run: ``python benchmarks/bench_avoidance.py``. Both runs are the 10 s Section 3.2 O1 case at
1 ms; the avoidance run adds two more obstacles (one moving, one on a waypoint path), all three
within reach of the end-effector or the cables during the motion. Median of repeated runs,
measured in the same process.
"""

import statistics
import time

import cablerobot as cr
from cablerobot.obstacles import Obstacle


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


if __name__ == "__main__":
    main()
