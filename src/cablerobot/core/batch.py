"""Many closed-loop runs of one robot, one after another, keeping only each run's outcome.

A campaign or a sweep runs thousands of short simulations that differ in start, goal and
obstacles only. :func:`run_batch` integrates them one after another, each in one compiled call
(:func:`cablerobot.core.integrator.run_closed_loop_into`), each run reduced to its
:class:`~cablerobot.core.logs.RunExtremes` as it goes and logged into one row only, and
keeps an :class:`Outcomes` row per run, so that a worker writes no logs beyond its cache. Each
run is the same computation, bit for bit, as :func:`cablerobot.core.integrator.run_closed_loop`
on that run alone.
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from .integrator import run_closed_loop_into
from .logs import extremes_buffers, log_buffers
from .scene import Obstacles


class BatchObstacles(NamedTuple):
    """The :class:`~cablerobot.core.scene.Obstacles` of ``B`` runs, stacked on a first axis.

    Every run has the same number ``m`` of obstacles and ``K`` of waypoints (runs that differ
    go in different batches); row ``b`` of each field is run ``b``'s field.
    """

    radius: np.ndarray  #: (B, m) [m]
    wp_start: np.ndarray  #: (B, m + 1) int64
    wp_times: np.ndarray  #: (B, K) [s]
    wp_points: np.ndarray  #: (B, K, 3) [m]
    velocity_after: np.ndarray  #: (B, m, 3) [m/s]


class Outcomes(NamedTuple):
    """What a campaign keeps of each run, one row per run (``B`` rows)."""

    status: np.ndarray  #: (B,) int64, the run's ``STATUS_*`` code
    k_end: np.ndarray  #: (B,) int64, index of its last valid sample (−1: none)
    final_pose: np.ndarray  #: (B, 6) pose at the last valid sample [m, rad]
    min_tension: np.ndarray  #: (B,) lowest plant tension over the run [N]
    min_ee_clearance: np.ndarray  #: (B,) lowest end-effector clearance [m] (inf: no obstacle)
    min_cable_clearance: np.ndarray  #: (B,) lowest cable clearance [m] (inf: no obstacle)
    first_collision: np.ndarray  #: (B,) int64, first sample with a clearance ≤ 0 (−1: none)
    collision_cable: np.ndarray  #: (B,) int64, its cable (0-based; −1: the end-effector)
    collision_obstacle: np.ndarray  #: (B,) int64, its obstacle (0-based; −1: none)


@njit(cache=True)
def outcome_buffers(B):
    """:class:`Outcomes` for ``B`` runs (the clearances start at +inf, collisions at −1)."""
    return Outcomes(np.zeros(B, np.int64), np.full(B, -1, np.int64), np.full((B, 6), np.nan),
                    np.full(B, np.nan), np.full(B, np.inf), np.full(B, np.inf),
                    np.full(B, -1, np.int64), np.full(B, -1, np.int64),
                    np.full(B, -1, np.int64))  # fmt: skip


@njit(cache=True)
def reduce_run(ext, last_pose, k_end, out, b):
    """Write row ``b`` of ``out`` from a run's :class:`~cablerobot.core.logs.RunExtremes`
    ``ext`` and the pose of its last valid sample ``k_end`` (nothing but ``k_end`` for −1)."""
    out.k_end[b] = k_end
    if k_end < 0:
        return
    out.final_pose[b] = last_pose
    out.min_tension[b] = ext.min_tension[0]
    out.min_ee_clearance[b] = ext.min_ee_clearance[0]
    out.min_cable_clearance[b] = ext.min_cable_clearance[0]
    out.first_collision[b] = ext.first_collision[0]
    out.collision_obstacle[b] = ext.collision_obstacle[0]
    out.collision_cable[b] = ext.collision_cable[0]


def run_batch(X0s, goals, plant, model_hat, dist, K, obstacles, avoid, loop):
    """Run ``B`` closed loops of one robot and controller; returns their :class:`Outcomes`.

    The loop over the runs is Python's, each run one compiled call with the buffers made
    here once. Compiled as a whole, the batch took its own compilation (29.6 s on a slow
    machine: numba optimised the closed loop's module again, linked into it) even where the
    closed loop was cached; called from Python, a run costs nothing measurable beyond its
    stepping (a 1000-run campaign: 17.5 s, against 18.3 s compiled whole).

    Parameters
    ----------
    X0s, goals : ndarray, shape (B, 6)
        Start pose and set point of each run (each starts at rest).
    plant, model_hat, dist, K, avoid, loop
        As :func:`cablerobot.core.integrator.run_closed_loop`, shared by every run.
    obstacles : BatchObstacles
        Each run's obstacles.
    """
    B = X0s.shape[0]
    n = plant.anchors.shape[0]
    m = obstacles.radius.shape[1]
    # one row of logs for every run: each run reduces to its RunExtremes as it goes, and only
    # its last sample's pose is read from the logs
    logs = log_buffers(1, n, m)
    ext = extremes_buffers()
    out = outcome_buffers(B)
    Xd0 = np.zeros(6)
    for b in range(B):
        obs = Obstacles(obstacles.radius[b], obstacles.wp_start[b], obstacles.wp_times[b],
                        obstacles.wp_points[b], obstacles.velocity_after[b])  # fmt: skip
        status, k_end = run_closed_loop_into(X0s[b], Xd0, plant, model_hat, dist, goals[b], K,
                                             obs, avoid, loop, logs, ext)  # fmt: skip
        out.status[b] = status
        reduce_run(ext, logs.X[0], k_end, out, b)
    return out
