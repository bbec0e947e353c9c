"""Refuges: where the barrier filter's nominal command steers while a moving obstacle would
sweep through the robot at its goal.

The barrier filter (:mod:`cablerobot.core.avoidance_cbf`) keeps every clearance from one
control step to the next, but it decides nothing about *where* the robot should be when a
crossing obstacle arrives. Where the obstacle's path runs through the cables at the goal (and
at the start), the filter can only flee, and a suspended robot flees by falling or rising
towards a workspace edge, where the obstacle catches the cables that it cannot move any
further. The cables of a suspended robot only span the space between the anchors and the
end-effector: a pose on the far side of the obstacle's path leaves that path no cable to cross.

A refuge is a pose of a fixed lattice around the goal and the start (the goal's orientation)
that the robot holds statically (its tensions, by the controller's own distribution, at least
``REFUGE_TENSION`` times the tension floor), that the filter's ceiling, if set, lets it rest
at (:func:`~cablerobot.core.avoidance_cbf.rests_below_ceiling`), and that an obstacle's
predicted sweep leaves clear. The prediction is the obstacle's present velocity held over a
horizon ``H``: obstacle ``j`` sweeps the segment ``c_j → c_j + H v_j``, and a pose's *sweep
clearance* is the least distance of its end-effector sphere and cable segments to every swept
segment, less the radii.
At every ``PLAN_EVERY`` control steps the goal's sweep clearance is checked; where it is below
the refuge margin the nominal command steers to the refuge that keeps the margin and lies
nearest, in the sum of its distances to the goal and to the present position; a refuge once
chosen is kept while it keeps the margin. The barrier filter still keeps every clearance on
the way.
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from .avoidance_cbf import rests_below_ceiling
from .control import feedback_linearization_call
from .kinematics import CableState, cable_state_buffers, cable_state_call
from .linalg import min_of
from .scene import attachment_points_into, segment_distance

#: control steps between two checks of the goal's sweep clearance
PLAN_EVERY = 20
#: a refuge holds the robot with every tension at least this many tension floors
REFUGE_TENSION = 2.0


class RefugeWork(NamedTuple):
    """The refuge lattice of one run and the choice made (:func:`refuge_work`)."""

    target: np.ndarray  #: (6,) the pose the nominal command steers to (the goal, or a refuge)
    offsets: np.ndarray  #: (k, 3) the lattice's offsets from its centre [m]
    goal_tips: np.ndarray  #: (n, 3) the attachment points at the goal, world frame [m]
    poses: np.ndarray  #: (2k, 6) the lattice: the goal, then the start, shifted by each offset
    tips: np.ndarray  #: (2k, n, 3) the attachment points at each pose, world frame [m]
    usable: np.ndarray  #: (2k,) bool, below the ceiling and held with tensions ≥ the refuge's
    goal_dist: np.ndarray  #: (2k,) each pose's distance to the goal [m] (part of its cost)
    chosen: np.ndarray  #: (1,) int64, the refuge steered to (−1: the goal; −2: lattice unset)
    cable: CableState  #: scratch of the lattice's static check
    T: np.ndarray  #: (n,) scratch tensions [N]
    tau: np.ndarray  #: (n,) scratch torques [N·m]
    zero: np.ndarray  #: (6,) zeros: a static pose's rate (the lattice's, an escape's way from rest)


@njit(cache=True)
def lattice_offsets(hx, hy, hz, step):
    """The offsets ``(ix, iy, iz) · step`` of a lattice, ``|ix| ≤ hx``, ``|iy| ≤ hy``,
    ``|iz| ≤ hz``, its centre left out: shape ((2hx+1)(2hy+1)(2hz+1) − 1, 3) [m]."""
    offsets = np.zeros(((2 * hx + 1) * (2 * hy + 1) * (2 * hz + 1) - 1, 3))
    c = 0
    for ix in range(-hx, hx + 1):
        for iy in range(-hy, hy + 1):
            for iz in range(-hz, hz + 1):
                if ix == 0 and iy == 0 and iz == 0:
                    continue
                offsets[c, 0], offsets[c, 1], offsets[c, 2] = ix * step, iy * step, iz * step
                c += 1
    return offsets


@njit(cache=True)
def refuge_work(n, step):
    """A :class:`RefugeWork` for ``n`` cables, its lattice of spacing ``step`` [m]: three
    points across in x and y, five in z (where a crossing obstacle is passed above or below),
    the goal itself left out."""
    offsets = lattice_offsets(1, 1, 2, step)
    k = 2 * offsets.shape[0]  # around the goal, then around the start
    return RefugeWork(np.zeros(6), offsets, np.zeros((n, 3)), np.zeros((k, 6)),
                      np.zeros((k, n, 3)), np.zeros(k, np.bool_), np.zeros(k),
                      np.full(1, -2, np.int64), cable_state_buffers(n), np.zeros(n), np.zeros(n),
                      np.zeros(6))  # fmt: skip


@njit(cache=True, _nrt=False)
def segment_segment_distance(p0, p1, q0, q1):
    """Least distance between the segments ``p0 → p1`` and ``q0 → q1`` [m] (3-tuples)."""
    d1 = (p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2])
    d2 = (q1[0] - q0[0], q1[1] - q0[1], q1[2] - q0[2])
    r = (p0[0] - q0[0], p0[1] - q0[1], p0[2] - q0[2])
    a = d1[0] * d1[0] + d1[1] * d1[1] + d1[2] * d1[2]
    e = d2[0] * d2[0] + d2[1] * d2[1] + d2[2] * d2[2]
    f = d2[0] * r[0] + d2[1] * r[1] + d2[2] * r[2]
    if a <= 1e-300 and e <= 1e-300:
        s = t = 0.0
    elif a <= 1e-300:
        s = 0.0
        t = min(max(f / e, 0.0), 1.0)
    else:
        c = d1[0] * r[0] + d1[1] * r[1] + d1[2] * r[2]
        if e <= 1e-300:
            t = 0.0
            s = min(max(-c / a, 0.0), 1.0)
        else:
            b = d1[0] * d2[0] + d1[1] * d2[1] + d1[2] * d2[2]
            den = a * e - b * b
            if not den > 1e-12 * a * e:
                # (nearly) parallel: the least distance is at an end of one segment (a point
                # picked along the overlap would be off by the tilt times the length)
                return min(segment_distance(q0, q1, p0), segment_distance(q0, q1, p1),
                           segment_distance(p0, p1, q0), segment_distance(p0, p1, q1))  # fmt: skip
            s = min(max((b * f - c * e) / den, 0.0), 1.0)
            t = (b * s + f) / e
            if t < 0.0:
                t = 0.0
                s = min(max(-c / a, 0.0), 1.0)
            elif t > 1.0:
                t = 1.0
                s = min(max((b - c) / a, 0.0), 1.0)
    x0 = p0[0] + s * d1[0] - q0[0] - t * d2[0]
    x1 = p0[1] + s * d1[1] - q0[1] - t * d2[1]
    x2 = p0[2] + s * d1[2] - q0[2] - t * d2[2]
    return np.sqrt(x0 * x0 + x1 * x1 + x2 * x2)


@njit(cache=True, _nrt=False)
def sweep_clearance(p, tips, anchors, centers, velocities, radius, r_ee, horizon):
    """Least clearance of a static pose to every obstacle's predicted sweep [m].

    Parameters
    ----------
    p : ndarray, shape (3,) or (6,)
        The end-effector's position at the pose (its first three entries).
    tips : ndarray, shape (n, 3)
        The attachment points at the pose, world frame [m].
    anchors : ndarray, shape (n, 3)
    centers, velocities : ndarray, shape (m, 3)
        The obstacles' centres [m] and velocities [m/s] now.
    radius : ndarray, shape (m,)
    r_ee : float
        End-effector sphere radius [m].
    horizon : float
        ``H`` [s]: obstacle ``j`` sweeps ``c_j → c_j + H v_j``.
    """
    pe = (p[0], p[1], p[2])
    best = np.inf
    for j in range(radius.shape[0]):
        c0 = (centers[j, 0], centers[j, 1], centers[j, 2])
        c1 = (c0[0] + horizon * velocities[j, 0], c0[1] + horizon * velocities[j, 1],
              c0[2] + horizon * velocities[j, 2])  # fmt: skip
        best = min(best, segment_distance(c0, c1, pe) - radius[j] - r_ee)
        for i in range(anchors.shape[0]):
            a = (anchors[i, 0], anchors[i, 1], anchors[i, 2])
            b = (tips[i, 0], tips[i, 1], tips[i, 2])
            best = min(best, segment_segment_distance(a, b, c0, c1) - radius[j])
    return best


@njit(cache=True, _nrt=False)
def holds_statically(X, model_hat, dist, t_low, rw, cw):
    """Whether the controller's model holds the pose ``X`` at rest with every tension at least
    ``t_low`` [N] (and within its limits); leaves the pose's cable state in ``rw.cable`` and
    its tensions in ``rw.T``."""
    cs, zero = rw.cable, rw.zero
    cable_state_call(X, zero, model_hat.anchors, model_hat.attachments, cs, True)
    ok, residual = feedback_linearization_call(zero, zero, model_hat, dist, cs.S, cs.P, cs.Pd,
                                               cs.bias, rw.T, rw.tau, cw)  # fmt: skip
    return ok and residual == 0.0 and min_of(rw.T) >= t_low


@njit(cache=True, _nrt=False)
def _set_lattice(X_goal, X_start, model_hat, dist, avoid, rw, cw):
    """The lattice of ``rw`` around ``X_goal`` and ``X_start``: each pose (the goal's
    orientation), its attachment points, and whether it is usable: below the ceiling
    (:func:`~cablerobot.core.avoidance_cbf.rests_below_ceiling`) and held by the controller's
    model with every tension ≥ ``REFUGE_TENSION`` tension floors."""
    cs = rw.cable
    offsets = rw.offsets
    zero = rw.zero
    cable_state_call(X_goal, zero, model_hat.anchors, model_hat.attachments, cs, False)
    attachment_points_into(X_goal, cs.R, model_hat.attachments, rw.goal_tips)
    k_off = offsets.shape[0]
    for c in range(2 * k_off):
        X = rw.poses[c]
        for k in range(6):
            X[k] = X_goal[k]
        for k in range(3):
            X[k] = (X_goal[k] if c < k_off else X_start[k]) + offsets[c % k_off, k]
        # the static check runs for every pose, usable or not: its cable state gives the
        # rotation cs.R that the attachment points below are computed with
        held = holds_statically(X, model_hat, dist, REFUGE_TENSION * avoid.tension_floor, rw, cw)
        rw.usable[c] = held and rests_below_ceiling(X, avoid)
        attachment_points_into(X, cs.R, model_hat.attachments, rw.tips[c])
        e0, e1, e2 = X[0] - X_goal[0], X[1] - X_goal[1], X[2] - X_goal[2]
        rw.goal_dist[c] = np.sqrt(e0 * e0 + e1 * e1 + e2 * e2)


@njit(cache=True, _nrt=False)
def plan_target(X, X_goal, X_start, model_hat, dist, avoid, geometry, radius, rw, cw):
    """Choose the pose the nominal command steers to (module docstring) into ``rw.target``.

    Parameters
    ----------
    X : ndarray, shape (6,)
        Present pose.
    X_goal, X_start : ndarray, shape (6,)
        The run's goal and start (the lattice's two centres).
    model_hat, dist
        The controller's model and tension distribution (the lattice's static check).
    avoid : AvoidSettings
        ``refuge_horizon`` (``H``), ``refuge_margin``, ``tension_floor``, ``ee_radius``.
    geometry : Geometry
        The scene now (centres and velocities).
    radius : ndarray, shape (m,)
    rw : RefugeWork
    cw : ControlWork
        Scratch (the loop's; its feedback linearization at this step comes after).
    """
    if rw.chosen[0] == -2:
        _set_lattice(X_goal, X_start, model_hat, dist, avoid, rw, cw)
        rw.chosen[0] = -1
    H, margin, r_ee = avoid.refuge_horizon, avoid.refuge_margin, avoid.ee_radius
    anchors, centers, vel = model_hat.anchors, geometry.centers, geometry.velocities
    chosen = -1
    if sweep_clearance(X_goal, rw.goal_tips, anchors, centers, vel, radius, r_ee, H) < margin:
        c = rw.chosen[0]
        if c >= 0 and sweep_clearance(rw.poses[c], rw.tips[c], anchors, centers, vel, radius,
                                      r_ee, H) >= margin:  # fmt: skip
            chosen = c
        else:
            best = np.inf
            for c in range(rw.poses.shape[0]):
                if not rw.usable[c]:
                    continue
                P = rw.poses[c]
                e0, e1, e2 = P[0] - X[0], P[1] - X[1], P[2] - X[2]
                cost = rw.goal_dist[c] + np.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
                if cost < best and sweep_clearance(P, rw.tips[c], anchors, centers, vel,
                                                   radius, r_ee, H) >= margin:  # fmt: skip
                    best = cost
                    chosen = c
    rw.chosen[0] = chosen
    src = X_goal if chosen < 0 else rw.poses[chosen]
    for k in range(6):
        rw.target[k] = src[k]
