"""What a closed-loop run records: its logs, one row per sample, and its running extremes.

:class:`Logs` names every signal the loops of :mod:`cablerobot.core.integrator` and
:mod:`cablerobot.core.digital_loop` write at each sample; :class:`RunExtremes` what a campaign
keeps of a run, folded in sample by sample (:func:`note_sample`), so that a batch of runs
(:mod:`cablerobot.core.batch`) needs no logs beyond one row.
"""

from typing import NamedTuple

import numpy as np
from numba import njit


class Logs(NamedTuple):
    """Every signal of a run, one row per sample (``n_steps + 1`` rows; see ``k_end``).

    The closed loop writes sample ``k`` into row ``k % rows``: logs with fewer rows keep the
    run's last samples (:func:`cablerobot.core.integrator.run_closed_loop_into`).
    """

    X: np.ndarray  #: (k, 6) pose [m, rad]
    Xd: np.ndarray  #: (k, 6) pose rate [m/s, rad/s]
    Xdd: np.ndarray  #: (k, 6) pose acceleration [m/s², rad/s²]
    q: np.ndarray  #: (k, n) cable lengths [m]
    T: np.ndarray  #: (k, n) plant cable tensions [N]
    T_cmd: np.ndarray  #: (k, n) commanded tensions [N]
    tau: np.ndarray  #: (k, n) motor torques [N·m]
    omega: np.ndarray  #: (k, n) drum speeds β̇ [rad/s]
    ee_clearance: np.ndarray  #: (k, m) signed end-effector clearance to each obstacle [m]
    cable_clearance: np.ndarray  #: (k, m, n) signed clearance of each cable [m]
    ee_active: np.ndarray  #: (k, m) 1.0 where the end-effector term acted
    cable_active: np.ndarray  #: (k, m, n) 1.0 where a cable term acted
    setpoints: np.ndarray  #: (k, m, 3) temporary set points (NaN when inactive) [m]
    wrench_residual: np.ndarray  #: (k,) ‖S_Jᵀ T_cmd + w‖ where the wrench was infeasible, else 0
    target: np.ndarray  #: (k, 3) where the command steered: the goal, or a refuge [m]


class RunExtremes(NamedTuple):
    """What a run's logs reduce to for a campaign, kept up to date at every logged sample.

    Each field is an array of one element (so that the loop can write it). Filled by
    :func:`note_sample`; :mod:`cablerobot.core.batch` reads it instead of the logs, so that a
    batch can log into a few rows only
    (:func:`cablerobot.core.integrator.run_closed_loop_into`).
    """

    min_tension: np.ndarray  #: (1,) lowest plant tension so far [N] (+inf before a sample)
    min_ee_clearance: np.ndarray  #: (1,) lowest end-effector clearance [m] (inf: no obstacle)
    min_cable_clearance: np.ndarray  #: (1,) lowest cable clearance [m] (inf: no obstacle)
    first_collision: np.ndarray  #: (1,) int64, first sample with a clearance ≤ 0 (−1: none)
    collision_obstacle: np.ndarray  #: (1,) int64, the obstacle met there (0-based; −1: none)
    collision_cable: np.ndarray  #: (1,) int64, the cable (0-based; −1: the end-effector)


@njit(cache=True)
def extremes_buffers():
    """A :class:`RunExtremes` before any sample."""
    return RunExtremes(np.full(1, np.inf), np.full(1, np.inf), np.full(1, np.inf),
                       np.full(1, -1, np.int64), np.full(1, -1, np.int64),
                       np.full(1, -1, np.int64))  # fmt: skip


@njit(cache=True, inline="always")
def reset_extremes(ext):
    """:class:`RunExtremes` ``ext`` back to its state before any sample."""
    ext.min_tension[0] = np.inf
    ext.min_ee_clearance[0] = np.inf
    ext.min_cable_clearance[0] = np.inf
    ext.first_collision[0] = -1
    ext.collision_obstacle[0] = -1
    ext.collision_cable[0] = -1


@njit(cache=True, inline="always")
def note_sample(ext, k, T, ce, cc):
    """Fold sample ``k`` (plant tensions ``T`` (n,), clearances ``ce`` (m,), ``cc`` (m, n))
    into the :class:`RunExtremes` ``ext``.

    The first collision is named as :func:`cablerobot.simulation.summarize_obstacles` names
    it: at the first sample with a clearance ≤ 0, the end-effector's nearest obstacle if the
    end-effector touches one, else the (obstacle, cable) pair of least clearance (first in C
    order on ties).
    """
    for i in range(T.shape[0]):
        if T[i] < ext.min_tension[0]:
            ext.min_tension[0] = T[i]
    m, n = cc.shape
    hit = False
    for j in range(m):
        if ce[j] < ext.min_ee_clearance[0]:
            ext.min_ee_clearance[0] = ce[j]
        hit = hit or ce[j] <= 0.0
        for i in range(n):
            if cc[j, i] < ext.min_cable_clearance[0]:
                ext.min_cable_clearance[0] = cc[j, i]
            hit = hit or cc[j, i] <= 0.0
    if not hit or ext.first_collision[0] >= 0:
        return
    ext.first_collision[0] = k
    j_ee = 0
    for j in range(1, m):
        if ce[j] < ce[j_ee]:
            j_ee = j
    if ce[j_ee] <= 0.0:
        ext.collision_obstacle[0] = j_ee
        return
    jb, ib = 0, 0
    for j in range(m):
        for i in range(n):
            if cc[j, i] < cc[jb, ib]:
                jb, ib = j, i
    ext.collision_obstacle[0] = jb
    ext.collision_cable[0] = ib


@njit(cache=True)
def log_buffers(n_rows, n, m):
    """Uninitialised :class:`Logs` for ``n_rows`` samples, ``n`` cables, ``m`` obstacles."""
    return Logs(np.empty((n_rows, 6)), np.empty((n_rows, 6)), np.empty((n_rows, 6)),
                np.empty((n_rows, n)), np.empty((n_rows, n)), np.empty((n_rows, n)),
                np.empty((n_rows, n)), np.empty((n_rows, n)), np.empty((n_rows, m)),
                np.empty((n_rows, m, n)), np.zeros((n_rows, m)), np.zeros((n_rows, m, n)),
                np.full((n_rows, m, 3), np.nan), np.zeros(n_rows),
                np.empty((n_rows, 3)))  # fmt: skip


@njit(cache=True, inline="always")
def _row_into(log, k, x):
    """``log[k] = x`` for a 1-D ``x``, as an explicit loop (numba's row assignment is slower)."""
    for i in range(x.shape[0]):
        log[k, i] = x[i]


@njit(cache=True, inline="always")
def record_sample(logs, k, X, Xd, Xdd, q, T, Tc, tau, omega, residual, work, ce, cc, target):
    """Write row ``k`` of every log (``ce``, ``cc``: the clearances, shape (m,), (m, n);
    ``work``: the avoidance law's :class:`~cablerobot.core.avoidance.AvoidWork`; ``target``:
    the pose the command steered to)."""
    record_row(logs, k, X, Xd, Xdd, q, T, Tc, tau, omega, residual, work.ee_active,
               work.cable_active, work.setpoints, ce, cc, target)  # fmt: skip


@njit(cache=True, inline="always")
def record_row(logs, k, X, Xd, Xdd, q, T, Tc, tau, omega, residual, ee_active, cable_active,
               setpoints, ce, cc, target):  # fmt: skip
    """:func:`record_sample` with the avoidance flags and set points passed as arrays.

    Explicit loops and no structure beyond ``logs``: numba's row assignments and the
    reference counts of a whole :class:`~cablerobot.core.avoidance.AvoidWork` cost the hot
    loop about 150 ns per sample (measured on this function alone).
    """
    _row_into(logs.X, k, X)
    _row_into(logs.Xd, k, Xd)
    _row_into(logs.Xdd, k, Xdd)
    _row_into(logs.q, k, q)
    _row_into(logs.T, k, T)
    _row_into(logs.T_cmd, k, Tc)
    _row_into(logs.tau, k, tau)
    _row_into(logs.omega, k, omega)
    logs.wrench_residual[k] = residual
    for i in range(3):
        logs.target[k, i] = target[i]
    m, n = cc.shape
    for j in range(m):
        logs.ee_clearance[k, j] = ce[j]
        logs.ee_active[k, j] = ee_active[j]
        for i in range(n):
            logs.cable_clearance[k, j, i] = cc[j, i]
            logs.cable_active[k, j, i] = cable_active[j, i]
        for i in range(3):
            logs.setpoints[k, j, i] = setpoints[j, i]
