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
   regulator's own closed loop from the present state would bring some part nearer an
   obstacle than ``min(margin, its clearance now) − CLEAR_TOLERANCE``
   (:mod:`cablerobot.core.predicted_way`).
2. **Via poses**: among the poses of a lattice around the position at the stall (spacing
   ``ESCAPE_STEP``, 5 × 5 × 5 points, the goal's orientation), in order of
   ``‖via − x‖ + ‖goal − via‖``, the first that the ceiling (if set) lets the robot rest at,
   that the model holds statically with every tension at least ``REFUGE_TENSION`` tension
   floors, that keeps ``margin`` from every obstacle, and to
   which the way (from the state at the stall) and from which the way on to the goal (from
   rest) are clear. Where none is, a chain of two: from each via reached (cheapest first) the
   same lattice round it, for a second via whose ways from the first and on to the goal are
   clear. At most ``MAX_WAY_CHECKS`` ways are predicted in one choice. The nominal command
   steers to the first via.
3. **On** to the goal, or to the chain's last via, as soon as the way there from the present
   state is clear; a robot that stalls again on the way chooses again from where it is. Where
   no chain is found, the goal is kept and the next choice waits ``RETRY_CHECKS`` checks.

Two vias are needed more often than one under Table III's gains: the regulator closes its z
error about four times faster than x and y, so the way from a via to the goal first drops the
robot to the goal's height, which presses the cable onto the obstacle again; a second via
carries it across at the via's height.

**A choice is spread over control steps** (:func:`escape_search_into`, called at every control
step): each step predicts at most ``WAYS_PER_STEP`` way of the search and checks at most
``CANDIDATES_PER_STEP`` candidates statically, so that a step's cost stays bounded (a way is
about 60 µs, ICaSbot, three obstacles; a static check about 1 µs) however long the search. The
search works on the state and the obstacles as they were at the stall (a robot at rest: the
via poses and their ways are those a choice made at that instant would find, in the same
order); the robot keeps steering to its goal meanwhile. A choice takes about as many control
steps as it predicts ways: about 40 where a chain is found quickly (40 ms at 1 kHz), at most
``MAX_WAY_CHECKS`` and one more per ``CANDIDATES_PER_STEP`` candidates that fail their static
check.

Cost per control step: while the robot moves, a speed test every ``PLAN_EVERY`` control steps;
while it rests more than ``STALL_DISTANCE`` off its goal with the way there clear (an unknown
load's steady offset, 3.3 cm in the hard campaign), one way every ``STALL_CHECKS`` checks
(about 0.3 µs per control step averaged); during a choice, one way per step; at most, at a
check, two more ways (the way on to the goal and to the chain's last via).
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from .avoidance_cbf import rests_below_ceiling
from .predicted_way import WayWork, part_clearances, way_clear, way_work
from .refuge import REFUGE_TENSION, holds_statically, lattice_offsets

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
#: ways predicted at most in one choice (each about 0.06 ms)
MAX_WAY_CHECKS = 600
#: ways of a choice predicted at most in one control step
WAYS_PER_STEP = 1
#: candidate via poses a control step checks statically at most (each about 1 µs)
CANDIDATES_PER_STEP = 8
#: phases of a choice (``EscapeWork.phase``)
SEARCH_IDLE = 0
SEARCH_ONE = 1  # single via poses round the stall
SEARCH_TWO = 2  # chains of two


class EscapeWork(NamedTuple):
    """The escape's state in one run and its scratch (:func:`escape_work`)."""

    chain: np.ndarray  #: (2, 6) the via poses, in the order steered to [m, rad]
    n_via: np.ndarray  #: (1,) int64, via poses in the chain (0: the goal is steered to)
    leg: np.ndarray  #: (1,) int64, the chain's via steered to now
    stalled: np.ndarray  #: (1,) int64, checks in a row at rest and held off (negative: waiting)
    checks: np.ndarray  #: (1,) int64, ways predicted in the present choice
    phase: np.ndarray  #: (1,) int64, the choice's phase (SEARCH_IDLE, SEARCH_ONE, SEARCH_TWO)
    first: np.ndarray  #: (1,) int64, the first via whose lattice round two searches (−1: none)
    pending: np.ndarray  #: (1,) bool, ``W``'s way in is clear: its way on is predicted next
    start: np.ndarray  #: (2, 6) the pose and pose rate at the stall [m, rad; m/s, rad/s]
    centers: np.ndarray  #: (m, 3) the obstacles' centres at the stall [m]
    velocities: np.ndarray  #: (m, 3) … and their velocities [m/s]
    offsets: np.ndarray  #: (k, 3) the via lattice's offsets from the position at the stall [m]
    cost: np.ndarray  #: (k,) each first via's path length through it [m] (inf: tried)
    cost2: np.ndarray  #: (k,) … each second via's, round the first
    reach: np.ndarray  #: (k,) bool, the first via's way from the stall is clear
    W: np.ndarray  #: (6,) the candidate via
    way: WayWork  #: the predicted way's scratch (:mod:`cablerobot.core.predicted_way`)


@njit(cache=True)
def escape_work(n, m):
    """An :class:`EscapeWork` for ``n`` cables and ``m`` obstacles: a 5 × 5 × 5 lattice of
    spacing ``ESCAPE_STEP`` round the present position, the position itself left out."""
    offsets = lattice_offsets(2, 2, 2, ESCAPE_STEP)
    k = offsets.shape[0]
    return EscapeWork(np.zeros((2, 6)), np.zeros(1, np.int64), np.zeros(1, np.int64),
                      np.zeros(1, np.int64), np.zeros(1, np.int64),
                      np.full(1, SEARCH_IDLE, np.int64), np.full(1, -1, np.int64),
                      np.zeros(1, np.bool_), np.zeros((2, 6)), np.zeros((m, 3)),
                      np.zeros((m, 3)), offsets, np.zeros(k), np.zeros(k),
                      np.zeros(k, np.bool_), np.zeros(6), way_work(n, m))  # fmt: skip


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
def _usable_via(W, base, offset, X_goal, model_hat, dist, avoid, radius, rw, ew, cw):
    """``W`` ← ``base`` shifted by ``offset`` (the goal's orientation); whether the model holds
    it statically (every tension ≥ ``REFUGE_TENSION`` floors), the ceiling lets it rest there
    (:func:`~cablerobot.core.avoidance_cbf.rests_below_ceiling`) and it keeps the margin from the
    obstacles as they were at the stall."""
    _shifted_pose(W, base, offset, X_goal)
    if not rests_below_ceiling(W, avoid):
        return False
    if not holds_statically(W, model_hat, dist, REFUGE_TENSION * avoid.tension_floor, rw, cw):
        return False
    ww = ew.way
    part_clearances(W, 0.0, model_hat.anchors, model_hat.attachments, ew.centers,
                    ew.velocities, radius, avoid.ee_radius, 0.0, ww, True)  # fmt: skip
    for j in range(ww.clear0.shape[0]):
        for i in range(ww.clear0.shape[1]):
            if ww.clear0[j, i] < avoid.refuge_margin:
                return False
    return True


@njit(cache=True, _nrt=False)
def _way(X, Xd, X_t, K, model_hat, avoid, centers, velocities, radius, ew):
    """:func:`~cablerobot.core.predicted_way.way_clear` with the run's settings, the obstacles
    at ``centers`` moving at ``velocities``; counted in ``ew.checks``."""
    ew.checks[0] += 1
    return way_clear(X, Xd, X_t, K, model_hat.anchors, model_hat.attachments, centers, velocities,
                     radius, avoid.ee_radius, avoid.refuge_margin, avoid.refuge_horizon,
                     ew.way)  # fmt: skip


@njit(cache=True, _nrt=False)
def _start_search(X, Xd, X_goal, geometry, ew):
    """Begin a choice from the stall at ``(X, Ẋ)`` with the obstacles of ``geometry``."""
    for k in range(6):
        ew.start[0, k] = X[k]
        ew.start[1, k] = Xd[k]
    for j in range(ew.centers.shape[0]):
        for k in range(3):
            ew.centers[j, k] = geometry.centers[j, k]
            ew.velocities[j, k] = geometry.velocities[j, k]
    ew.checks[0] = 0
    _via_costs(X, X_goal, ew.offsets, ew.cost)
    for c in range(ew.offsets.shape[0]):
        ew.reach[c] = False
    ew.pending[0] = False
    ew.first[0] = -1
    ew.phase[0] = SEARCH_ONE


@njit(cache=True, _nrt=False)
def _search_one_way(X_goal, K, model_hat, dist, avoid, radius, rw, ew, cw):
    """Carry the choice on to its next predicted way, or through ``CANDIDATES_PER_STEP``
    candidates that fail their static check; returns 1 where a chain is found, −1 where the
    search has ended without one, 0 where it goes on."""
    Xs, Xds = ew.start[0], ew.start[1]
    off, W, V = ew.offsets, ew.W, ew.chain[0]
    C, Vo = ew.centers, ew.velocities
    examined = 0
    while True:
        if ew.pending[0]:
            # W's way in is clear: its way on to the goal decides (even past the budget, as
            # the two ways of a candidate were predicted together)
            ew.pending[0] = False
            if not _way(W, rw.zero, X_goal, K, model_hat, avoid, C, Vo, radius, ew):
                return 0
            if ew.phase[0] == SEARCH_ONE:
                for k in range(6):
                    V[k] = W[k]
                ew.n_via[0] = 1
            else:
                for k in range(6):
                    ew.chain[1, k] = W[k]
                ew.n_via[0] = 2
            return 1
        if ew.checks[0] >= MAX_WAY_CHECKS:
            return -1
        if ew.phase[0] == SEARCH_ONE:
            c = _pop_cheapest(ew.cost)
            if c < 0:
                # two vias: from each via reached (cheapest first), one more round it
                _via_costs(Xs, X_goal, off, ew.cost)
                for c2 in range(off.shape[0]):
                    if not ew.reach[c2]:
                        ew.cost[c2] = np.inf
                ew.phase[0] = SEARCH_TWO
                ew.first[0] = -1
                continue
            examined += 1
            if not _usable_via(W, Xs, off[c], X_goal, model_hat, dist, avoid, radius, rw, ew,
                               cw):  # fmt: skip
                if examined >= CANDIDATES_PER_STEP:
                    return 0
                continue
            if _way(Xs, Xds, W, K, model_hat, avoid, C, Vo, radius, ew):
                ew.reach[c] = True
                ew.pending[0] = True
            return 0
        if ew.first[0] < 0:
            c = _pop_cheapest(ew.cost)
            if c < 0:
                return -1
            _shifted_pose(V, Xs, off[c], X_goal)  # usable: round one checked it
            _via_costs(V, X_goal, off, ew.cost2)
            ew.first[0] = c
        d = _pop_cheapest(ew.cost2)
        if d < 0:
            ew.first[0] = -1
            continue
        examined += 1
        if not _usable_via(W, V, off[d], X_goal, model_hat, dist, avoid, radius, rw, ew, cw):
            if examined >= CANDIDATES_PER_STEP:
                return 0
            continue
        if _way(V, rw.zero, W, K, model_hat, avoid, C, Vo, radius, ew):
            ew.pending[0] = True
        return 0


@njit(cache=True, _nrt=False)
def escape_search_into(X_goal, K, model_hat, dist, avoid, radius, rw, ew, cw):
    """A control step's share of a choice in progress (none: returns at once): at most
    ``WAYS_PER_STEP`` ways, and ``CANDIDATES_PER_STEP`` static checks before each. Where it
    ends with a chain, ``rw.target`` becomes its first via; where it ends without one, the next
    choice waits ``RETRY_CHECKS`` checks. Arguments as in :func:`escape_into`."""
    if ew.phase[0] == SEARCH_IDLE:
        return
    for _ in range(WAYS_PER_STEP):
        found = _search_one_way(X_goal, K, model_hat, dist, avoid, radius, rw, ew, cw)
        if found != 0:
            ew.phase[0] = SEARCH_IDLE
            if found > 0:
                ew.leg[0] = 0
                for k in range(6):
                    rw.target[k] = ew.chain[0, k]
            else:
                ew.n_via[0] = 0
                ew.stalled[0] = -RETRY_CHECKS
            return


@njit(cache=True, _nrt=False)
def escape_into(X, Xd, X_goal, K, model_hat, dist, avoid, geometry, radius, rw, ew, cw):
    """One check of the escape (module docstring), after :func:`plan_target`: where no refuge
    is kept (``rw.chosen[0] == −1``) and a via pose is steered to, ``rw.target`` becomes it;
    a stall begins a choice, which :func:`escape_search_into` carries on.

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
        ew.phase[0] = SEARCH_IDLE
        return
    if ew.phase[0] != SEARCH_IDLE:
        return  # a choice is in progress; the goal is steered to meanwhile
    C, Vo = geometry.centers, geometry.velocities
    n_via = ew.n_via[0]
    if n_via > 0:
        # on to the goal, or to the chain's last via, as soon as the way there is clear
        if _way(X, Xd, X_goal, K, model_hat, avoid, C, Vo, radius, ew):
            ew.n_via[0] = 0
            ew.stalled[0] = 0
        elif ew.leg[0] < n_via - 1 and _way(X, Xd, ew.chain[n_via - 1], K, model_hat, avoid, C,
                                            Vo, radius, ew):  # fmt: skip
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
        if not _way(X, Xd, X_goal, K, model_hat, avoid, C, Vo, radius, ew):
            _start_search(X, Xd, X_goal, geometry, ew)
    if ew.n_via[0] > 0:
        via = ew.chain[ew.leg[0]]
        for k in range(6):
            rw.target[k] = via[k]
