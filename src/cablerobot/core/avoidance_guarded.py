"""The guarded avoidance law: the paper's signals made safe on a suspended robot.

Changes against the paper's law (:mod:`cablerobot.core.avoidance_paper`), each for a failure
that the paper's law shows on a suspended robot:

1. the end-effector's tangent rounds the obstacle on the anchors' side (leaving it below the
   platform, clear of the cables) without turning back from the goal (:func:`slide_direction`);
   the paper's ``V1 × V2`` chain only where both are degenerate;
2. that term acts only while the obstacle blocks the straight way to the goal or closes in,
   so the end-effector does not orbit an obstacle it has passed;
3. temporary set points lie at most ``RR`` away (``α(d) = min(c_α d, RR)``: Table II's
   ``50 × d`` would put them metres off) and outside the obstacle's sphere grown by
   ``r_ee + margin``, and Eq. (17) measures distance from that standoff sphere, not from the
   centre;
4. a cable is only guarded (no set-point push: an anchored cable cannot go round an
   obstacle), and only where it, not the end-effector sphere, is the nearer part;
5. once every signal is summed, each threat's approach is faded by its ``k_e``, held to a
   braking curve that stops it at the standoff while closing, and pushed back out by a
   stiff, critically damped wall (stiffness ``a_max / margin``) inside it; a predicted near
   miss gets the lateral acceleration that widens it, so a moving obstacle is dodged across
   its path rather than fled from (both in :mod:`cablerobot.core.avoidance_threat`);
6. no term switches on or off in one sample (which made the commanded tensions alternate
   every sample, or jump by up to 12 N): each fades in over a band of distance or speed
   (:func:`~cablerobot.core.avoidance_threat.ramp`): the set-point term as the obstacle
   comes within one margin inside ``ρ`` of the straight way or its closing speed rises from
   half ``CLOSING_SPEED``; each threat over the first margin inside the safety sphere, a
   cable's also as it becomes the nearer part; the dodge over speed, horizon and standoff; the
   wall's damping with depth; the braking bound is continuous in the closing speed, and the
   tangent turns instead of flipping where the goal lies opposite the anchors' side;
7. a command that would need a tension below the floor is replaced by the nearest one that
   does not and that still keeps every threat's approach bound (as a penalty ten times
   the command's weight: :func:`cablerobot.core.give_way.tension_feasible_command`): a
   suspended robot brakes an upward approach only as fast as gravity allows, so the
   command gives way in the other directions and in orientation, not towards the obstacle.
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from .avoidance_paper import adaptive_gains, setpoint_offset, tangent
from .avoidance_threat import CLOSING_SPEED, DODGE_HORIZON, dodge_threat, guard_threat, ramp
from .control import add_regulator_input
from .scene import segment_distance
from .vec3 import axpy, cross, dot, norm, scale, sub, unit, vec

FALL_LIMIT = 2.0
#: below this length [m] the squares of an offset's components may be subnormal
#: (:func:`keep_outside` then rescales it before taking its norm)
TINY_OFFSET = 1e-150


class Threats(NamedTuple):
    """One row per threat (the end-effector or a cable point near an obstacle), ``k`` rows.

    Filled by :func:`guarded_input_into`; the first ``n_bound − 1`` rows are in use.
    """

    direction: np.ndarray  #: (k, 3) unit vector from the threat point to the obstacle
    closing_speed: np.ndarray  #: (k,) approach speed towards the obstacle [m/s]
    lever: np.ndarray  #: (k,) λ: the threat point moves λ times the end-effector, in (0, 1]
    k_e: np.ndarray  #: (k,) Eq. (17)'s main-signal gain for this threat, in [0, 1]
    gap: np.ndarray  #: (k,) distance left to the standoff, floored [m]
    offset: np.ndarray  #: (k, 3) threat point minus obstacle centre [m]
    rel_velocity: np.ndarray  #: (k, 3) threat point's velocity relative to the obstacle [m/s]
    standoff: np.ndarray  #: (k,) ρ, the standoff radius [m]
    depth: np.ndarray  #: (k,) how far the threat point is inside the standoff [m]
    weight: np.ndarray  #: (k,) share in [0, 1] of this threat's bound and dodge applied


@njit(cache=True)
def threat_buffers(k):
    """An uninitialised :class:`Threats` with ``k`` rows."""
    return Threats(np.empty((k, 3)), np.empty(k), np.empty(k), np.empty(k), np.empty(k),
                   np.empty((k, 3)), np.empty((k, 3)), np.empty(k), np.empty(k),
                   np.empty(k))  # fmt: skip


@njit(cache=True, _nrt=False)
def _perp_unit(a, e2, lo, hi):
    """Unit component of ``a`` perpendicular to the unit ``e2``, and its weight: 0 where that
    component is below ``lo`` of ``‖a‖``, 1 above ``hi``, linear between (its direction is
    ill-defined as it vanishes, so it fades out instead of switching)."""
    perp = axpy(-dot(a, e2), e2, a)
    npp = norm(perp)
    na = norm(a)
    if na == 0.0 or npp == 0.0:
        return perp, 0.0
    return unit(perp), ramp(npp / na, lo * 1.0, hi * 1.0)


@njit(cache=True, _nrt=False)
def slide(V2, to_anchors, to_goal, V1, V1_fallback):
    """:func:`slide_direction` on tuples."""
    n2 = norm(V2)
    if n2 == 0.0:
        return (1.0, 0.0, 0.0)
    e2 = (V2[0] / n2, V2[1] / n2, V2[2] / n2)
    # each tangent fades out as its direction vanishes: the anchors' from 20 % of to_anchors
    # down to 10 % (the former cut-off at 20 %), the goal's over its last 2 % (a wider band
    # weakens the sideways pull that settles the end-effector nearest a blocked goal)
    up, w_up = _perp_unit(to_anchors, e2, 0.1, 0.2)
    side, w_side = _perp_unit(to_goal, e2, 0.0, 0.02)
    both = (w_up * up[0] + w_side * side[0], w_up * up[1] + w_side * side[1],
            w_up * up[2] + w_side * side[2])  # fmt: skip
    rest = 1.0 - max(w_up, w_side)
    n3, _ = tangent(V1, V2, V1_fallback)
    if rest > 0.0:
        both = axpy(rest, n3, both)
    # where the goal lies opposite the anchors' side the two cancel and their sum has no
    # direction: round the obstacle sideways then (e2 × up, one fixed hand), blended in as the
    # sum shrinks, so that the tangent turns instead of flipping
    short = 1.0 - ramp(norm(both), 0.0, 0.5)
    if short > 0.0:
        if w_up > 0.0:
            across = cross(e2, up)
        else:
            across = n3
        both = axpy(short, across, both)
    nb = norm(both)
    if nb > 1e-9:
        return (both[0] / nb, both[1] / nb, both[2] / nb)
    return n3


@njit(cache=True)
def slide_direction(V2, to_anchors, to_goal, V1, V1_fallback):
    """Guarded law's tangent: towards the anchors' side of the obstacle, else the goal's.

    A suspended robot's cables fill the cone between the platform and the anchors, so passing
    the obstacle on the anchors' side leaves it below the platform, clear of every cable; the
    goal direction's component perpendicular to ``V2`` is the shortest way round. The tangent
    is the sum of the two unit tangents (either alone where the other is degenerate); where both
    are degenerate, the paper's ``V1 × V2`` chain.

    Parameters
    ----------
    V2 : ndarray, shape (3,)
        End-effector to obstacle [m].
    to_anchors, to_goal : ndarray, shape (3,)
        End-effector to the anchors' centroid, and to the goal [m].
    V1, V1_fallback : ndarray, shape (3,)
        As in :func:`cablerobot.core.avoidance_paper.tangent_direction`.

    Returns
    -------
    ndarray, shape (3,)
        Unit vector perpendicular to ``V2``.
    """
    n = slide(vec(V2), vec(to_anchors), vec(to_goal), vec(V1), vec(V1_fallback))
    return np.array([n[0], n[1], n[2]])


@njit(cache=True, _nrt=False)
def keep_outside(center, point, radius):
    """``point`` moved radially onto the sphere (``center``, ``radius``) if it lies inside."""
    e = sub(point, center)
    ne = norm(e)
    length = ne
    if ne < TINY_OFFSET:
        # the squares of so short an offset are subnormal or vanish, so its norm is inexact
        # (0.13 % off at 1.7e-161 m) or zero: it is scaled by its largest component first
        s = max(abs(e[0]), abs(e[1]), abs(e[2]))
        if s == 0.0:
            # at the centre: no direction to push along; the caller's tangent already moved it
            return point
        e = (e[0] / s, e[1] / s, e[2] / s)
        ne = norm(e)
        length = s * ne
    if length >= radius:
        return point
    return axpy(radius / ne, e, center)


@njit(cache=True, inline="always")
def keep_hand(n3, hand, j):
    """The slide tangent ``n3`` round obstacle ``j`` on the side of the last one used
    (``hand[j]``, rewritten; zero where there was none): negated where it turns by more than
    a right angle from it in one control step (the barrier filter's ``slide_hand``, off by
    default).

    Why: where the goal lies straight behind the obstacle, the tangent's construction
    (:func:`slide`) sits on a knife-edge, and a sub-millimetre move flips it. The set point
    flips with it, and each flip drives the end-effector back across the edge. A large
    platform held there (CoGiRo, 1.9 m above its goal, an obstacle resting under it) stayed
    in a 44 Hz limit cycle instead of going round either side.
    """
    h = (hand[j, 0], hand[j, 1], hand[j, 2])
    if dot(n3, h) < 0.0:
        n3 = (-n3[0], -n3[1], -n3[2])
    hand[j, 0], hand[j, 1], hand[j, 2] = n3
    return n3


@njit(cache=True, inline="always")
def _set_threat(thr, q, e_hat, lam, k_e, dist, rho, d_floor, r_vec, w_vec, weight):
    """Fill row ``q`` of a :class:`Threats`."""
    for k in range(3):
        thr.direction[q, k] = e_hat[k]
        thr.offset[q, k] = r_vec[k]
        thr.rel_velocity[q, k] = w_vec[k]
    thr.closing_speed[q] = dot(w_vec, e_hat)
    thr.lever[q] = lam
    thr.k_e[q] = k_e
    thr.gap[q] = max(dist - rho, d_floor)
    thr.standoff[q] = rho
    thr.depth[q] = rho - dist
    thr.weight[q] = weight


@njit(cache=True, inline="always")
def guarded_input_into(X, Xd, X_goal, V1, V1f, to_anchors, d_ie, anchors, obstacles, avoid,
                       geometry, work, guard=True):  # fmt: skip
    """The guarded law's combined input into ``work.u`` (see the module docstring).

    Called by :func:`cablerobot.core.avoidance.avoidance_input_into` once some obstacle is
    within a safety sphere, with ``work.u`` zeroed and ``work.u_main`` holding Eq. (5).

    Parameters
    ----------
    X, Xd : ndarray, shape (6,)
    X_goal : ndarray, shape (6,)
    V1, V1f : tuple of 3 floats
        ``X₀ − X_e`` and ``X_e − X_f`` (Eq. (8) and its fallback).
    to_anchors : tuple of 3 floats
        End-effector to the anchors' centroid [m].
    d_ie : float
        ``‖X₀ − X_e‖`` [m].
    anchors : ndarray, shape (n, 3)
    obstacles : Obstacles
    avoid : AvoidSettings
    geometry : Geometry
    work : AvoidWork
    guard : bool
        Apply each threat's guard (:func:`~cablerobot.core.avoidance_threat.guard_threat`:
        the ``k_e`` fade, braking curve and wall). False under the barrier filter, whose
        barriers keep the clearances: each approach bound is then the command's own approach.

    Returns
    -------
    n_bound : int
        Rows of ``work.limits`` / ``work.bounds`` in use: the approach bound
        ``limits[q]·u ≤ bounds[q]`` of every threat, then the fall limit.
    """
    u, u_main, thr = work.u, work.u_main, work.threats
    limits, bounds = work.limits, work.bounds
    RR, d_floor, K_o = avoid.safety_radius, avoid.d_floor, avoid.K_o
    r_ee, margin, a_max = avoid.ee_radius, avoid.margin, avoid.brake_limit
    radius = obstacles.radius
    centers, velocities = geometry.centers, geometry.velocities
    tips, tpar, dists = geometry.tips, geometry.tpar, geometry.dist
    wall = a_max / max(margin, d_floor)
    hand = avoid.slide_hand and not guard  # the barrier filter's setting (never the guard's)
    g = vec(X_goal)
    p = vec(X)
    v = vec(Xd)
    to_goal = sub(g, p)
    n_thr = 0
    for j in range(radius.shape[0]):
        c = vec(centers[j])
        vo = vec(velocities[j])
        V2 = sub(c, p)
        d_oe = norm(V2)
        rel = sub(v, vo)
        # closing speed, as a share of CLOSING_SPEED reached from half of it
        closing = ramp(dot(rel, V2) / max(d_oe, 1e-12), 0.5 * CLOSING_SPEED, CLOSING_SPEED)
        if avoid.ee_on and d_oe < RR:
            rho = min(radius[j] + r_ee + margin, RR - d_floor)
            # it blocks the straight way to the goal (fully within ρ, fading out one margin on)
            ahead = ramp(-segment_distance(p, g, c), -rho, -(rho - margin))
            k_o, k_e_j = adaptive_gains(d_ie, d_oe, RR, d_floor, rho)
            e_hat = scale(1.0 / max(d_oe, 1e-12), V2)
            # fading in over the first margin inside the safety sphere: a moving obstacle's
            # predicted near miss would otherwise start its dodge at full strength
            w_in = ramp(RR - d_oe, 0.0, margin)
            _set_threat(thr, n_thr, e_hat, 1.0, k_e_j, d_oe, rho, d_floor, sub(p, c), rel, w_in)
            n_thr += 1
            w_sp = max(ahead, closing)
            if w_sp > 0.0:
                n3 = slide(V2, to_anchors, to_goal, V1, V1f)
                if hand:
                    n3 = keep_hand(n3, work.hand, j)
                # α(d) capped at RR: the temporary set point stays within sensing range
                sp = keep_outside(c, axpy(setpoint_offset(d_oe, avoid, RR), n3, p), rho)
                add_regulator_input(X, Xd, sp, X_goal, K_o, w_sp * k_o, u)
                work.ee_active[j] = 1.0
                work.setpoints[j, 0], work.setpoints[j, 1], work.setpoints[j, 2] = sp
        if hand and work.ee_active[j] == 0.0:
            for k in range(3):
                work.hand[j, k] = 0.0  # no slide round j now: its next one chooses afresh
        if not avoid.cables_on:
            continue
        ee_clear = d_oe - r_ee
        for i in range(anchors.shape[0]):
            dist = dists[j, i]
            if dist >= RR:
                continue
            tc = tpar[j, i]
            # Where the end-effector is the nearer part its own term acts instead. An anchored
            # cable cannot go round an obstacle, only keep it on the side it is on, so the
            # cable is only guarded: the main signal's approach is faded out at the standoff
            # and a closing cable point is braked (or stepped away from a moving obstacle). A
            # set-point push here would balance the main signal far from the goal and hold the
            # end-effector there.
            # the guard fades in over one margin as the cable becomes the nearer part, and over
            # one margin inside the safety sphere, so that it does not switch on in one sample
            w_c = ramp(ee_clear - dist, 0.0, margin) * ramp(RR - dist, 0.0, margin)
            if w_c == 0.0 or tc < avoid.t_min or tc > 1.0 or dist == 0.0:
                continue
            a = vec(anchors[i])
            Xm = axpy(tc, sub(vec(tips[i]), a), a)
            rho = min(radius[j] + margin, RR - d_floor)
            # the approach fades over one margin above the standoff (over the whole safety
            # sphere it would slow every goal that lies near a cable)
            k_e_j = min(max((dist - rho) / max(margin, d_floor), 0.0), 1.0)
            _set_threat(thr, n_thr, scale(1.0 / dist, sub(c, Xm)), tc, k_e_j, dist, rho,
                        d_floor, sub(Xm, c), axpy(tc, v, scale(-1.0, vo)), w_c)  # fmt: skip
            n_thr += 1
            work.cable_active[j, i] = 1.0
    for k in range(6):
        u[k] += u_main[k]  # the guarded law weights the main signal per threat, below
    for q in range(n_thr):
        dodge_threat(u, thr.offset[q], thr.rel_velocity[q], thr.lever[q], thr.standoff[q],
                     DODGE_HORIZON, a_max, to_anchors, thr.weight[q])  # fmt: skip
    for q in range(n_thr):
        if guard:
            bounds[q] = guard_threat(u, thr.closing_speed[q], thr.direction[q], thr.lever[q],
                                     thr.k_e[q], thr.gap[q], a_max, thr.depth[q], wall,
                                     thr.weight[q])  # fmt: skip
        else:
            bounds[q] = dot(u, thr.direction[q])
        for k in range(3):  # element by element: a slice copy would need reference counting
            limits[q, k] = thr.direction[q, k]
            limits[q, 3 + k] = 0.0
    for q in range(n_thr):
        # each row as the finished command keeps it: a later threat's guard or dodge, or this
        # one's fade-in weight, may leave u past its own bound, and a row u breaks would make
        # the give-way jump the moment it starts (it must equal u where the floor just binds)
        a_q = dot(u, thr.direction[q])
        if a_q > bounds[q]:
            bounds[q] = a_q
    # giving way may not drop the end-effector away from the anchors faster than FALL_LIMIT
    # beyond the command: on a suspended robot that is the one escape always feasible, and low
    # in the workspace, where the cables are steep and lateral authority small, it runs away
    na = norm(to_anchors)
    if na > 0.0:
        for k in range(3):
            limits[n_thr, k] = -to_anchors[k] / na
        limits[n_thr, 3:6] = 0.0
        bounds[n_thr] = -dot(u, to_anchors) / na + FALL_LIMIT
        n_thr += 1
    return n_thr
