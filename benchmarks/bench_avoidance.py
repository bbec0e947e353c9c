"""Per-step cost of obstacle avoidance with three obstacles against the plain regulator.

Run: ``python benchmarks/bench_avoidance.py``. Both runs are the 10 s Section 3.2 O1 case at
1 ms; the avoidance run adds two more obstacles (one moving, one on a waypoint path), all three
within reach of the end-effector or the cables during the motion. Median of repeated runs,
measured in the same process: first through ``simulate`` (the summaries of three obstacles'
clearances included), then the compiled loop alone with the runs alternating: plain, three
obstacles monitored, avoidance on (the scenario's guarded law), the barrier-function filter
over it (``law = "cbf"``), and the filter steering to refuges (``refuge_horizon = 3``; the
robot then takes another path, so that its per-step figure is not the same work's). Last, the
refuge planner alone at the scene's start (:func:`plan_cost`): a check of the goal and a full
choice among the lattice.
"""

import dataclasses
import statistics
import time

import cablerobot as cr
from cablerobot.core.refuge import PLAN_EVERY
from cablerobot.obstacles import Obstacle


def loop_args(scenario, avoidance):
    """The compiled loop's arguments for ``scenario``, from rest at its start, as
    :func:`cablerobot.core.integrator.run_closed_loop` takes them; and the core inputs."""
    import numpy as np

    sc = scenario
    ci = sc.core_inputs(avoidance)
    args = (sc.start, np.zeros(6), ci.plant, ci.model_hat, ci.dist, sc.goal, ci.K, ci.obstacles,
            ci.avoid, ci.loop)  # fmt: skip
    return args, ci


def loop_only(scenario, avoidance):
    """A call of the compiled loop alone for ``scenario`` (no summary, no verdict)."""
    from cablerobot.core import integrator

    args, _ = loop_args(scenario, avoidance)
    return lambda: integrator.run_closed_loop(*args)


def plan_cost(scenario, repeats=2000):
    """Median time [s] of one ``plan_target`` call at ``scenario``'s start: where the goal is
    clear (the check made every ``PLAN_EVERY`` control steps) and where every obstacle is made
    to sweep through the goal (a full choice among the lattice), each from a compiled loop."""
    import numpy as np
    from numba import njit

    from cablerobot.core import refuge, scene
    from cablerobot.core.control import control_work

    @njit(cache=True)
    def calls(X, goal, start, model, dist, avoid, geo, radius, rw, cw, n):
        for _ in range(n):
            if rw.chosen[0] != -2:  # the lattice is set at the first call
                rw.chosen[0] = -1  # no refuge kept: a full choice wherever the goal is swept
            refuge.plan_target(X, goal, start, model, dist, avoid, geo, radius, rw, cw)

    ci = scenario.core_inputs(True)
    X, goal = scenario.start, scenario.goal
    out = []
    for through_goal in (False, True):
        geo = scene.scene_geometry(X, 0.0, ci.model_hat.anchors, ci.model_hat.attachments,
                                   ci.obstacles)  # fmt: skip
        if through_goal:  # each obstacle heads for the goal at 0.3 m/s
            for j in range(geo.centers.shape[0]):
                e = goal[:3] - geo.centers[j]
                geo.velocities[j] = 0.3 * e / np.linalg.norm(e)
        else:
            geo.velocities[:] = 0.0
            geo.centers[:] = goal[:3] + np.array([1.0, 1.0, 1.0])
        rw = refuge.refuge_work(scenario.robot.n_cables, ci.avoid.refuge_step)
        cw = control_work(scenario.robot.n_cables)
        args = (X, goal, scenario.start, ci.model_hat, ci.dist, ci.avoid, geo, ci.obstacles.radius,
                rw, cw)  # fmt: skip
        calls(*args, 1)
        ts = []
        for _ in range(15):
            t0 = time.perf_counter()
            calls(*args, repeats)
            ts.append((time.perf_counter() - t0) / repeats)
        out.append((statistics.median(ts), int(rw.chosen[0])))
    return out


def median_loop(runs, repeats=15, warm=True):
    """Median time of each zero-argument call in ``runs``, the calls alternating [s].

    ``warm``: call each once first, untimed (compiles or loads the cache); pass False where
    the caller has already called each."""
    if warm:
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


def three_obstacles():
    """The Section 3.2 O1 case with two more obstacles (one moving, one on a waypoint path)."""
    sc = cr.load_scenario("sec32-ee-o1")
    return sc.with_changes(
        obstacles=(
            *sc.obstacles,
            Obstacle.moving([0.3, 0.0, 0.2], [-0.1, 0.0, 0.0], 0.025),
            Obstacle.path([0.0, 5.0], [[0.0, -0.3, 0.3], [0.0, 0.1, 0.2]], 0.025),
        )
    )


def main():
    three = three_obstacles()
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
    refuges = cbf.with_changes(avoidance=dataclasses.replace(cbf.avoidance, refuge_horizon=3.0))
    c_plain, c_off, c_on, c_cbf, c_ref = median_loop(
        [loop_only(plain, False), loop_only(three, False), loop_only(three, True),
         loop_only(cbf, True), loop_only(refuges, True)]
    )  # fmt: skip
    print(
        f"compiled loop alone (alternating): plain {1e6 * c_plain / n:.2f}, monitored "
        f"{1e6 * c_off / n:.2f}, avoidance on {1e6 * c_on / n:.2f} us/step "
        f"({c_on / c_plain - 1:+.0%} against the plain regulator), barrier filter "
        f"{1e6 * c_cbf / n:.2f} us/step ({c_cbf / c_plain - 1:+.0%}), with refuges (H = 3 s) "
        f"{1e6 * c_ref / n:.2f} us/step ({c_ref / c_plain - 1:+.0%})"
    )
    (t_check, _), (t_choice, chosen) = plan_cost(refuges)
    print(
        f"refuge planner: goal clear {1e6 * t_check:.2f} us per check (every "
        f"{PLAN_EVERY} control steps: {1e6 * t_check / PLAN_EVERY:.3f} us/step), a full choice "
        f"{1e6 * t_choice:.1f} us (refuge {chosen} chosen)"
    )


if __name__ == "__main__":
    main()
