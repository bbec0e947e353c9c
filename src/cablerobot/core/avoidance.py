"""Online adaptive obstacle avoidance, Eq. (8)–(17) and (22): settings, buffers and dispatch.

The obstacles and their geometry are in :mod:`cablerobot.core.scene`; the two laws that share
Eq. (8)–(17) in :mod:`cablerobot.core.avoidance_paper` (``LAW_PAPER``: the paper as the
project reads it) and :mod:`cablerobot.core.avoidance_guarded` (``LAW_GUARDED``: the same
signals with the changes that make it safe on a suspended robot); the barrier-function safety
filter over the guarded law's signals in :mod:`cablerobot.core.avoidance_cbf` (``LAW_CBF``).
This module holds what they share: the settings (:class:`AvoidSettings`), the per-run buffers
(:class:`AvoidWork`) and :func:`avoidance_input_into`, which computes the main signal of
Eq. (5) and, once an obstacle is within a safety sphere, hands over to the chosen law.
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from .accel_observer import compensate_into, nearest_distance
from .avoidance_cbf import KEPT_WEIGHT, barrier_rows_into, ceiling_row_into, speed_row_into
from .avoidance_guarded import Threats, guarded_input_into, threat_buffers
from .avoidance_paper import paper_input_into
from .avoidance_threat import ramp
from .control import add_regulator_input
from .give_way import PENALTY_WEIGHT
from .linalg import min_of
from .penalty_rows import breaks_rows
from .rotation import euler_rate_matrix, euler_rate_matrix_dot, rotation_matrix
from .vec3 import norm, sub, vec

LAW_PAPER = 0
LAW_GUARDED = 1
LAW_CBF = 2
#: rotational accelerations weigh as the translation they give at this radius [m], in the
#: metric in which a tension-infeasible command gives way (a constant of the guarded law)
ROTATION_LEVER = 3.0
#: stands in for R, P and Ṗ where the law does not read them (built once, not per call)
_UNUSED_MAP = np.zeros((3, 3))


class AvoidSettings(NamedTuple):
    """Settings of the avoidance controller, as the core sees them.

    Built by :meth:`cablerobot.obstacles.AvoidanceSettings.pack` (or
    :func:`cablerobot.obstacles.no_avoidance`).
    """

    ee_on: bool  #: end-effector terms on
    cables_on: bool  #: cable terms on
    safety_radius: float  #: RR, the safety-sphere radius [m]
    c_alpha: float  #: α(d) = c_alpha·d of the end-effector (Eq. (9)), d the centre distance
    c_alpha_cable: float  #: α_c(d) = c_alpha_cable·d of the cables (Eq. (14))
    alpha_offset: float  #: subtracted from α(d)'s d, floored at 0 (r_ee: from the sphere) [m]
    t_min: float  #: smallest cable parameter for the lever rule (Eq. (15))
    d_floor: float  #: distance below which Eq. (17)'s k_o stops growing [m]
    ee_radius: float  #: r_ee, the end-effector's enclosing sphere [m]
    K_o: np.ndarray  #: (6, 12) LQR gain of the temporary set point (Eq. (10))
    law: int  #: LAW_PAPER, LAW_GUARDED or LAW_CBF
    margin: float  #: guarded law: clearance its set points and standoff keep [m]
    brake_limit: float  #: guarded law: largest braking acceleration a_max [m/s²]
    tension_floor: float  #: guarded law: smallest tension commanded near an obstacle [N]
    alpha_cap: float  #: paper's law: largest α(d) of a temporary set point [m] (inf: as printed)
    barrier_rate: float  #: barrier filter: k of ḧ + 2kḣ + k²h ≥ 0 [1/s]
    barrier_margin: float  #: barrier filter: δ, the clearance its barriers keep [m]
    barrier_accel_error: float  #: barrier filter: acceleration error it is robust to [m/s²]
    smoothing: float  #: guarded law: time constant of its command low-pass (0: none) [s]
    observer_time: float  #: barrier filter: time constant of its acceleration-error estimate [s]
    observer_band: float  #: barrier filter: depth over which the estimate's share fades in [m]
    speed_limit: float  #: barrier filter: end-effector speed its speed barrier keeps [m/s] (inf)
    ceiling: float  #: barrier filter: least ĝ·x its ceiling barrier keeps [m] (inf: none)
    down: np.ndarray  #: (3,) ĝ, gravity's unit vector, world frame (the ceiling's normal)
    refuge_horizon: float  #: barrier filter: H of its refuges' sweep prediction [s] (0: none)
    refuge_margin: float  #: barrier filter: sweep clearance a refuge (and the goal) keeps [m]
    refuge_step: float  #: barrier filter: spacing of the refuge lattice [m]
    escape_on: bool  #: barrier filter with refuges: escape a stall by a via pose
    slide_hand: bool  #: barrier filter: a slide keeps its side (``keep_hand``)


class AvoidWork(NamedTuple):
    """Buffers of :func:`avoidance_input_into`, reused at every control step of a run."""

    u: np.ndarray  #: (6,) the combined regulator input [m/s², rad/s²]
    u_main: np.ndarray  #: (6,) the main signal alone, −K [X − X_f; Ẋ] (Eq. (5))
    ee_active: np.ndarray  #: (m,) 1.0 where obstacle j's end-effector term acted
    cable_active: np.ndarray  #: (m, n) 1.0 where cable i's term for obstacle j acted
    setpoints: np.ndarray  #: (m, 3) end-effector temporary set points (NaN when inactive) [m]
    threats: Threats  #: Threats of the guarded law, m·(n + 1) + 1 rows
    metric: np.ndarray  #: (6, 6) metric of the tension-feasible give-way (constant)
    limits: np.ndarray  #: (k, 6) rows E of the approach and barrier bounds E·u ≤ bound
    bounds: np.ndarray  #: (k,) their right-hand sides
    weights: np.ndarray  #: (k,) each row's penalty weight in the give-way
    T_held: np.ndarray  #: (n,) guarded law: the tensions it commanded last, low-passed [N]
    tau_held: np.ndarray  #: (n,) … and the torques [N·m]
    accel_error: np.ndarray  #: (6,) barrier filter: estimate Δ̂ of Ẍ − v (accel_observer)
    last_rate: np.ndarray  #: (6,) Ẋ at the last control step
    last_cmd: np.ndarray  #: (6,) the command sent at the last control step
    observed: np.ndarray  #: (1,) control steps observed in this run (0: start afresh)
    hand: np.ndarray  #: (m, 3) with ``slide_hand``: the last slide tangent round obstacle j (0)


@njit(cache=True)
def avoidance_workspace(m, n):
    """An :class:`AvoidWork` for ``m`` obstacles and ``n`` cables."""
    k = m * (n + 1) + 1  # every threat's approach bound and the fall limit
    kb = k + m * (n + 1) + 2  # and every part's barrier, the speed barrier and the ceiling
    metric = np.eye(6)
    for i in range(3, 6):
        metric[i, i] = ROTATION_LEVER * ROTATION_LEVER
    return AvoidWork(np.zeros(6), np.zeros(6), np.zeros(m), np.zeros((m, n)),
                     np.full((m, 3), np.nan), threat_buffers(k), metric, np.zeros((kb, 6)),
                     np.zeros(kb), np.full(kb, PENALTY_WEIGHT), np.zeros(n), np.zeros(n),
                     np.zeros(6), np.zeros(6), np.zeros(6), np.zeros(1),
                     np.zeros((m, 3)))  # fmt: skip


@njit(cache=True)
def avoidance_input_into(X, Xd, X_start, X_goal, K, anchors, obstacles, avoid, geometry, work):
    """Combined regulator input: main set point plus every active avoidance term (Eq. (11), (17)).

    Outside every safety sphere this is ``u* = −K [X − X_f; Ẋ]`` (Eq. (5)). Each threat
    (the end-effector, or a cable, within ``RR`` of an obstacle) contributes
    ``k_o · (−K_o [X − X₂e; Ẋ])`` with its own temporary set point ``X₂e`` (translation shifted,
    orientation target unchanged) and Eq. (17)'s gain ``k_o``. The paper's law weights the main
    signal by ``k_e = d/RR`` of the closest threat; the guarded law applies each threat's ``k_e``
    to the main signal's approach towards it and brakes a closing threat. Nothing is allocated.

    Parameters
    ----------
    X, Xd : ndarray, shape (6,)
        Pose and pose rate.
    X_start, X_goal : ndarray, shape (6,)
        Start point (Eq. (8)'s ``X₀``) and set point.
    K : ndarray, shape (6, 12)
        Main regulator gain.
    anchors : ndarray, shape (n, 3)
        Cable anchors, world frame [m].
    obstacles : Obstacles
    avoid : AvoidSettings
    geometry : Geometry
        :func:`cablerobot.core.scene.scene_geometry` at ``X`` and the current time.
    work : AvoidWork
        Written: ``u``, ``u_main``, the activity flags, the set points and (guarded law) the
        approach bounds ``limits[q]·u ≤ bounds[q]``, ``q < n_bound``.

    Returns
    -------
    near : bool
        Some obstacle is within a safety sphere (an avoidance law acted).
    n_bound : int
        Approach bounds in use, for
        :func:`cablerobot.core.give_way.tension_feasible_command` (0 for the paper's law).
    """
    m = obstacles.radius.shape[0]
    main_signal_into(X, Xd, X_goal, K, work.u, work.u_main, work.ee_active, work.cable_active,
                     work.setpoints)  # fmt: skip
    if not (avoid.ee_on or avoid.cables_on) or m == 0:
        return False, 0
    if not any_near(X, geometry.centers, geometry.dist, avoid):
        return False, 0  # nothing within any safety sphere: the main signal alone (Eq. (5))
    R = P = Pd = _UNUSED_MAP  # only the barrier filter reads these
    if avoid.law == LAW_CBF:
        R = rotation_matrix(X[3:6])
        P = euler_rate_matrix(X[3:6])
        Pd = euler_rate_matrix_dot(X[3:6], Xd[3:6])
    return True, avoidance_terms_into(X, Xd, X_start, X_goal, anchors, obstacles, avoid,
                                      geometry, R, P, Pd, work)  # fmt: skip


@njit(cache=True, inline="always")
def main_signal_into(X, Xd, X_goal, K, u, u_main, ee_active, cable_active, setpoints):
    """The main signal ``u* = −K [X − X_f; Ẋ]`` (Eq. (5)) into ``u_main`` and ``u``, and every
    avoidance flag and set point cleared (the first part of :func:`avoidance_input_into`)."""
    for k in range(6):
        u_main[k] = 0.0
    add_regulator_input(X, Xd, vec(X_goal), X_goal, K, 1.0, u_main)
    for k in range(6):
        u[k] = u_main[k]
    # explicit loops: in the hot loop numba's slice fills cost more than the work
    for j in range(cable_active.shape[0]):
        ee_active[j] = 0.0
        for i in range(cable_active.shape[1]):
            cable_active[j, i] = 0.0
        for i in range(3):
            setpoints[j, i] = np.nan


@njit(cache=True, inline="always")
def any_near(X, centers, dists, avoid):
    """Whether some obstacle is within the safety sphere ``RR`` of the end-effector (with its
    terms on) or of a cable (with theirs on): where an avoidance law acts at all."""
    RR = avoid.safety_radius
    for j in range(centers.shape[0]):
        d0, d1, d2 = centers[j, 0] - X[0], centers[j, 1] - X[1], centers[j, 2] - X[2]
        if avoid.ee_on and d0 * d0 + d1 * d1 + d2 * d2 < RR * RR:
            return True
        if avoid.cables_on:
            for i in range(dists.shape[1]):
                if dists[j, i] < RR:
                    return True
    return False


@njit(cache=True, inline="always")
def avoidance_terms_into(X, Xd, X_start, X_goal, anchors, obstacles, avoid, geometry, R, P,
                         Pd, work):  # fmt: skip
    """The avoidance law's part of :func:`avoidance_input_into`, once :func:`any_near` holds:
    ``work.u`` becomes the combined input; returns ``n_bound``. ``R``, ``P``, ``Pd`` (rotation,
    Euler-rate map and its rate at ``X``) serve the barrier filter."""
    n = anchors.shape[0]
    g = vec(X_goal)
    p = vec(X)
    V1 = sub(vec(X_start), p)
    V1f = sub(p, g)
    d_ie = norm(V1)
    work.u[:] = 0.0  # the avoidance terms; each law adds the main signal with its weight
    if avoid.law == LAW_PAPER:
        paper_input_into(X, Xd, X_goal, V1, V1f, d_ie, anchors, obstacles, avoid, geometry, work)
        return 0
    ta0, ta1, ta2 = -p[0], -p[1], -p[2]
    for i in range(n):
        ta0 += anchors[i, 0] / n
        ta1 += anchors[i, 1] / n
        ta2 += anchors[i, 2] / n
    n_bound = guarded_input_into(X, Xd, X_goal, V1, V1f, (ta0, ta1, ta2), d_ie, anchors,
                                 obstacles, avoid, geometry, work,
                                 avoid.law != LAW_CBF)  # fmt: skip
    for q in range(n_bound):
        work.weights[q] = PENALTY_WEIGHT  # a barrier row may have been here at the last step
    if avoid.law == LAW_CBF:
        n_bound = barrier_rows_into(X, Xd, R, P, Pd, anchors, obstacles.radius, geometry, avoid,
                                    work.limits, work.bounds, work.weights, n_bound)  # fmt: skip
        n_bound = speed_row_into(Xd, avoid, work.limits, work.bounds, work.weights, n_bound)
        n_bound = ceiling_row_into(X, Xd, avoid, work.limits, work.bounds, work.weights, n_bound)
        if avoid.observer_time > 0.0:
            d = nearest_distance(X, geometry.centers, geometry.dist, avoid.ee_on, avoid.cables_on)
            w = ramp(avoid.safety_radius - d, 0.0, avoid.observer_band)
            if w > 0.0:
                compensate_into(work.u, work.limits, work.bounds, n_bound, work.accel_error, w)
    return n_bound


@njit(cache=True, inline="always")
def must_give_way(avoid, near, T_u, work, n_bound):
    """True where the command ``work.u`` (tensions ``T_u``) must give way
    (:func:`cablerobot.core.give_way.give_way_into`): near an obstacle, under the guarded law
    where a tension falls below the floor, under the barrier filter also where a barrier row is
    broken.
    """
    if not near or avoid.law == LAW_PAPER:
        return False
    if min_of(T_u) < avoid.tension_floor:
        return True
    return avoid.law == LAW_CBF and breaks_rows(work.u, work.limits, work.bounds, work.weights,
                                                n_bound, KEPT_WEIGHT)  # fmt: skip


@njit(cache=True, inline="always")
def smooth_command_into(avoid, near, period, T, tau, work, smoothed_before):
    """Guarded law: its commanded tensions and torques low-passed while it acts.

    ``T ← T_held + β (T − T_held)`` and the same for ``τ``, ``β = h / (τ_s + h)``: the
    zero-order-hold form of a first-order low-pass of time constant ``τ_s =
    avoid.smoothing`` at the control period ``h``. The wall inside the standoff switches in
    within a few samples and the give-way's active set changes as a cable reaches the tension
    floor; both leave sample-rate spikes in the command, which real motors and cables would
    not follow. A convex combination of two commands within the tension limits and above the
    floor stays within them, so the filter keeps what the give-way ensured. On the first
    sample where the law acts the command passes unchanged (the filter starts from it); away
    from every obstacle, under the paper's law and under the barrier filter (whose rows a
    lagged command would break) nothing is filtered.

    Parameters
    ----------
    avoid : AvoidSettings
    near : bool
        An avoidance law acts at this control step.
    period : float
        Control period ``h`` [s].
    T, tau : ndarray, shape (n,)
        This step's command (tensions [N], torques [N·m]); filtered in place.
    work : AvoidWork
        ``T_held``, ``tau_held``: the last filtered command, rewritten.
    smoothed_before : bool
        This function returned True at the previous control step.

    Returns
    -------
    bool
        Whether the filter acts at this step (pass it back as ``smoothed_before``).
    """
    if not (near and avoid.law == LAW_GUARDED and avoid.smoothing > 0.0):
        return False
    if smoothed_before:
        beta = period / (avoid.smoothing + period)
        for i in range(T.shape[0]):
            T[i] = work.T_held[i] + beta * (T[i] - work.T_held[i])
            tau[i] = work.tau_held[i] + beta * (tau[i] - work.tau_held[i])
    for i in range(T.shape[0]):
        work.T_held[i] = T[i]
        work.tau_held[i] = tau[i]
    return True


@njit(cache=True)
def avoidance_input(X, Xd, X_start, X_goal, K, anchors, obstacles, avoid, geometry):
    """:func:`avoidance_input_into` with fresh buffers; returns ``(work, near, n_bound)``."""
    work = avoidance_workspace(obstacles.radius.shape[0], anchors.shape[0])
    near, n_bound = avoidance_input_into(X, Xd, X_start, X_goal, K, anchors, obstacles, avoid,
                                         geometry, work)  # fmt: skip
    return work, near, n_bound
