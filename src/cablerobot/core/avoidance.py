"""Online adaptive obstacle avoidance, Eq. (8)–(17) and (22), for the end-effector and cables.

Obstacles are spheres whose centres follow piecewise-linear paths, passed as a tuple::

    obstacles = (radius, wp_start, wp_t, wp_p, v_after)

``radius`` (m,) [m]; obstacle ``j`` owns waypoints ``wp_start[j] … wp_start[j+1]−1`` of the
times ``wp_t`` (K,) [s] and centres ``wp_p`` (K, 3) [m]; before its first waypoint it rests
there, after its last it moves on at ``v_after[j]`` (3,) [m/s]. A static obstacle is one
waypoint with zero velocity, the moving obstacle of Eq. (22) one waypoint at t = 0 with a
velocity.

The avoidance settings are a tuple::

    avoid = (ee_on, cables_on, RR, c_alpha, c_alpha_cable, t_min, d_floor, r_ee, K_o, law,
             margin, a_max, tension_floor)

``RR`` safety-sphere radius [m], ``α(d) = c_alpha·d`` (Eq. (9)) and ``α_c(d) = c_alpha_cable·d``
(Eq. (14)) with ``d`` the centre distance [m], ``t_min`` the smallest cable parameter for the
lever rule (Eq. (15)), ``d_floor`` the distance below which Eq. (17)'s gain stops growing [m],
``r_ee`` the end-effector sphere [m], ``K_o`` (6, 12) the LQR gain of the temporary set point,
``law`` one of ``LAW_PAPER`` / ``LAW_GUARDED``, ``margin`` the clearance the guarded law keeps
its temporary set points at [m], ``a_max`` the guarded law's largest braking acceleration
[m/s²] and ``tension_floor`` the smallest tension the guarded law commands [N]
(:func:`cablerobot.core.control.tension_feasible_command`).

Two laws share Eq. (8)–(17):

``LAW_PAPER``
    The paper as read by the notes: inside ``RR`` every term acts, the end-effector's tangent is
    ``V1 × V2`` with ``V1 = X₀ − X_e``, every cable within ``RR`` adds its lever-rule term.
``LAW_GUARDED``
    The paper's signals with changes that make it safe on a suspended robot:

    1. the end-effector's tangent rounds the obstacle on the anchors' side (leaving it below the
       platform, clear of the cables) without turning back from the goal
       (:func:`slide_direction`); the paper's ``V1 × V2`` chain only where both are degenerate;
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
       stiff, critically damped wall (stiffness ``a_max / margin``) inside it
       (:func:`guard_threat`); a predicted near miss gets the lateral acceleration that widens
       it (:func:`dodge_threat`), so a moving obstacle is dodged across its path rather than
       fled from;
    6. a command that would need a tension below the floor is replaced by the nearest one that
       does not and that still keeps every threat's approach bound (as a penalty ten times
       the command's weight: :func:`cablerobot.core.control.tension_feasible_command`): a
       suspended robot brakes an upward approach only as fast as gravity allows, so the
       command gives way in the other directions and in orientation, not towards the obstacle.
"""

import numpy as np
from numba import njit

from .control import add_regulator_input
from .rotation import rotation_matrix

#: sin of the angle between V1 and V2 below which V1 × V2 is treated as degenerate
DEGENERATE_SIN = 1e-6
LAW_PAPER = 0
LAW_GUARDED = 1
#: closing speed below which the guarded law does not count a threat as closing in [m/s]
CLOSING_SPEED = 0.01
#: how far ahead the guarded law predicts a near miss [s]
DODGE_HORIZON = 1.0
#: below this time to the closest approach the dodge fades out linearly [s]
DODGE_TAU_MIN = 0.1
#: share of a_max a closing threat is allowed to need for braking to the standoff
BRAKE_SHARE = 0.1
#: rate at which a closing threat's speed is held to the braking curve [1/s]
SPEED_GAIN = 10.0
#: most acceleration away from the anchors that giving way to the tension floor may add [m/s²]
FALL_LIMIT = 2.0
#: rotational accelerations weigh as the translation they give at this radius [m]
ROTATION_LEVER = 3.0


# Small 3-vectors inside the per-sample work are tuples of floats: numba keeps them in
# registers, where arrays would be heap allocations (the avoidance law runs every control step).


@njit(cache=True, inline="always")
def _v(a):
    return (a[0], a[1], a[2])


@njit(cache=True, inline="always")
def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@njit(cache=True, inline="always")
def _axpy(a, x, y):
    """``a·x + y``."""
    return (a * x[0] + y[0], a * x[1] + y[1], a * x[2] + y[2])


@njit(cache=True, inline="always")
def _scale(a, x):
    return (a * x[0], a * x[1], a * x[2])


@njit(cache=True, inline="always")
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True, inline="always")
def _norm(v):
    return np.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])


@njit(cache=True, inline="always")
def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@njit(cache=True)
def _unit(v):
    """``v / ‖v‖`` for ``v ≠ 0``, scaled first so that tiny vectors do not lose precision."""
    s = max(abs(v[0]), abs(v[1]), abs(v[2]))
    w = (v[0] / s, v[1] / s, v[2] / s)
    n = _norm(w)
    return (w[0] / n, w[1] / n, w[2] / n)


@njit(cache=True)
def _obstacle_center_into(obstacles, j, t, c, v):
    """Write the centre and velocity of obstacle ``j`` at ``t`` into ``c`` and ``v``."""
    wp_start, wp_t, wp_p, v_after = obstacles[1], obstacles[2], obstacles[3], obstacles[4]
    a, b = wp_start[j], wp_start[j + 1]
    if t <= wp_t[a]:
        for i in range(3):
            c[i] = wp_p[a, i]
            v[i] = v_after[j, i] if (b - a == 1 and t == wp_t[a]) else 0.0
        return
    for k in range(a, b - 1):
        if t <= wp_t[k + 1]:
            h = wp_t[k + 1] - wp_t[k]
            s = (t - wp_t[k]) / h
            for i in range(3):
                c[i] = wp_p[k, i] + s * (wp_p[k + 1, i] - wp_p[k, i])
                v[i] = (wp_p[k + 1, i] - wp_p[k, i]) / h
            return
    dt = t - wp_t[b - 1]
    for i in range(3):
        c[i] = wp_p[b - 1, i] + dt * v_after[j, i]
        v[i] = v_after[j, i]


@njit(cache=True)
def obstacle_center(obstacles, j, t):
    """Centre [m] and velocity [m/s] of obstacle ``j`` at time ``t`` (world frame).

    Before its first waypoint the obstacle rests there (velocity zero, except a single-waypoint
    obstacle at exactly that time, which is already moving on); between waypoints it moves
    linearly; after the last it moves on at its final velocity (Eq. (22) for one waypoint).
    """
    c = np.empty(3)
    v = np.empty(3)
    _obstacle_center_into(obstacles, j, t, c, v)
    return c, v


@njit(cache=True)
def _tangent(V1, V2, V1_fallback):
    """:func:`tangent_direction` on tuples."""
    n2 = _norm(V2)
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
        V3 = _cross(a, V2)
        n3 = _norm(V3)
        na = _norm(a)
        if na > 0.0 and n3 > DEGENERATE_SIN * na * n2:
            return _unit(V3), case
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
    n, case = _tangent(_v(V1), _v(V2), _v(V1_fallback))
    return np.array([n[0], n[1], n[2]]), case


@njit(cache=True)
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


@njit(cache=True)
def _segment_distance(X1, X2, Xo):
    """Distance from ``Xo`` to the segment ``X1 → X2`` [m] (tuples or arrays)."""
    d = _sub(X2, X1)
    o = _sub(Xo, X1)
    dd = _dot(d, d)
    t = 0.0 if dd == 0.0 else _dot(o, d) / dd
    tc = min(max(t, 0.0), 1.0)
    return _norm((o[0] - tc * d[0], o[1] - tc * d[1], o[2] - tc * d[2]))


@njit(cache=True)
def segment_projection(X1, X2, Xo):
    """Projection of ``Xo`` on the line ``X1 → X2`` (Eq. (12)).

    Returns
    -------
    t : float
        ``(Xo − X1)·(X2 − X1)/‖X2 − X1‖²`` (0 at ``X1``, 1 at ``X2``).
    Xm : ndarray, shape (3,)
        ``X1 + t (X2 − X1)``.
    dist : float
        Distance from ``Xo`` to the *segment* (``t`` clamped to [0, 1]) [m].
    """
    d = X2 - X1
    dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
    t = (
        0.0
        if dd == 0.0
        else ((Xo[0] - X1[0]) * d[0] + (Xo[1] - X1[1]) * d[1] + (Xo[2] - X1[2]) * d[2]) / dd
    )
    Xm = X1 + t * d
    return t, Xm, _segment_distance(X1, X2, Xo)


@njit(cache=True)
def cable_setpoint_shift(X1, X2, Xo, c_alpha, t_min):
    """End-effector set-point shift that moves cable ``X1 → X2`` around the obstacle.

    Eq. (13)–(16): ``V1c = Xo − Xm``, ``V2c = X1 − Xm``, ``δ = α_c(d)·V3c/‖V3c‖`` with
    ``V3c = V1c × V2c`` and ``d = ‖Xo − Xm‖``; by the lever rule about the fixed anchor ``X1``
    the attachment (and with it the end-effector set point) moves by ``δ / t``.

    Returns
    -------
    shift : ndarray, shape (3,)
        Set-point shift [m] (zero when not applicable).
    ok : bool
        False when ``t ∉ [t_min, 1]`` (the obstacle projects beyond the cable's ends or too
        close to the anchor for the lever rule), or the obstacle lies on the cable line.
    """
    t, Xm, _ = segment_projection(X1, X2, Xo)
    if t < t_min or t > 1.0:
        return np.zeros(3), False
    V1c = Xo - Xm
    V2c = X1 - Xm
    d = _norm(V1c)
    V3c = _cross(V1c, V2c)
    n3 = _norm(V3c)
    if n3 <= DEGENERATE_SIN * d * _norm(V2c) or n3 == 0.0:
        return np.zeros(3), False
    f = c_alpha * d / t / n3
    return np.array([f * V3c[0], f * V3c[1], f * V3c[2]]), True


@njit(cache=True)
def geometry_buffers(m, n):
    """Uninitialised buffers ``(centers, velocities, tips, tpar, dist)`` for ``m`` obstacles
    and ``n`` cables (see :func:`scene_geometry`)."""
    return (np.empty((m, 3)), np.empty((m, 3)), np.empty((n, 3)), np.empty((m, n)),
            np.empty((m, n)))  # fmt: skip


@njit(cache=True)
def scene_geometry_into(X, t, anchors, attachments, obstacles, geometry):
    """:func:`scene_geometry` written into the buffers of :func:`geometry_buffers`."""
    centers, velocities, tips, tpar, dist = geometry
    m = obstacles[0].shape[0]
    n = anchors.shape[0]
    R = rotation_matrix(X[3:6])
    for i in range(n):
        for k in range(3):
            tips[i, k] = (
                X[k] + R[k, 0] * attachments[i, 0] + R[k, 1] * attachments[i, 1]
                + R[k, 2] * attachments[i, 2]
            )  # fmt: skip
    for j in range(m):
        _obstacle_center_into(obstacles, j, t, centers[j], velocities[j])
        for i in range(n):
            d0 = tips[i, 0] - anchors[i, 0]
            d1 = tips[i, 1] - anchors[i, 1]
            d2 = tips[i, 2] - anchors[i, 2]
            o0 = centers[j, 0] - anchors[i, 0]
            o1 = centers[j, 1] - anchors[i, 1]
            o2 = centers[j, 2] - anchors[i, 2]
            dd = d0 * d0 + d1 * d1 + d2 * d2
            tt = 0.0 if dd == 0.0 else (o0 * d0 + o1 * d1 + o2 * d2) / dd
            tpar[j, i] = tt
            tc = min(max(tt, 0.0), 1.0)
            e0, e1, e2 = o0 - tc * d0, o1 - tc * d1, o2 - tc * d2
            dist[j, i] = np.sqrt(e0 * e0 + e1 * e1 + e2 * e2)


@njit(cache=True)
def scene_geometry(X, t, anchors, attachments, obstacles):
    """Geometry shared by the avoidance law and the clearance log, computed once per sample.

    Returns
    -------
    centers, velocities : ndarray, shape (m, 3)
        Obstacle centres [m] and velocities [m/s] at ``t``.
    tips : ndarray, shape (n, 3)
        Cable attachment points, world frame [m].
    tpar : ndarray, shape (m, n)
        Projection parameter of each obstacle centre on each cable (Eq. (12)).
    dist : ndarray, shape (m, n)
        Distance from each obstacle centre to each cable segment [m].
    """
    geometry = geometry_buffers(obstacles[0].shape[0], anchors.shape[0])
    scene_geometry_into(X, t, anchors, attachments, obstacles, geometry)
    return geometry


@njit(cache=True)
def clearances_into(X, geometry, radius, r_ee, ee, cab):
    """Signed clearances from :func:`scene_geometry` written into ``ee`` (m,), ``cab`` (m, n)."""
    centers, dist = geometry[0], geometry[4]
    m, n = dist.shape
    for j in range(m):
        e0, e1, e2 = X[0] - centers[j, 0], X[1] - centers[j, 1], X[2] - centers[j, 2]
        ee[j] = np.sqrt(e0 * e0 + e1 * e1 + e2 * e2) - r_ee - radius[j]
        for i in range(n):
            cab[j, i] = dist[j, i] - radius[j]


@njit(cache=True)
def clearances_from(X, geometry, radius, r_ee):
    """Signed clearances from :func:`scene_geometry` (see :func:`clearances`)."""
    m, n = geometry[4].shape
    ee = np.empty(m)
    cab = np.empty((m, n))
    clearances_into(X, geometry, radius, r_ee, ee, cab)
    return ee, cab


@njit(cache=True)
def clearances(X, t, anchors, attachments, obstacles, r_ee):
    """Signed clearances of the end-effector sphere and of every cable to every obstacle.

    Returns
    -------
    ee : ndarray, shape (m,)
        ``‖p − Xo‖ − r_ee − r_o`` [m] (≤ 0: collision).
    cab : ndarray, shape (m, n)
        Distance from the obstacle centre to the cable segment minus ``r_o`` [m].
    """
    geometry = scene_geometry(X, t, anchors, attachments, obstacles)
    return clearances_from(X, geometry, obstacles[0], r_ee)


@njit(cache=True)
def _perp_unit(a, e2, tol):
    """Unit component of ``a`` perpendicular to the unit ``e2``, and whether it is usable."""
    perp = _axpy(-_dot(a, e2), e2, a)
    npp = _norm(perp)
    na = _norm(a)
    if na > 0.0 and npp > tol * na:
        return _unit(perp), True
    return perp, False


@njit(cache=True)
def _slide(V2, to_anchors, to_goal, V1, V1_fallback):
    """:func:`slide_direction` on tuples."""
    n2 = _norm(V2)
    if n2 == 0.0:
        return (1.0, 0.0, 0.0)
    e2 = (V2[0] / n2, V2[1] / n2, V2[2] / n2)
    up, ok_up = _perp_unit(to_anchors, e2, 0.2)
    side, ok_side = _perp_unit(to_goal, e2, 1e-3)
    if ok_up and ok_side:
        both = (up[0] + side[0], up[1] + side[1], up[2] + side[2])
        nb = _norm(both)
        if nb > 1e-6:  # round the anchors' side without turning back from the goal
            return (both[0] / nb, both[1] / nb, both[2] / nb)
        return side
    if ok_up:
        return up
    if ok_side:
        return side
    n3, _ = _tangent(V1, V2, V1_fallback)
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
        As in :func:`tangent_direction`.

    Returns
    -------
    ndarray, shape (3,)
        Unit vector perpendicular to ``V2``.
    """
    n = _slide(_v(V2), _v(to_anchors), _v(to_goal), _v(V1), _v(V1_fallback))
    return np.array([n[0], n[1], n[2]])


@njit(cache=True)
def _keep_outside(center, point, radius):
    """``point`` moved radially onto the sphere (``center``, ``radius``) if it lies inside."""
    d = _sub(point, center)
    nd = _norm(d)
    if nd >= radius or nd == 0.0:
        return point  # nd = 0: no direction to push along; the caller's tangent already moved it
    return _axpy(radius / nd, d, center)


@njit(cache=True)
def guard_threat(u, v_close, e_hat, lam, k_e, gap, a_max, depth=0.0, stiffness=0.0):
    """Guarded law: bound the command's approach towards one threat (modifies ``u`` in place).

    With ``a = u·ê`` the commanded acceleration towards the obstacle: while the threat is not
    closing in, an approach ``a > 0`` is weighted by ``k_e`` (Eq. (17)'s main-signal gain,
    applied to the approach only, so the tangential part still carries the end-effector on
    towards the goal); while it closes in at ``v_c``, its speed is held to the braking curve
    ``v_b = √(2 a_b gap)``, ``a_b = BRAKE_SHARE · a_max · lam`` the braking the threat point
    is allotted: below the curve ``a`` may not exceed ``SPEED_GAIN (v_b − v_c) / lam``, at or
    above it ``a`` is held at or below ``−v_c² / (2 gap lam)``, the deceleration that stops it
    at the standoff (up to ``a_max``). Inside the standoff (``depth > 0``) ``a`` is held at or
    below ``−(k_w depth + 2√k_w v_c) / lam``,
    a critically damped wall of stiffness ``k_w`` that pushes the threat back out against
    whatever carried it in (model error, a moving obstacle). The lever factor ``lam`` enters
    because the threat point moves ``lam`` times the end-effector's translation.

    Parameters
    ----------
    u : ndarray, shape (6,)
        Regulator input; its translational part is modified.
    v_close : float
        Closing speed of the threat point towards the obstacle [m/s] (positive: closing).
    e_hat : ndarray, shape (3,)
        Unit direction from the threat point to the obstacle.
    lam : float
        Lever factor, in (0, 1].
    k_e : float
        Eq. (17)'s main-signal gain for this threat, in [0, 1].
    gap : float
        Distance left to the standoff [m] (floored by the caller).
    a_max : float
        Largest braking acceleration of the end-effector [m/s²].
    depth : float
        How far the threat point is inside the standoff [m] (≤ 0 outside).
    stiffness : float
        ``k_w`` [1/s²].

    Returns
    -------
    float
        The bound now met, ``u·ê`` [m/s²].
    """
    a_in = u[0] * e_hat[0] + u[1] * e_hat[1] + u[2] * e_hat[2]
    target = k_e * a_in if a_in > 0.0 else a_in
    if v_close > 0.0:
        v_allowed = np.sqrt(2.0 * BRAKE_SHARE * a_max * lam * gap)
        if v_close >= v_allowed:
            target = min(target, -min(v_close * v_close / (2.0 * gap) / lam, a_max))
        else:
            target = min(target, SPEED_GAIN * (v_allowed - v_close) / lam)
    if depth > 0.0:
        push = (stiffness * depth + 2.0 * np.sqrt(stiffness) * v_close) / lam
        target = min(target, -min(push, a_max))
    for k in range(3):
        u[k] += (target - a_in) * e_hat[k]
    return target


@njit(cache=True)
def dodge_threat(u, r_vec, w_vec, lam, rho, horizon, a_max, prefer):
    """Guarded law: widen a predicted near miss to the standoff (modifies ``u`` in place).

    With the threat point at ``r`` from the obstacle and moving at ``w`` relative to it, the
    constant-velocity closest approach is at ``τ* = −r·w/‖w‖²`` with miss vector
    ``m = r + τ* w``. If ``0 < τ* < horizon`` and ``‖m‖ < rho``, the lateral acceleration
    ``2 (rho − ‖m‖)/τ*²`` along ``m̂`` (perpendicular to ``w``) opens the miss to ``rho`` by then;
    it acts through the lever factor ``lam``, is capped at ``a_max``, and fades out linearly for
    ``τ* < DODGE_TAU_MIN`` (with ``τ*`` floored there), so that it has no jump as the closest
    approach arrives; relative speeds below
    ``CLOSING_SPEED`` are left to :func:`guard_threat` (a prediction would only chatter). A
    head-on approach (``m ≈ 0``) dodges along ``prefer``'s component
    perpendicular to ``w``.
    """
    ww = _dot(w_vec, w_vec)
    if ww < CLOSING_SPEED * CLOSING_SPEED:
        return  # creeping: the approach bound handles it; a prediction would only chatter
    if _norm(r_vec) <= rho and ww < (5.0 * CLOSING_SPEED) ** 2:
        return  # creeping inside the standoff: the approach bound holds it; a dodge would chatter
    tau = -_dot(r_vec, w_vec) / ww
    if tau <= 0.0 or tau >= horizon:
        return
    miss = _axpy(tau, w_vec, r_vec)
    nm = _norm(miss)
    if nm >= rho:
        return
    if nm > 1e-4:
        dirn = (miss[0] / nm, miss[1] / nm, miss[2] / nm)
    else:
        sw = np.sqrt(ww)
        wn = (w_vec[0] / sw, w_vec[1] / sw, w_vec[2] / sw)
        side = _axpy(-_dot(prefer, wn), wn, prefer)
        nd = _norm(side)
        if nd < 1e-9:
            return
        dirn = (side[0] / nd, side[1] / nd, side[2] / nd)
    # continuous as the closest approach arrives (τ* → 0), where dodging no longer widens the
    # miss and the approach bound takes over: a switch there would be a one-sample torque spike
    t_eff = max(tau, DODGE_TAU_MIN)
    a = min(2.0 * (rho - nm) / (t_eff * t_eff) * min(tau / DODGE_TAU_MIN, 1.0) / lam, a_max)
    for k in range(3):
        u[k] += a * dirn[k]


@njit(cache=True)
def _set_threat(thr, q, e_hat, lam, k_e, dist, rho, d_floor, r_vec, w_vec):
    """Fill row ``q`` of the threat buffer (layout in :func:`avoidance_input_into`)."""
    for k in range(3):
        thr[q, k] = e_hat[k]
        thr[q, 7 + k] = r_vec[k]
        thr[q, 10 + k] = w_vec[k]
    thr[q, 3] = _dot(w_vec, e_hat)
    thr[q, 4] = lam
    thr[q, 5] = k_e
    thr[q, 6] = max(dist - rho, d_floor)
    thr[q, 13] = rho
    thr[q, 14] = rho - dist


@njit(cache=True)
def avoidance_workspace(m, n):
    """Buffers of :func:`avoidance_input_into` for ``m`` obstacles and ``n`` cables.

    ``(u, u_main, ee_active, cable_active, setpoints, threats, metric, limits, bounds,
    status)``.
    """
    k = m * (n + 1) + 1
    # the metric in which a tension-infeasible command gives way (a constant of the law)
    metric = np.eye(6)
    for i in range(3, 6):
        metric[i, i] = ROTATION_LEVER * ROTATION_LEVER
    return (np.zeros(6), np.zeros(6), np.zeros(m), np.zeros((m, n)), np.full((m, 3), np.nan),
            np.empty((k, 15)), metric, np.zeros((k, 6)), np.zeros(k), np.zeros(2))  # fmt: skip


@njit(cache=True)
def avoidance_input_from(X, Xd, X_start, X_goal, K, anchors, obstacles, avoid, geometry):
    """Combined regulator input: main set point plus every active avoidance term (Eq. (11), (17)).

    Outside every safety sphere this is ``u* = −K [X − X_f; Ẋ]`` (Eq. (5)). Each threat
    (the end-effector, or a cable, within ``RR`` of an obstacle) contributes
    ``k_o · (−K_o [X − X₂e; Ẋ])`` with its own temporary set point ``X₂e`` (translation shifted,
    orientation target unchanged) and Eq. (17)'s gain ``k_o``. The paper's law weights the main
    signal by ``k_e = d/RR`` of the closest threat; the guarded law applies each threat's ``k_e``
    to the main signal's approach towards it and brakes a closing threat (:func:`guard_threat`).
    See the module docstring for the two laws.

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
    obstacles, avoid : tuple
        See the module docstring.
    geometry : tuple
        :func:`scene_geometry` at ``X`` and the current time.

    Returns
    -------
    u : ndarray, shape (6,)
    u_main : ndarray, shape (6,)
        The main signal alone, ``−K [X − X_f; Ẋ]``.
    ee_active : ndarray, shape (m,)
        1.0 where the end-effector term of obstacle ``j`` is active.
    cable_active : ndarray, shape (m, n)
        1.0 where the term of cable ``i`` for obstacle ``j`` is active.
    setpoints : ndarray, shape (m, 3)
        End-effector temporary set point of each obstacle (NaN when inactive).
    """
    work = avoidance_workspace(obstacles[0].shape[0], anchors.shape[0])
    avoidance_input_into(X, Xd, X_start, X_goal, K, anchors, obstacles, avoid, geometry, work)
    return work[0], work[1], work[2], work[3], work[4]


@njit(cache=True)
def avoidance_input_into(X, Xd, X_start, X_goal, K, anchors, obstacles, avoid, geometry, work):
    """:func:`avoidance_input_from` written into the buffers of :func:`avoidance_workspace`.

    Nothing is allocated on the guarded law's path (the control loop calls this every step).
    The threat buffer holds one row per threat whose approach is bounded once every signal is
    summed: ``ê`` (0:3), ``v_c`` (3), ``λ`` (4), ``k_e`` (5), gap (6), ``r`` (7:10), ``w``
    (10:13), ``ρ`` (13), depth inside the standoff (14). For
    :func:`cablerobot.core.control.tension_feasible_command` (with the workspace's constant
    ``metric``) it leaves the approach bounds ``limits[q]·u ≤ bounds[q]``, ``q < status[1]``;
    ``status[0]`` is 1.0 when some obstacle is within a safety sphere.
    """
    u, u_main, ee_active, cable_active, setpoints, thr, _metric, limits, bounds, status = work
    ee_on, cables_on, RR, c_alpha, c_alpha_c, t_min, d_floor = (
        avoid[0], avoid[1], avoid[2], avoid[3], avoid[4], avoid[5], avoid[6]
    )  # fmt: skip
    r_ee, K_o, law, margin, a_max = avoid[7], avoid[8], avoid[9], avoid[10], avoid[11]
    guarded = law == LAW_GUARDED
    radius = obstacles[0]
    m = radius.shape[0]
    n = anchors.shape[0]
    g = _v(X_goal)
    u_main[:] = 0.0
    add_regulator_input(X, Xd, g, X_goal, K, 1.0, u_main)
    u[:] = u_main
    ee_active[:] = 0.0
    cable_active[:] = 0.0
    setpoints[:] = np.nan
    status[0] = 0.0
    status[1] = 0.0
    if not (ee_on or cables_on) or m == 0:
        return
    centers, velocities, tips, tpar, dists = geometry
    near = False
    for j in range(m):
        d0, d1, d2 = centers[j, 0] - X[0], centers[j, 1] - X[1], centers[j, 2] - X[2]
        if (ee_on and d0 * d0 + d1 * d1 + d2 * d2 < RR * RR) or (cables_on and dists[j].min() < RR):
            near = True
            break
    if not near:  # nothing within any safety sphere: the main signal alone (Eq. (5))
        return
    status[0] = 1.0
    wall = a_max / max(margin, d_floor)
    p = _v(X)
    v = _v(Xd)
    to_goal = _sub(g, p)
    V1 = _sub(_v(X_start), p)
    V1f = _sub(p, g)
    ta0, ta1, ta2 = -p[0], -p[1], -p[2]
    for i in range(n):
        ta0 += anchors[i, 0] / n
        ta1 += anchors[i, 1] / n
        ta2 += anchors[i, 2] / n
    to_anchors = (ta0, ta1, ta2)
    d_ie = _norm(V1)
    k_e = 1.0
    u[:] = 0.0  # the avoidance terms; the main signal is added with its weight at the end
    n_thr = 0
    for j in range(m):
        c = _v(centers[j])
        vo = _v(velocities[j])
        V2 = _sub(c, p)
        d_oe = _norm(V2)
        rel = _sub(v, vo)
        closing = _dot(rel, V2) > CLOSING_SPEED * d_oe
        if ee_on and d_oe < RR:
            if guarded:
                rho = min(radius[j] + r_ee + margin, RR - d_floor)
                ahead = _segment_distance(p, g, c) < rho  # it blocks the straight way to the goal
                k_o, k_e_j = adaptive_gains(d_ie, d_oe, RR, d_floor, rho)
                e_hat = _scale(1.0 / max(d_oe, 1e-12), V2)
                _set_threat(thr, n_thr, e_hat, 1.0, k_e_j, d_oe, rho, d_floor, _sub(p, c), rel)
                n_thr += 1
                if ahead or closing:
                    n3 = _slide(V2, to_anchors, to_goal, V1, V1f)
                    # α(d) capped at RR: the temporary set point stays within sensing range
                    sp = _keep_outside(c, _axpy(min(c_alpha * d_oe, RR), n3, p), rho)
                    add_regulator_input(X, Xd, sp, X_goal, K_o, k_o, u)
                    ee_active[j] = 1.0
                    setpoints[j, 0], setpoints[j, 1], setpoints[j, 2] = sp
            else:
                n3, _ = _tangent(V1, V2, V1f)
                sp = _axpy(c_alpha * d_oe, n3, p)
                k_o, k_e_j = adaptive_gains(d_ie, d_oe, RR, d_floor, 0.0)
                add_regulator_input(X, Xd, sp, X_goal, K_o, k_o, u)
                k_e = min(k_e, k_e_j)
                ee_active[j] = 1.0
                setpoints[j, 0], setpoints[j, 1], setpoints[j, 2] = sp
        if not cables_on:
            continue
        ee_clear = d_oe - r_ee
        for i in range(n):
            dist = dists[j, i]
            if dist >= RR:
                continue
            tc = tpar[j, i]
            if guarded:
                # Where the end-effector is the nearer part its own term acts instead. An
                # anchored cable cannot go round an obstacle, only keep it on the side it is
                # on, so the cable is only guarded: the main signal's approach is faded out at
                # the standoff and a closing cable point is braked (or stepped away from a
                # moving obstacle). A set-point push here would balance the main signal far
                # from the goal and hold the end-effector there.
                if dist >= ee_clear or tc < t_min or tc > 1.0 or dist == 0.0:
                    continue
                a = _v(anchors[i])
                Xm = _axpy(tc, _sub(_v(tips[i]), a), a)
                rho = min(radius[j] + margin, RR - d_floor)
                # the approach fades over one margin above the standoff (over the whole safety
                # sphere it would slow every goal that lies near a cable)
                k_e_j = min(max((dist - rho) / max(margin, d_floor), 0.0), 1.0)
                _set_threat(thr, n_thr, _scale(1.0 / dist, _sub(c, Xm)), tc, k_e_j, dist, rho,
                            d_floor, _sub(Xm, c), _axpy(tc, v, _scale(-1.0, vo)))  # fmt: skip
                n_thr += 1
                cable_active[j, i] = 1.0
            else:
                shift, ok = cable_setpoint_shift(anchors[i], tips[i], centers[j], c_alpha_c, t_min)
                if not ok:
                    continue
                k_o, k_e_j = adaptive_gains(d_ie, dist, RR, d_floor, 0.0)
                k_e = min(k_e, k_e_j)
                add_regulator_input(X, Xd, _axpy(1.0, _v(shift), p), X_goal, K_o, k_o, u)
                cable_active[j, i] = 1.0
    for k in range(6):
        u[k] += k_e * u_main[k]
    for q in range(n_thr):
        dodge_threat(u, thr[q, 7:10], thr[q, 10:13], thr[q, 4], thr[q, 13], DODGE_HORIZON, a_max,
                     to_anchors)  # fmt: skip
    for q in range(n_thr):
        bounds[q] = guard_threat(u, thr[q, 3], thr[q, 0:3], thr[q, 4], thr[q, 5], thr[q, 6],
                                 a_max, thr[q, 14], wall)  # fmt: skip
        limits[q, 0:3] = thr[q, 0:3]
        limits[q, 3:6] = 0.0
    # giving way may not drop the end-effector away from the anchors faster than FALL_LIMIT
    # beyond the command: on a suspended robot that is the one escape always feasible, and low
    # in the workspace, where the cables are steep and lateral authority small, it runs away
    na = _norm(to_anchors)
    if guarded and na > 0.0:
        for k in range(3):
            limits[n_thr, k] = -to_anchors[k] / na
        limits[n_thr, 3:6] = 0.0
        bounds[n_thr] = -_dot(u, to_anchors) / na + FALL_LIMIT
        n_thr += 1
    status[1] = n_thr
