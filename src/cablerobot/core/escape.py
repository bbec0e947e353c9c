"""Escapes: a via pose for a robot that the barrier filter holds at rest short of its goal.

The barrier filter (:mod:`cablerobot.core.avoidance_cbf`) is local: it keeps every clearance,
but where the regulator's pull towards the goal presses a cable (or the end-effector) straight
onto a static obstacle, the filtered command is zero and the robot rests there, a cable pinned,
for the rest of the run. The goal lies behind the obstacle as seen from the cable, and only a
detour that carries the cable round the obstacle's side reaches it.

This module watches for that at the refuge planner's checks (:mod:`cablerobot.core.refuge`,
every ``PLAN_EVERY`` control steps, while no refuge is kept):

1. **Stall**: the end-effector slower than ``STALL_SPEED`` and more than ``STALL_DISTANCE`` from
   its goal for ``STALL_CHECKS`` checks in a row, and the way to the goal *blocked*: the
   regulator's own closed loop from the present state (below) would bring some part nearer an
   obstacle than ``min(margin, its clearance now) − CLEAR_TOLERANCE``.
2. **Via poses**: among the poses of a lattice around the present position (spacing
   ``ESCAPE_STEP``, 5 × 5 × 5 points, the goal's orientation), in order of
   ``‖via − x‖ + ‖goal − via‖``, the first that the model holds statically with every tension
   at least ``REFUGE_TENSION`` tension floors, that keeps ``margin`` from every obstacle, and to
   which the way (from the present state) and from which the way on to the goal (from rest)
   are clear. Where none is, a chain of two: from each via reached (cheapest first) the same
   lattice round it, for a second via whose ways from the first and on to the goal are clear.
   At most ``MAX_WAY_CHECKS`` ways are predicted in one choice. The nominal command steers to
   the first via.
3. **On** to the goal, or to the chain's last via, as soon as the way there from the present
   state is clear; a robot that stalls again on the way chooses again from where it is. Where
   no chain is found, the goal is kept and the next choice waits ``RETRY_CHECKS`` checks.

Two vias are needed more often than one under Table III's gains: the regulator closes its z
error about four times faster than x and y, so the way from a via to the goal first drops the
robot to the goal's height, which presses the cable onto the obstacle again; a second via
carries it across at the via's height.

*The way* is the nominal regulator's closed loop ``Ẍ = −K [X − X_t; Ẋ]`` (Eq. (5), the
feedback linearization taken as exact and no avoidance term), stepped semi-implicitly for
``PREDICT_TIME`` and checked every ``PREDICT_STEP``: the end-effector sphere and every cable
segment (anchor to the attachment at the predicted pose) against every obstacle at its centre
moved on at its present velocity for up to the refuge horizon. It is a prediction, not a
guarantee: the barrier filter still keeps every clearance on the way.

Cost: a way predicted in full takes about 60 µs (ICaSbot, three obstacles), a choice about
1 ms where a chain is found quickly and at most ``MAX_WAY_CHECKS`` ways (about 35 ms) where
none is, all within one control step of the simulated loop. A real-time controller would make
the choice beside its loop and steer on when it is ready. While the robot moves, a check costs
a speed test every ``PLAN_EVERY`` control steps; while it rests more than ``STALL_DISTANCE``
off its goal with the way there clear (an unknown load's steady offset, 3.3 cm in the hard
campaign), one way is predicted every ``STALL_CHECKS`` checks: about 0.3 µs per control step
averaged.
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from .refuge import REFUGE_TENSION, holds_statically, lattice_offsets
from .rotation import _rotation_entries
from .scene import attachment_points_into, segment_distance

#: end-effector speed below which it counts as at rest [m/s]
STALL_SPEED = 0.01
#: distance to the goal above which a robot at rest counts as held off it [m]
STALL_DISTANCE = 0.02
#: checks in a row at rest, held off the goal, before a via pose is chosen
STALL_CHECKS = 10
#: checks to wait after a choice found no via pose
RETRY_CHECKS = 50
#: spacing of the via lattice around the present position [m]
ESCAPE_STEP = 0.05
#: how far the way is predicted [s], and the spacing of its checks [s]
PREDICT_TIME = 3.0
PREDICT_STEP = 0.02
#: how much nearer than now (or than the margin) a part may come on a clear way [m]
CLEAR_TOLERANCE = 0.002
#: ways predicted at most in one choice (each about 0.1 ms)
MAX_WAY_CHECKS = 600


class EscapeWork(NamedTuple):
    """The escape's state in one run and its scratch (:func:`escape_work`)."""

    chain: np.ndarray  #: (2, 6) the via poses, in the order steered to [m, rad]
    n_via: np.ndarray  #: (1,) int64, via poses in the chain (0: the goal is steered to)
    leg: np.ndarray  #: (1,) int64, the chain's via steered to now
    stalled: np.ndarray  #: (1,) int64, checks in a row at rest and held off (negative: waiting)
    checks: np.ndarray  #: (1,) int64, ways predicted in the present choice
    offsets: np.ndarray  #: (k, 3) the via lattice's offsets from the present position [m]
    cost: np.ndarray  #: (k,) each first via's path length through it [m] (inf: tried)
    cost2: np.ndarray  #: (k,) … each second via's, round the first
    reach: np.ndarray  #: (k,) bool, the first via's way from the present state is clear
    W: np.ndarray  #: (6,) the candidate via
    clear0: np.ndarray  #: (m, n + 1) each part's clearance at the way's start [m]
    Xp: np.ndarray  #: (6,) the predicted pose
    Xdp: np.ndarray  #: (6,) the predicted pose rate
    R: np.ndarray  #: (3, 3) the predicted rotation
    tips: np.ndarray  #: (n, 3) the predicted attachment points, world frame [m]


@njit(cache=True)
def escape_work(n, m):
    """An :class:`EscapeWork` for ``n`` cables and ``m`` obstacles: a 5 × 5 × 5 lattice of
    spacing ``ESCAPE_STEP`` round the present position, the position itself left out."""
    offsets = lattice_offsets(2, 2, 2, ESCAPE_STEP)
    k = offsets.shape[0]
    return EscapeWork(np.zeros((2, 6)), np.zeros(1, np.int64), np.zeros(1, np.int64),
                      np.zeros(1, np.int64), np.zeros(1, np.int64), offsets, np.zeros(k),
                      np.zeros(k), np.zeros(k, np.bool_), np.zeros(6), np.zeros((m, n + 1)),
                      np.zeros(6), np.zeros(6), np.zeros((3, 3)),
                      np.zeros((n, 3)))  # fmt: skip


@njit(cache=True, _nrt=False)
def _part_clearances(X, tau, anchors, attachments, centers, velocities, radius, r_ee, horizon,
                     ew, first):  # fmt: skip
    """At the predicted pose ``X`` and time ``tau``: with ``first``, every part's clearance into
    ``ew.clear0``; else whether each keeps ``min(margin, clear0) − CLEAR_TOLERANCE`` (the
    margin is folded into ``clear0`` by the caller)."""
    _rotation_entries(np.cos(X[3]), np.sin(X[3]), np.cos(X[4]), np.sin(X[4]), np.cos(X[5]),
                      np.sin(X[5]), ew.R)  # fmt: skip
    attachment_points_into(X, ew.R, attachments, ew.tips)
    s = min(tau, horizon)
    p = (X[0], X[1], X[2])
    n = anchors.shape[0]
    for j in range(radius.shape[0]):
        c = (centers[j, 0] + s * velocities[j, 0], centers[j, 1] + s * velocities[j, 1],
             centers[j, 2] + s * velocities[j, 2])  # fmt: skip
        d0, d1, d2 = p[0] - c[0], p[1] - c[1], p[2] - c[2]
        h = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2) - radius[j] - r_ee
        if first:
            ew.clear0[j, n] = h
        elif h < ew.clear0[j, n] - CLEAR_TOLERANCE:
            return False
        for i in range(n):
            a = (anchors[i, 0], anchors[i, 1], anchors[i, 2])
            b = (ew.tips[i, 0], ew.tips[i, 1], ew.tips[i, 2])
            h = segment_distance(a, b, c) - radius[j]
            if first:
                ew.clear0[j, i] = h
            elif h < ew.clear0[j, i] - CLEAR_TOLERANCE:
                return False
    return True


@njit(cache=True, _nrt=False)
def way_clear(X, Xd, X_t, K, anchors, attachments, centers, velocities, radius, r_ee, margin,
              horizon, ew):  # fmt: skip
    """Whether the regulator's way from ``(X, Ẋ)`` to ``X_t`` is clear (module docstring).

    Parameters
    ----------
    X, Xd : ndarray, shape (6,)
        The way's start (pose and rate).
    X_t : ndarray, shape (6,)
        The pose steered to.
    K : ndarray, shape (6, 12)
        The regulator's gain (Eq. (5)).
    anchors, attachments : ndarray, shape (n, 3)
        The controller's model geometry [m] (world and body frames).
    centers, velocities : ndarray, shape (m, 3)
        The obstacles now [m, m/s].
    radius : ndarray, shape (m,)
    r_ee, margin, horizon : float
        End-effector sphere radius [m], the clearance a clear way keeps [m] (or keeps no worse
        than at its start) and the obstacles' prediction horizon [s].
    ew : EscapeWork
        Scratch.
    """
    Xp, Xdp = ew.Xp, ew.Xdp
    for k in range(6):
        Xp[k] = X[k]
        Xdp[k] = Xd[k]
    _part_clearances(Xp, 0.0, anchors, attachments, centers, velocities, radius, r_ee, horizon,
                     ew, True)  # fmt: skip
    for j in range(ew.clear0.shape[0]):
        for i in range(ew.clear0.shape[1]):
            ew.clear0[j, i] = min(ew.clear0[j, i], margin)
    # substeps short against the fastest closed-loop axis (ω = √k_p), for a stable Euler step
    kmax = 0.0
    for k in range(6):
        kmax = max(kmax, K[k, k])
    n_sub = 1 + int(np.sqrt(kmax) * PREDICT_STEP / 0.05)
    h = PREDICT_STEP / n_sub
    n_check = int(PREDICT_TIME / PREDICT_STEP + 0.5)
    for c in range(1, n_check + 1):
        for _ in range(n_sub):
            for r in range(6):
                acc = 0.0
                for k in range(6):
                    acc -= K[r, k] * (Xp[k] - X_t[k]) + K[r, 6 + k] * Xdp[k]
                Xdp[r] += h * acc
            for r in range(6):
                Xp[r] += h * Xdp[r]
        if not _part_clearances(Xp, c * PREDICT_STEP, anchors, attachments, centers, velocities,
                                radius, r_ee, horizon, ew, False):  # fmt: skip
            return False
    return True


@njit(cache=True, _nrt=False)
def _pop_cheapest(cost):
    """Index of the least finite entry of ``cost``, set to inf (−1 where none is left)."""
    best = -1
    least = np.inf
    for c in range(cost.shape[0]):
        if cost[c] < least:
            least = cost[c]
            best = c
    if best >= 0:
        cost[best] = np.inf
    return best


@njit(cache=True, _nrt=False)
def _via_costs(base, X_goal, offsets, cost):
    """``cost[c] = ‖offsets[c]‖ + ‖base + offsets[c] − goal‖``, the path through each via [m]."""
    for c in range(offsets.shape[0]):
        e = 0.0
        g = 0.0
        for k in range(3):
            e += offsets[c, k] ** 2
            g += (base[k] + offsets[c, k] - X_goal[k]) ** 2
        cost[c] = np.sqrt(e) + np.sqrt(g)


@njit(cache=True, _nrt=False)
def _shifted_pose(W, base, offset, X_goal):
    """``W`` ← the position ``base + offset`` with the goal's orientation."""
    for k in range(6):
        W[k] = X_goal[k]
    for k in range(3):
        W[k] = base[k] + offset[k]


@njit(cache=True, _nrt=False)
def _usable_via(W, base, offset, X_goal, model_hat, dist, avoid, geometry, radius, rw, ew, cw):
    """``W`` ← ``base`` shifted by ``offset`` (the goal's orientation); whether the model holds
    it statically (every tension ≥ ``REFUGE_TENSION`` floors) and it keeps the margin."""
    _shifted_pose(W, base, offset, X_goal)
    if not holds_statically(W, model_hat, dist, REFUGE_TENSION * avoid.tension_floor, rw, cw):
        return False
    _part_clearances(W, 0.0, model_hat.anchors, model_hat.attachments, geometry.centers,
                     geometry.velocities, radius, avoid.ee_radius, 0.0, ew, True)  # fmt: skip
    for j in range(ew.clear0.shape[0]):
        for i in range(ew.clear0.shape[1]):
            if ew.clear0[j, i] < avoid.refuge_margin:
                return False
    return True


@njit(cache=True, _nrt=False)
def _way(X, Xd, X_t, K, model_hat, avoid, geometry, radius, ew):
    """:func:`way_clear` with the run's settings, counted in ``ew.checks``."""
    ew.checks[0] += 1
    return way_clear(X, Xd, X_t, K, model_hat.anchors, model_hat.attachments, geometry.centers,
                     geometry.velocities, radius, avoid.ee_radius, avoid.refuge_margin,
                     avoid.refuge_horizon, ew)  # fmt: skip


@njit(cache=True, _nrt=False)
def _choose_chain(X, Xd, X_goal, K, model_hat, dist, avoid, geometry, radius, rw, ew, cw):
    """One or two via poses of the module docstring into ``ew.chain`` (``ew.n_via``); returns
    whether a chain was found within ``MAX_WAY_CHECKS`` predicted ways."""
    off, cost, W = ew.offsets, ew.cost, ew.W
    ew.checks[0] = 0
    _via_costs(X, X_goal, off, cost)
    for c in range(off.shape[0]):
        ew.reach[c] = False
    while ew.checks[0] < MAX_WAY_CHECKS:
        c = _pop_cheapest(cost)
        if c < 0:
            break
        if not _usable_via(W, X, off[c], X_goal, model_hat, dist, avoid, geometry, radius, rw,
                           ew, cw):  # fmt: skip
            continue
        if not _way(X, Xd, W, K, model_hat, avoid, geometry, radius, ew):
            continue
        ew.reach[c] = True
        if _way(W, rw.zero, X_goal, K, model_hat, avoid, geometry, radius, ew):
            for k in range(6):
                ew.chain[0, k] = W[k]
            ew.n_via[0] = 1
            return True
    # two vias: from each via reached (cheapest first), one more round it
    _via_costs(X, X_goal, off, cost)
    for c in range(off.shape[0]):
        if not ew.reach[c]:
            cost[c] = np.inf
    V = ew.chain[0]
    while ew.checks[0] < MAX_WAY_CHECKS:
        c = _pop_cheapest(cost)
        if c < 0:
            break
        _shifted_pose(V, X, off[c], X_goal)  # usable: the first round checked it
        _via_costs(V, X_goal, off, ew.cost2)
        while ew.checks[0] < MAX_WAY_CHECKS:
            d = _pop_cheapest(ew.cost2)
            if d < 0:
                break
            if not _usable_via(W, V, off[d], X_goal, model_hat, dist, avoid, geometry, radius, rw,
                               ew, cw):  # fmt: skip
                continue
            if not _way(V, rw.zero, W, K, model_hat, avoid, geometry, radius, ew):
                continue
            if _way(W, rw.zero, X_goal, K, model_hat, avoid, geometry, radius, ew):
                for k in range(6):
                    ew.chain[1, k] = W[k]
                ew.n_via[0] = 2
                return True
    ew.n_via[0] = 0
    return False


@njit(cache=True, _nrt=False)
def escape_into(X, Xd, X_goal, K, model_hat, dist, avoid, geometry, radius, rw, ew, cw):
    """One check of the escape (module docstring), after :func:`plan_target`: where no refuge
    is kept (``rw.chosen[0] == −1``) and a via pose is steered to, ``rw.target`` becomes it.

    Parameters
    ----------
    X, Xd : ndarray, shape (6,)
        Present pose and pose rate.
    X_goal : ndarray, shape (6,)
    K : ndarray, shape (6, 12)
        The regulator's gain.
    model_hat, dist
        The controller's model and tension distribution (a via pose's static check).
    avoid : AvoidSettings
        ``escape_on``, ``refuge_horizon``, ``refuge_margin``, ``tension_floor``, ``ee_radius``.
    geometry : Geometry
        The scene now.
    radius : ndarray, shape (m,)
    rw : RefugeWork
        ``chosen``, ``target`` and the static check's scratch.
    ew : EscapeWork
    cw : ControlWork
        Scratch.
    """
    if rw.chosen[0] != -1 or not avoid.escape_on:
        ew.n_via[0] = 0  # a refuge is kept (it decides), or no escape is asked for
        ew.stalled[0] = 0
        return
    n_via = ew.n_via[0]
    if n_via > 0:
        # on to the goal, or to the chain's last via, as soon as the way there is clear
        if _way(X, Xd, X_goal, K, model_hat, avoid, geometry, radius, ew):
            ew.n_via[0] = 0
            ew.stalled[0] = 0
        elif ew.leg[0] < n_via - 1 and _way(X, Xd, ew.chain[n_via - 1], K, model_hat, avoid,
                                            geometry, radius, ew):  # fmt: skip
            ew.leg[0] = n_via - 1
    # held off the goal, not the via pose: a robot at rest at its via pose chooses again
    e0, e1, e2 = X[0] - X_goal[0], X[1] - X_goal[1], X[2] - X_goal[2]
    held_off = np.sqrt(e0 * e0 + e1 * e1 + e2 * e2) > STALL_DISTANCE
    speed = np.sqrt(Xd[0] * Xd[0] + Xd[1] * Xd[1] + Xd[2] * Xd[2])
    if speed < STALL_SPEED and held_off:
        ew.stalled[0] += 1
    elif ew.stalled[0] > 0:
        ew.stalled[0] = 0
    elif ew.stalled[0] < 0:
        ew.stalled[0] += 1  # waiting after a choice that found nothing
    if ew.stalled[0] >= STALL_CHECKS:
        ew.stalled[0] = 0
        ew.n_via[0] = 0
        ew.leg[0] = 0
        if not _way(X, Xd, X_goal, K, model_hat, avoid, geometry, radius, ew) and not \
                _choose_chain(X, Xd, X_goal, K, model_hat, dist, avoid, geometry, radius, rw, ew,
                              cw):  # fmt: skip
            ew.stalled[0] = -RETRY_CHECKS
    if ew.n_via[0] > 0:
        via = ew.chain[ew.leg[0]]
        for k in range(6):
            rw.target[k] = via[k]
