"""Run many scenarios of one robot in batches, keeping each run's outcome only.

:func:`simulate_batch` is what campaigns call instead of :func:`~cablerobot.simulation.simulate`
per case: scenarios that share the robot, the loads, the controller and the timing (and the
number of obstacles and waypoints) go through :func:`cablerobot.core.batch.run_batch`
together, which reuses one set of logs for all and keeps, per run, what a campaign reports. Each
outcome equals the one ``simulate`` gives for that scenario alone, bit for bit (tested).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .compiled_cache import recovering
from .core import batch as core_batch
from .core.integrator import STATUS_OK
from .errors import ConfigError, SimulationError
from .simulation import status_name

if TYPE_CHECKING:
    from collections.abc import Sequence

    from .scenario import Scenario

__all__ = ["simulate_batch"]


def _packed(sc, avoidance):
    """The core's inputs of one scenario (:class:`~cablerobot.scenario.CoreInputs`)."""
    if sc.digital is not None:
        raise ConfigError(f"{sc.name}: simulate_batch runs the continuous loop only, not digital")
    return sc.core_inputs(avoidance)


def _group_key(ci):
    """Bytes that the inputs of runs that can share one batch have in common: every
    input but the obstacles, and the obstacles' shapes (the batch stacks those)."""
    shared = tuple(v for f, v in ci._asdict().items() if f != "obstacles")
    return _signature(shared) + _signature(tuple(np.shape(f) for f in ci.obstacles))


def _signature(value):
    """Bytes that two equal core inputs share (arrays by shape, dtype and content)."""
    if isinstance(value, tuple):
        return b"(" + b",".join(_signature(v) for v in value) + b")"
    a = np.asarray(value)
    return f"{a.dtype}{a.shape}".encode() + a.tobytes()


def _stack(obstacle_sets):
    """:class:`~cablerobot.core.batch.BatchObstacles` of same-shaped ``Obstacles``."""
    return core_batch.BatchObstacles(
        *(np.ascontiguousarray(np.stack([getattr(o, f) for o in obstacle_sets])) for f in
          ("radius", "wp_start", "wp_times", "wp_points", "velocity_after"))
    )  # fmt: skip


def _row(sc, out, b):
    """The outcome dict of run ``b`` (the fields of :func:`cablerobot.campaign.outcome`)."""
    status, k_end = int(out.status[b]), int(out.k_end[b])
    if k_end < 0:
        raise SimulationError(
            f"{sc.name}: the run cannot take its first sample ({status_name(status)} at t = 0)"
        )
    err = out.final_pose[b] - sc.goal
    collided = bool(out.first_collision[b] >= 0)
    what = None
    if collided:
        j, i = int(out.collision_obstacle[b]) + 1, int(out.collision_cable[b])
        what = f"end-effector with obstacle {j}" if i < 0 else f"cable {i + 1} with obstacle {j}"
    has_obstacles = bool(sc.obstacles)
    return {
        "status": status_name(status),
        "ok": status == STATUS_OK,
        "min_ee_clearance": float(out.min_ee_clearance[b]) if has_obstacles else None,
        "min_cable_clearance": float(out.min_cable_clearance[b]) if has_obstacles else None,
        "collided": collided,
        "first_collision": what,
        "final_error": float(np.linalg.norm(err[:3])),
        "min_tension": float(out.min_tension[b]),
        "slack": bool(out.min_tension[b] < 0),
    }


@recovering
def simulate_batch(scenarios: Sequence[Scenario], *, avoidance: bool = True) -> list[dict]:
    """Simulate scenarios in compiled batches; one outcome dict per scenario, in order.

    Parameters
    ----------
    scenarios : sequence of Scenario
        Continuous-loop scenarios (no ``digital`` block). Those that share the robot model,
        loads, gains, tension distribution, avoidance settings, timing and the shapes of their
        obstacles run in one batch (each run one compiled call); any mix is accepted.
    avoidance : bool
        As in :func:`~cablerobot.simulation.simulate`.

    Returns
    -------
    list of dict
        Per scenario: ``status`` (the summary's status name), ``ok`` (the run completed),
        ``min_ee_clearance``, ``min_cable_clearance`` [m] (None without obstacles),
        ``collided``, ``first_collision`` (which part met which obstacle first, or None),
        ``final_error`` (final position error norm [m]), ``min_tension`` [N] and ``slack``.
    """
    packed = [_packed(sc, avoidance) for sc in scenarios]
    groups = {}
    for index, ci in enumerate(packed):
        groups.setdefault(_group_key(ci), []).append(index)
    rows = [None] * len(scenarios)
    for indices in groups.values():
        ci = packed[indices[0]]
        X0s = np.ascontiguousarray([scenarios[i].start for i in indices], dtype=float)
        goals = np.ascontiguousarray([scenarios[i].goal for i in indices], dtype=float)
        obstacles = _stack([packed[i].obstacles for i in indices])
        out = core_batch.run_batch(X0s, goals, ci.plant, ci.model_hat, ci.dist, ci.K, obstacles,
                                   ci.avoid, ci.loop)  # fmt: skip
        for b, i in enumerate(indices):
            rows[i] = _row(scenarios[i], out, b)
    return rows
