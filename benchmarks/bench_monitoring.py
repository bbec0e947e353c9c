"""What monitoring three obstacles costs per sample, part by part, with no avoidance law.

Run: ``python benchmarks/bench_monitoring.py [--seed S] [--cases N] [--rounds R]``.

``bench_hard_cost`` finds that monitoring the hard campaign's three obstacles, with no law at
all, costs about ×1.16 of the obstacle-free plain regulator: a sixth of the target's ×1.5
before any law runs. This script splits that into its parts. The states of the campaign law's
own runs of one seed's three-obstacle cases are replayed through the sample's monitoring, one
part added at a time (the stages alternating in each round, median over the rounds): the
cable state (which the plain regulator also computes), then the scene's geometry (3
obstacles' centres, 18 cable–obstacle distances), the clearances, the log row (one row,
reused, as the campaign's batch logs) and the running extremes.
"""

import argparse
import statistics
import time

import numpy as np
from numba import njit

import cablerobot as cr
from cablerobot import campaign_hard as ch
from cablerobot.core import integrator
from cablerobot.core.kinematics import cable_state_into
from cablerobot.core.logs import extremes_buffers, log_buffers, note_sample, record_row
from cablerobot.core.scene import clearances_of, scene_geometry_rotated_into

STAGES = ("cable state", "geometry", "clearances", "log row", "running extremes")


@njit(cache=True, _nrt=False)
def _replay(Xs, Xds, dt, model, obstacles, r_ee, lw, logs, ext, stage):
    """The sample's monitoring up to ``stage`` at every state (a sum, so nothing is dropped)."""
    cs, geometry, work = lw.cable, lw.geometry, lw.avoid
    ce, cc = lw.ee_clearance, lw.cable_clearance
    acc = 0.0
    for k in range(Xs.shape[0]):
        X, Xd = Xs[k], Xds[k]
        cable_state_into(X, Xd, model.anchors, model.attachments, cs, True)
        if stage >= 1:
            scene_geometry_rotated_into(X, cs.R, k * dt, model.anchors, model.attachments,
                                        obstacles, geometry)  # fmt: skip
        if stage >= 2:
            clearances_of(X, geometry.centers, geometry.dist, obstacles.radius, r_ee, ce, cc)
        if stage >= 3:
            record_row(logs, 0, X, Xd, Xd, cs.q, lw.tension, lw.tension_cmd, lw.torque_log,
                       lw.drum_speed, 0.0, work.ee_active, work.cable_active, work.setpoints,
                       ce, cc, lw.refuge.target)  # fmt: skip
        if stage >= 4:
            note_sample(ext, k, lw.tension_cmd, ce, cc)
        acc += cs.q[0]
    return acc


def _case_args(case):
    """The replay's arguments (without the stage) for the campaign law's run of ``case``."""
    sc = ch.case_scenario(case, "cbf")
    res = cr.simulate(sc, warn=False)
    ci = sc.core_inputs(True)
    n, m = sc.robot.n_cables, len(sc.obstacles)
    lw = integrator.loop_work(n, m, ci.avoid.refuge_step)
    lw.tension_cmd[:] = 10.0
    logs, ext = log_buffers(1, n, m), extremes_buffers()
    return (np.ascontiguousarray(res.X), np.ascontiguousarray(res.Xd), sc.dt, ci.plant,
            ci.obstacles, ci.avoid.ee_radius, lw, logs, ext)  # fmt: skip


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=4, help="campaign seed (default 4)")
    ap.add_argument("--cases", type=int, default=40, help="cases drawn (default 40)")
    ap.add_argument("--rounds", type=int, default=15, help="rounds (default 15)")
    args = ap.parse_args()
    cases = [c for c in ch.draw_cases(args.cases, seed=args.seed) if len(c.obstacles) == 3]
    runs = [_case_args(c) for c in cases]
    n = sum(r[0].shape[0] for r in runs)
    for stage in range(len(STAGES)):
        for r in runs:
            _replay(*r, stage)  # compile or load the cache
    times = [[] for _ in STAGES]
    for _ in range(args.rounds):
        for stage in range(len(STAGES)):
            t0 = time.perf_counter()
            for r in runs:
                _replay(*r, stage)
            times[stage].append(time.perf_counter() - t0)
    med = [1e6 * statistics.median(t) / n for t in times]
    print(f"{n} states of the hard campaign's {len(cases)} three-obstacle cases of seed "
          f"{args.seed}; us per state, median of {args.rounds} rounds "
          "(the stages alternating)")  # fmt: skip
    for stage, name in enumerate(STAGES):
        part = "" if stage == 0 else f" (+{med[stage] - med[stage - 1]:.3f})"
        print(f"{stage} {name}: {med[stage]:.3f}{part}")
    print(f"monitoring beyond the cable state: {med[-1] - med[0]:.3f}")


if __name__ == "__main__":
    main()
