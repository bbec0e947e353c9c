"""Cost of the barrier filter's escape: a whole choice of via poses, and its share per step.

Run: ``python benchmarks/bench_escape.py``. The case is the hard campaign's seed 13, case 8:
under the filter with refuges alone the robot rests with a cable pinned on a static obstacle,
35 cm short of its goal. From that rest (the last state of the run without the escape) a
choice is begun as at a stall and carried on one control step's share at a time
(:func:`cablerobot.core.escape.escape_search_into`), all from compiled loops: the median time
of the whole choice, of each of its steps alone (repeated from the state the steps before it
left), and of one way predicted in full.
"""

import dataclasses
import statistics
import time

import numpy as np
from numba import njit

import cablerobot as cr
from cablerobot import campaign_hard as ch
from cablerobot.core import escape, predicted_way, scene
from cablerobot.core.control import control_work
from cablerobot.core.refuge import refuge_work


@njit(cache=True)
def _choice(X, Xd, goal, K, model, dist, avoid, geo, radius, rw, ew, cw, k_max, reps):
    """Begin a choice at the stall ``reps`` times and carry each on for at most ``k_max``
    steps; returns the steps of the last."""
    steps = 0
    for _ in range(reps):
        ew.phase[0] = escape.SEARCH_IDLE
        ew.n_via[0] = 0
        ew.stalled[0] = escape.STALL_CHECKS - 1
        escape.escape_into(X, Xd, goal, K, model, dist, avoid, geo, radius, rw, ew, cw)
        steps = 0
        while ew.phase[0] != escape.SEARCH_IDLE and steps < k_max:
            escape.escape_search_into(goal, K, model, dist, avoid, radius, rw, ew, cw)
            steps += 1
    return steps


@njit(cache=True)
def _ways(X, Xd, X_t, K, anchors, attachments, centers, velocities, radius, r_ee, margin, horizon,
          ww, reps):  # fmt: skip
    """``way_clear`` ``reps`` times; whether the way was clear."""
    ok = True
    for _ in range(reps):
        ok = predicted_way.way_clear(X, Xd, X_t, K, anchors, attachments, centers, velocities,
                                     radius, r_ee, margin, horizon, ww)  # fmt: skip
    return ok


@njit(cache=True)
def _copy_state(src, dst):
    """The fields of an ``EscapeWork`` that a step of a choice changes, ``src`` into ``dst``."""
    for a, b in ((src.cost, dst.cost), (src.cost2, dst.cost2), (src.W, dst.W)):
        for c in range(a.shape[0]):
            b[c] = a[c]
    for c in range(src.reach.shape[0]):
        dst.reach[c] = src.reach[c]
    for r in range(2):
        for k in range(6):
            dst.chain[r, k] = src.chain[r, k]
    for a, b in ((src.n_via, dst.n_via), (src.leg, dst.leg), (src.stalled, dst.stalled),
                 (src.checks, dst.checks), (src.phase, dst.phase),
                 (src.first, dst.first)):  # fmt: skip
        b[0] = a[0]
    dst.pending[0] = src.pending[0]


@njit(cache=True)
def _one_step(goal, K, model, dist, avoid, radius, rw, ew, cw, saved, reps, step):
    """``reps`` times: ``ew`` set back to ``saved``, then (if ``step``) one step of the choice."""
    for _ in range(reps):
        _copy_state(saved, ew)
        if step:
            escape.escape_search_into(goal, K, model, dist, avoid, radius, rw, ew, cw)


@njit(cache=True)
def _static_checks(X, goal, model, dist, avoid, radius, rw, ew, cw, reps):
    """Every lattice candidate round ``X`` checked statically, ``reps`` times; how many pass."""
    usable = 0
    for _ in range(reps):
        usable = 0
        for c in range(ew.offsets.shape[0]):
            usable += escape._usable_via(ew.W, X, ew.offsets[c], goal, model, dist, avoid, radius,
                                         rw, ew, cw)  # fmt: skip
    return usable


def median_time(f, repeats=9):
    f()
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def main():
    case = ch.draw_cases(9, seed=13)[8]
    sc = ch.case_scenario(case, "cbf")
    held = cr.simulate(
        sc.with_changes(avoidance=dataclasses.replace(sc.avoidance, escape=False)), warn=False
    )
    X, Xd = held.X[-1].copy(), held.Xd[-1].copy()
    ci = sc.core_inputs(True)
    geo = scene.scene_geometry(X, held.t[-1], ci.model_hat.anchors, ci.model_hat.attachments,
                               ci.obstacles)  # fmt: skip
    goal = np.asarray(sc.goal, float)
    n, m = sc.robot.n_cables, len(sc.obstacles)
    rw, ew, cw = refuge_work(n, ci.avoid.refuge_step), escape.escape_work(n, m), control_work(n)
    rw.chosen[0] = -1
    args = (X, Xd, goal, ci.K, ci.model_hat, ci.dist, ci.avoid, geo, ci.obstacles.radius, rw, ew,
            cw)  # fmt: skip
    reps = 20
    steps = _choice(*args, 10**6, 1)
    print(f"rest {np.linalg.norm(X[:3] - goal[:3]):.3f} m off the goal; the choice: {steps} "
          f"control steps, {int(ew.checks[0])} ways, {int(ew.n_via[0])} via poses")  # fmt: skip
    t_all = median_time(lambda: _choice(*args, 10**6, reps)) / reps
    # each step alone, from the state the steps before it left (set back before every repeat;
    # the setting back timed alone and taken off)
    saved = escape.escape_work(n, m)
    step_args = (goal, ci.K, ci.model_hat, ci.dist, ci.avoid, ci.obstacles.radius, rw, ew, cw,
                 saved)  # fmt: skip
    per_step = []
    for k in range(steps):
        _choice(*args, k, 1)
        _copy_state(ew, saved)
        t_on = median_time(lambda: _one_step(*step_args, 200, True))
        t_off = median_time(lambda: _one_step(*step_args, 200, False))
        per_step.append((t_on - t_off) / 200)
    per_step = np.array(per_step)
    print(f"whole choice {1e3 * t_all:.2f} ms; per control step: median "
          f"{1e6 * np.median(per_step):.0f} us, largest {1e6 * per_step.max():.0f} us "
          f"(step {int(np.argmax(per_step)) + 1})")  # fmt: skip
    ww = predicted_way.way_work(n, m)
    via = ew.chain[0].copy()
    way_args = (X, Xd, via, ci.K, ci.model_hat.anchors, ci.model_hat.attachments, geo.centers,
                geo.velocities, ci.obstacles.radius, ci.avoid.ee_radius, ci.avoid.refuge_margin,
                ci.avoid.refuge_horizon, ww)  # fmt: skip
    check_args = (X, goal, ci.model_hat, ci.dist, ci.avoid, ci.obstacles.radius, rw, ew, cw)
    k = ew.offsets.shape[0]
    usable = _static_checks(*check_args, 1)
    t_check = median_time(lambda: _static_checks(*check_args, 20)) / (20 * k)
    print(f"a candidate's static check (held with twice the floor, the margin kept): "
          f"{1e6 * t_check:.2f} us ({usable} of the {k} candidates round the rest "
          "pass)")  # fmt: skip
    assert _ways(*way_args, 1), "the way to the first via is clear"
    print(f"one way predicted in full (to the first via, clear): "
          f"{1e6 * median_time(lambda: _ways(*way_args, 200)) / 200:.0f} us")  # fmt: skip


if __name__ == "__main__":
    main()
