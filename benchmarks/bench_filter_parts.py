"""Where the barrier filter's control step spends its time, part by part.

Run: ``python benchmarks/bench_filter_parts.py [--hard-seed S] [--rounds R]``. The states of
``bench_avoidance``'s three-obstacle run under the barrier filter (``law = "cbf"``, 10 000
steps of 1 ms) are replayed through the control step's parts, each stage adding one part to
the one before:

0. the cable state and the scene's geometry (what monitoring the obstacles needs);
1. the main signal (Eq. (5)) and the test whether an obstacle is near;
2. the filter's nominal command: the guarded law's signals without their guard;
3. its barrier rows, the speed row and the ceiling's (where set);
4. the acceleration-error estimate's shift of the command and rows;
5. the feedback linearization of the command (Eq. (6));
6. the test whether it breaks a row or the floor;
7. the give-way where it does (the QP; its shortcut, or its general part).

and, for reference, stage 0 with the plain regulator's control (the main signal and its
feedback linearization). Each stage is a compiled loop over all the states (no plant, no log),
timed as the median of rounds in which the stages alternate; a part's cost is the difference of
two stages. The loop's own per-step figures are ``bench_avoidance``'s.

``--hard-seed S`` replays instead the states of the hard campaign's three-obstacle cases of
seed ``S`` (as ``bench_hard_cost`` draws them), each under the campaign's own settings; a
stage's time is then the sum over the cases of its median, per state of all of them. The
replay steers to the goal throughout: where a campaign run steered to a refuge or a via pose,
the command replayed is not the one the run sent, but its parts are the same work.
"""

import argparse
import dataclasses
import statistics
import time

import numpy as np
from bench_avoidance import three_obstacles
from numba import njit

import cablerobot as cr
from cablerobot.core import integrator
from cablerobot.core.accel_observer import compensate_into, nearest_distance
from cablerobot.core.avoidance import (
    any_near,
    avoidance_terms_into,
    main_signal_into,
    must_give_way,
)
from cablerobot.core.avoidance_cbf import barrier_rows_into, ceiling_row_into, speed_row_into
from cablerobot.core.avoidance_guarded import guarded_input_into
from cablerobot.core.avoidance_threat import ramp
from cablerobot.core.control import feedback_linearization_into
from cablerobot.core.give_way import (
    PENALTY_WEIGHT,
    give_way_general_into,
    give_way_shortcut_into,
)
from cablerobot.core.kinematics import cable_state_into
from cablerobot.core.scene import scene_geometry_rotated_into

STAGES = ("cable state and geometry", "main signal, near test", "nominal: guarded signals",
          "barrier, speed and ceiling rows", "acceleration-error shift", "feedback linearization",
          "row and floor test", "give-way QP")  # fmt: skip
#: the reference stage: geometry and the plain regulator's control
PLAIN = len(STAGES)


@njit(cache=True, _nrt=False, inline="always")
def _terms_in_parts(X, Xd, X0, goal, model, obstacles, avoid, geometry, cs, work, stage):
    """:func:`cablerobot.core.avoidance.avoidance_terms_into`'s barrier-filter branch, its
    parts up to ``stage`` (2: the nominal, 3: the rows, 4: the shift, all of it); returns
    ``n_bound``. :func:`_check_parts` holds it to the function itself."""
    n = model.anchors.shape[0]
    V1 = (X0[0] - X[0], X0[1] - X[1], X0[2] - X[2])
    V1f = (X[0] - goal[0], X[1] - goal[1], X[2] - goal[2])
    d_ie = np.sqrt(V1[0] ** 2 + V1[1] ** 2 + V1[2] ** 2)
    ta0, ta1, ta2 = -X[0], -X[1], -X[2]
    for i in range(n):
        ta0 += model.anchors[i, 0] / n
        ta1 += model.anchors[i, 1] / n
        ta2 += model.anchors[i, 2] / n
    for c in range(6):
        work.u[c] = 0.0
    n_bound = guarded_input_into(X, Xd, goal, V1, V1f, (ta0, ta1, ta2), d_ie, model.anchors,
                                 obstacles, avoid, geometry, work, False)  # fmt: skip
    for q in range(n_bound):
        work.weights[q] = PENALTY_WEIGHT  # a barrier row may have been here at the last state
    if stage >= 3:
        n_bound = barrier_rows_into(X, Xd, cs.R, cs.P, cs.Pd, model.anchors, obstacles.radius,
                                    geometry, avoid, work.limits, work.bounds, work.weights,
                                    n_bound)  # fmt: skip
        n_bound = speed_row_into(Xd, avoid, work.limits, work.bounds, work.weights, n_bound)
        n_bound = ceiling_row_into(X, Xd, avoid, work.limits, work.bounds, work.weights, n_bound)
    if stage >= 4 and avoid.observer_time > 0.0:
        d = nearest_distance(X, geometry.centers, geometry.dist, avoid.ee_on, avoid.cables_on)
        w = ramp(avoid.safety_radius - d, 0.0, avoid.observer_band)
        if w > 0.0:
            compensate_into(work.u, work.limits, work.bounds, n_bound, work.accel_error, w)
    return n_bound


@njit(cache=True, _nrt=False)
def _check_parts(Xs, Xds, dt, X0, model, goal, K, obstacles, avoid, lw, mine):
    """Whether :func:`_terms_in_parts` (all of it, into the buffers ``mine``) writes the same
    command and rows as ``avoidance_terms_into`` at every state near an obstacle, bit for bit."""
    cs, work, geometry = lw.cable, lw.avoid, lw.geometry
    for k in range(Xs.shape[0]):
        X, Xd = Xs[k], Xds[k]
        cable_state_into(X, Xd, model.anchors, model.attachments, cs, True)
        scene_geometry_rotated_into(X, cs.R, k * dt, model.anchors, model.attachments, obstacles,
                                    geometry)  # fmt: skip
        if not any_near(X, geometry.centers, geometry.dist, avoid):
            continue
        for w in (work, mine):
            main_signal_into(X, Xd, goal, K, w.u, w.u_main, w.ee_active, w.cable_active,
                             w.setpoints)  # fmt: skip
        n_ref = avoidance_terms_into(X, Xd, X0, goal, model.anchors, obstacles, avoid, geometry,
                                     cs.R, cs.P, cs.Pd, work)  # fmt: skip
        n_mine = _terms_in_parts(X, Xd, X0, goal, model, obstacles, avoid, geometry, cs, mine, 4)
        if n_mine != n_ref:
            return False
        for c in range(6):
            if mine.u[c] != work.u[c]:
                return False
        for q in range(n_ref):
            if mine.bounds[q] != work.bounds[q] or mine.weights[q] != work.weights[q]:
                return False
            for c in range(6):
                if mine.limits[q, c] != work.limits[q, c]:
                    return False
    return True


@njit(cache=True, _nrt=False)
def _replay(Xs, Xds, dt, X0, model, dist, goal, K, obstacles, avoid, lw, stage, counts):
    """The control step's parts up to ``stage`` at every state; ``counts``: states near an
    obstacle, give-ways, rows written."""
    cs, work, gw, geometry, cw = lw.cable, lw.avoid, lw.give_way, lw.geometry, lw.control
    Tc, tau = lw.tension_cmd, lw.torque_cmd
    acc = 0.0
    for k in range(Xs.shape[0]):
        X, Xd = Xs[k], Xds[k]
        cable_state_into(X, Xd, model.anchors, model.attachments, cs, True)
        scene_geometry_rotated_into(X, cs.R, k * dt, model.anchors, model.attachments, obstacles,
                                    geometry)  # fmt: skip
        if stage >= 1:  # and PLAIN
            main_signal_into(X, Xd, goal, K, work.u, work.u_main, work.ee_active,
                             work.cable_active, work.setpoints)  # fmt: skip
        near = 1 <= stage < PLAIN and any_near(X, geometry.centers, geometry.dist, avoid)
        n_bound = 0
        if stage >= 2 and near:
            counts[0] += 1
            n_bound = _terms_in_parts(X, Xd, X0, goal, model, obstacles, avoid, geometry, cs,
                                      work, stage)  # fmt: skip
            counts[2] += n_bound
        if stage >= 5:  # and PLAIN
            feedback_linearization_into(Xd, work.u, model, dist, cs.S, cs.P, cs.Pd, cs.bias, Tc,
                                        tau, cw)  # fmt: skip
        give = 6 <= stage < PLAIN and must_give_way(avoid, near, Tc, work, n_bound)
        if give and stage >= 7:
            counts[1] += 1
            if not give_way_shortcut_into(work.u, Tc, model, dist, avoid.tension_floor,
                                          work.metric, work.limits, work.bounds, work.weights,
                                          n_bound, Xd, cs.S, cs.P, cs.bias, gw, cw, Tc,
                                          tau):  # fmt: skip
                give_way_general_into(work.u, Tc, 0.0, model, dist, avoid.tension_floor,
                                      work.metric, work.limits, work.bounds, work.weights,
                                      n_bound, Xd, cs.S, cs.P, cs.Pd, cs.bias, gw, cw, Tc,
                                      tau)  # fmt: skip
        acc += Tc[0]
    return acc


def _scene_runs(sc, counts):
    """The states of ``sc``'s run under the barrier filter, checked against the filter, and
    the ``_replay`` arguments of each stage (in the order of ``STAGES``, then ``PLAIN``)."""
    res = cr.simulate(sc, warn=False)
    Xs, Xds = np.ascontiguousarray(res.X), np.ascontiguousarray(res.Xd)
    ci = sc.core_inputs(True)
    lw = integrator.loop_work(sc.robot.n_cables, len(sc.obstacles), ci.avoid.refuge_step)
    mine = integrator.loop_work(sc.robot.n_cables, len(sc.obstacles), ci.avoid.refuge_step).avoid
    assert _check_parts(Xs, Xds, sc.dt, sc.start, ci.model_hat, sc.goal, ci.K, ci.obstacles,
                        ci.avoid, lw, mine), "the parts replayed are the filter's own"  # fmt: skip
    runs = []
    for stage in [*range(len(STAGES)), PLAIN]:
        args = (Xs, Xds, sc.dt, sc.start, ci.model_hat, ci.dist, sc.goal, ci.K, ci.obstacles,
                ci.avoid, lw, stage, counts)  # fmt: skip
        _replay(*args)  # compile or load the cache
        runs.append(args)
    return Xs.shape[0], runs


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    hard_help = ("replay the hard campaign's three-obstacle cases of this seed (of 40 drawn, "
                 "its settings and law) instead of bench_avoidance's scene")  # fmt: skip
    ap.add_argument("--hard-seed", type=int, default=None, help=hard_help)
    ap.add_argument("--rounds", type=int, default=21, help="rounds (default 21)")
    args = ap.parse_args()
    if args.hard_seed is None:
        three = three_obstacles()
        scenes = [three.with_changes(avoidance=dataclasses.replace(three.avoidance, law="cbf"))]
        what = "the barrier filter's run"
    else:
        from cablerobot import campaign_hard as ch

        cases = [c for c in ch.draw_cases(40, seed=args.hard_seed) if len(c.obstacles) == 3]
        scenes = [ch.case_scenario(c, "cbf") for c in cases]
        what = f"the hard campaign's {len(scenes)} three-obstacle cases of seed {args.hard_seed}"
    counts = np.zeros(3, np.int64)
    scene_runs = [_scene_runs(sc, counts) for sc in scenes]
    n = sum(k for k, _ in scene_runs)
    print(f"{n} states of {what}; us per state, median of {args.rounds} rounds "
          "(the stages alternating)")  # fmt: skip
    n_stage = len(STAGES) + 1
    times = [[[] for _ in range(n_stage)] for _ in scene_runs]
    for _ in range(args.rounds):
        for (_, runs), ts in zip(scene_runs, times, strict=True):
            for stage_args, t in zip(runs, ts, strict=True):
                t0 = time.perf_counter()
                _replay(*stage_args)
                t.append(time.perf_counter() - t0)
    med = [1e6 * sum(statistics.median(ts[st]) for ts in times) / n for st in range(n_stage)]
    for stage, name in enumerate(STAGES):
        part = "" if stage == 0 else f" ({med[stage] - med[stage - 1]:+.2f})"
        print(f"{stage} {name}: {med[stage]:.2f}{part}")
    t_filter, t_plain = med[len(STAGES) - 1], med[PLAIN]
    print(f"geometry and the plain regulator's control: {t_plain:.2f}; the filter's control "
          f"adds {t_filter - t_plain:.2f}")  # fmt: skip
    counts[:] = 0
    for _, runs in scene_runs:
        _replay(*runs[len(STAGES) - 1])
    print(f"near an obstacle at {counts[0] / n:.0%} of the states, giving way at "
          f"{counts[1] / n:.0%}, {counts[2] / max(counts[0], 1):.1f} rows each")  # fmt: skip


if __name__ == "__main__":
    main()
