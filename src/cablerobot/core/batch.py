"""Many closed-loop runs of one robot in one compiled call, keeping only each run's outcome.

A campaign or a sweep runs thousands of short simulations that differ in start, goal and
obstacles only. :func:`run_batch` integrates them one after another in compiled code with one
set of logs reused for all (:func:`cablerobot.core.integrator.run_closed_loop_into`) and
reduces each run to an :class:`Outcomes` row while its logs are still in memory, so that a
worker pays no Python work per run. Each run is the same computation, bit for bit, as
:func:`cablerobot.core.integrator.run_closed_loop` on that run alone.
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from .integrator import log_buffers, run_closed_loop_into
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
def reduce_run(logs, k_end, out, b):
    """Write row ``b`` of ``out`` from the logs' samples ``0 … k_end``.

    The collision is named as :func:`cablerobot.simulation.summarize_obstacles` names it: at
    the first sample with a clearance ≤ 0, the end-effector's nearest obstacle if the
    end-effector touches one, else the (obstacle, cable) pair of least clearance (first in
    C order on ties).
    """
    out.k_end[b] = k_end
    if k_end < 0:
        return
    out.final_pose[b] = logs.X[k_end]
    T = logs.T
    lo = np.inf
    for k in range(k_end + 1):
        for i in range(T.shape[1]):
            if T[k, i] < lo:
                lo = T[k, i]
    out.min_tension[b] = lo
    ee, cab = logs.ee_clearance, logs.cable_clearance
    m, n = cab.shape[1], cab.shape[2]
    if m == 0:
        return
    lo_ee, lo_cab = np.inf, np.inf
    first = -1
    for k in range(k_end + 1):
        hit = False
        for j in range(m):
            lo_ee = min(lo_ee, ee[k, j])
            hit = hit or ee[k, j] <= 0.0
            for i in range(n):
                lo_cab = min(lo_cab, cab[k, j, i])
                hit = hit or cab[k, j, i] <= 0.0
        if hit and first < 0:
            first = k
    out.min_ee_clearance[b] = lo_ee
    out.min_cable_clearance[b] = lo_cab
    out.first_collision[b] = first
    if first < 0:
        return
    j_ee = 0
    for j in range(1, m):
        if ee[first, j] < ee[first, j_ee]:
            j_ee = j
    if ee[first, j_ee] <= 0.0:
        out.collision_obstacle[b] = j_ee
        return
    jb, ib = 0, 0
    for j in range(m):
        for i in range(n):
            if cab[first, j, i] < cab[first, jb, ib]:
                jb, ib = j, i
    out.collision_obstacle[b] = jb
    out.collision_cable[b] = ib


@njit(cache=True)
def run_batch(X0s, goals, plant, model_hat, dist, K, obstacles, avoid, loop):
    """Run ``B`` closed loops of one robot and controller; returns their :class:`Outcomes`.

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
    logs = log_buffers(loop.n_steps + 1, n, m)  # one set for every run
    out = outcome_buffers(B)
    Xd0 = np.zeros(6)
    for b in range(B):
        obs = Obstacles(obstacles.radius[b], obstacles.wp_start[b], obstacles.wp_times[b],
                        obstacles.wp_points[b], obstacles.velocity_after[b])  # fmt: skip
        status, k_end = run_closed_loop_into(X0s[b], Xd0, plant, model_hat, dist, goals[b], K,
                                             obs, avoid, loop, logs)  # fmt: skip
        out.status[b] = status
        reduce_run(logs, k_end, out, b)
    return out
