"""The paper's avoidance law, Eq. (8)–(17), as the project reads the printed equations.

Inside the safety sphere ``RR`` every term acts: the end-effector's temporary set point lies
along the tangent ``V1 × V2`` with ``V1 = X₀ − X_e`` (Eq. (8)–(10)), every cable within ``RR``
adds its lever-rule term (Eq. (12)–(16)), and the main signal is weighted by Eq. (17)'s ``k_e``
of the closest threat. The pieces here (tangent, adaptive gains, cable shift) also serve the
guarded law (:mod:`cablerobot.core.avoidance_guarded`).
"""

import numpy as np
from numba import njit

from .control import add_regulator_input
from .scene import segment_point
from .vec3 import axpy, cross, norm, sub, unit, vec

#: sin of the angle between V1 and V2 below which V1 × V2 is treated as degenerate
DEGENERATE_SIN = 1e-6


@njit(cache=True, _nrt=False)
def tangent(V1, V2, V1_fallback):
    """:func:`tangent_direction` on tuples."""
    n2 = norm(V2)
    if n2 == 0.0:
        return (1.0, 0.0, 0.0), 4
    for case in range(4):
        if case == 0:
            a = V1
        elif case == 1:
            a = V1_fallback
        elif case == 2:
            a = (0.0, 0.0, -1.0)  # V2 × ẑ = −ẑ × V2
        else:
            a = (-1.0, 0.0, 0.0)
        V3 = cross(a, V2)
        n3 = norm(V3)
        na = norm(a)
        if na > 0.0 and n3 > DEGENERATE_SIN * na * n2:
            return unit(V3), case
    return (1.0, 0.0, 0.0), 4  # unreachable: x̂ and ẑ cannot both be parallel to V2


@njit(cache=True)
def tangent_direction(V1, V2, V1_fallback):
    """Unit tangent ``V3/‖V3‖`` with ``V3 = V1 × V2`` (Eq. (8)), never dividing by zero.

    Parameters
    ----------
    V1 : ndarray, shape (3,)
        Primary first vector (Eq. (8): start point minus end-effector).
    V2 : ndarray, shape (3,)
        End-effector to obstacle.
    V1_fallback : ndarray, shape (3,)
        Used when ``V1 × V2`` vanishes (``V1 = 0`` at the start, or start, end-effector and
        obstacle collinear): end-effector minus goal, which points back along the path like
        ``V1``, so the tangent keeps its sense when the primary becomes usable.

    Returns
    -------
    n : ndarray, shape (3,)
        Unit vector perpendicular to ``V2`` (any unit vector if ``V2 = 0``).
    case : int
        0 primary, 1 fallback ``V1_fallback × V2``, 2 ``V2 × ẑ``, 3 ``V2 × x̂``, 4 ``V2 = 0``.
    """
    n, case = tangent(vec(V1), vec(V2), vec(V1_fallback))
    return np.array([n[0], n[1], n[2]]), case


@njit(cache=True, inline="always")
def setpoint_offset(d_oe, avoid, cap):
    """``α(d) = c_α·d`` (Eq. (9)), at most ``cap`` [m]: how far the end-effector's temporary
    set point lies from it, ``d`` the obstacle's distance ``d_oe`` from its centre less
    ``avoid.alpha_offset`` (0, or ``r_ee``: measured from its sphere), floored at 0 [m]."""
    return min(avoid.c_alpha * max(d_oe - avoid.alpha_offset, 0.0), cap)


@njit(cache=True, _nrt=False)
def adaptive_gains(d_ie, d_oe, RR, d_floor, rho=0.0):
    """Adaptive gains of Eq. (17): ``k_o`` on the avoidance signal, ``k_e`` on the main one.

    With distances measured from a standoff sphere of radius ``rho`` (the paper: ``rho = 0``,
    distances from the obstacle's centre), ``s = (d_oe − rho)/(RR − rho)``::

        k_o = √(d_ie / (4 d)) · (1 − s),   k_e = max(s, 0),   d = max(d_oe − rho, d_floor)

    inside the safety sphere (``d_oe < RR``); ``k_o = 0``, ``k_e = 1`` outside. Both are
    continuous at ``d_oe = RR``; ``k_o`` is bounded by the floor ``d_floor``. With ``rho = 0``
    this is ``k_o = √(d_ie/(4 d_oe))·(RR − d_oe)/RR``, ``k_e = d_oe/RR``.

    Parameters
    ----------
    d_ie : float
        Distance from the start point to the end-effector [m].
    d_oe : float
        Distance from the obstacle's centre to the end-effector's (or to the cable) [m].
    RR : float
        Safety-sphere radius [m].
    d_floor : float
        Smallest distance used in ``k_o`` [m].
    rho : float
        Standoff radius at which the main signal has faded out [m], ``< RR``.
    """
    if d_oe >= RR:
        return 0.0, 1.0
    s = (d_oe - rho) / (RR - rho)
    d = max(d_oe - rho, d_floor)
    return np.sqrt(d_ie / (4.0 * d)) * (1.0 - min(s, 1.0)), max(s, 0.0)


@njit(cache=True, _nrt=False)
def cable_setpoint_shift(X1, X2, Xo, c_alpha, t_min, alpha_cap=np.inf):
    """End-effector set-point shift that moves cable ``X1 → X2`` around the obstacle.

    Eq. (13)–(16): ``V1c = Xo − Xm``, ``V2c = X1 − Xm``, ``δ = α_c(d)·V3c/‖V3c‖`` with
    ``V3c = V1c × V2c`` and ``d = ‖Xo − Xm‖``; by the lever rule about the fixed anchor ``X1``
    the attachment (and with it the end-effector set point) moves by ``δ / t``. With
    ``alpha_cap`` the offset ``α_c(d)`` is at most that [m] (a reading; the paper prints none).

    Returns
    -------
    shift : tuple of 3 floats
        Set-point shift [m] (zero when not applicable).
    ok : bool
        False when ``t ∉ [t_min, 1]`` (the obstacle projects beyond the cable's ends or too
        close to the anchor for the lever rule), or the obstacle lies on the cable line.
    """
    t, Xm = segment_point(X1, X2, Xo)
    if t < t_min or t > 1.0:
        return (0.0, 0.0, 0.0), False
    V1c = sub(Xo, Xm)
    V2c = sub(X1, Xm)
    d = norm(V1c)
    V3c = cross(V1c, V2c)
    n3 = norm(V3c)
    if n3 <= DEGENERATE_SIN * d * norm(V2c) or n3 == 0.0:
        return (0.0, 0.0, 0.0), False
    f = min(c_alpha * d, alpha_cap) / t / n3
    return (f * V3c[0], f * V3c[1], f * V3c[2]), True


@njit(cache=True, inline="always")
def paper_input_into(X, Xd, X_goal, V1, V1f, d_ie, anchors, obstacles, avoid, geometry, work):
    """The paper's combined input, Eq. (11) with Eq. (17)'s gains, into ``work.u``.

    Called by :func:`cablerobot.core.avoidance.avoidance_input_into` once some obstacle is
    within a safety sphere, with ``work.u`` zeroed and ``work.u_main`` holding Eq. (5).

    Parameters
    ----------
    X, Xd : ndarray, shape (6,)
    X_goal : ndarray, shape (6,)
    V1, V1f : tuple of 3 floats
        ``X₀ − X_e`` and ``X_e − X_f`` (Eq. (8) and its fallback).
    d_ie : float
        ``‖X₀ − X_e‖`` [m].
    anchors : ndarray, shape (n, 3)
    obstacles : Obstacles
    avoid : AvoidSettings
    geometry : Geometry
    work : AvoidWork
    """
    u, u_main = work.u, work.u_main
    RR, d_floor, K_o = avoid.safety_radius, avoid.d_floor, avoid.K_o
    centers, tips, dists = geometry.centers, geometry.tips, geometry.dist
    p = vec(X)
    k_e = 1.0
    for j in range(obstacles.radius.shape[0]):
        V2 = sub(vec(centers[j]), p)
        d_oe = norm(V2)
        if avoid.ee_on and d_oe < RR:
            n3, _ = tangent(V1, V2, V1f)
            sp = axpy(setpoint_offset(d_oe, avoid, avoid.alpha_cap), n3, p)
            k_o, k_e_j = adaptive_gains(d_ie, d_oe, RR, d_floor, 0.0)
            add_regulator_input(X, Xd, sp, X_goal, K_o, k_o, u)
            k_e = min(k_e, k_e_j)
            work.ee_active[j] = 1.0
            work.setpoints[j, 0], work.setpoints[j, 1], work.setpoints[j, 2] = sp
        if not avoid.cables_on:
            continue
        for i in range(anchors.shape[0]):
            dist = dists[j, i]
            if dist >= RR:
                continue
            shift, ok = cable_setpoint_shift(anchors[i], tips[i], centers[j], avoid.c_alpha_cable,
                                             avoid.t_min, avoid.alpha_cap)  # fmt: skip
            if not ok:
                continue
            k_o, k_e_j = adaptive_gains(d_ie, dist, RR, d_floor, 0.0)
            k_e = min(k_e, k_e_j)
            add_regulator_input(X, Xd, axpy(1.0, shift, p), X_goal, K_o, k_o, u)
            work.cable_active[j, i] = 1.0
    for k in range(6):
        u[k] += k_e * u_main[k]
