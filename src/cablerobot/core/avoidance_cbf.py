"""A barrier-function safety filter over the guarded law's signals (``LAW_CBF``).

Every clearance the scene measures within the safety sphere, the end-effector sphere's and each
cable segment's to each obstacle, is a barrier ``h ≥ 0`` with

    h = (distance) − (obstacle radius + r_ee + δ)      (end-effector)
    h = (distance) − (obstacle radius + δ)             (cable)

``δ`` the barrier margin. Both have relative degree two in the pose, so the filter keeps the
second-order (exponential) barrier condition

    ḧ + 2 k ḣ + k² h ≥ 0,

which, while it holds from a start with ``h ≥ 0`` and ``ḣ + k h ≥ 0``, keeps ``h ≥ 0`` (``ḣ + k h``
then stays non-negative, and ``h`` is bounded below by a decay of rate ``k``). A barrier first
met inside the safety sphere closing faster than ``k h`` is not covered: the filter then pulls
``h`` back as fast as the tension floor lets it.

Under feedback linearization ``Ẍ = v + Δ`` (the command, and the acceleration error ``Δ`` of an
inexact model: 0.1 kg of unknown load on 1 kg gives about 0.9 m/s² along gravity), and ``ḧ`` is
affine in ``v``: each barrier is a row ``E·v ≤ bound`` built here, kept for every translational
error ``‖Δ‖ ≤ Δ_max`` (``barrier_accel_error``; the row's bound is lowered by ``s Δ_max``).
Without that term the error acts on the barrier as a constant push of ``Δ / k²`` into it
(5.6 cm at ``k = 4``).

The nominal command is the guarded law's (:mod:`cablerobot.core.avoidance_guarded`) without its
guard (Eq. (17)'s fade of the main signal's approach, the braking curve and the wall): the main
signal, the temporary set points that slide the end-effector round an obstacle and the dodge
of a predicted near miss. The barriers keep the clearances; the guard, on top of them, held
the end-effector off goals near an obstacle (the fade scales the push that carries the unknown
load). Its approach rows are soft rows at the nominal command's own approach, so that giving
way never pushes a part towards an obstacle harder than the nominal law did; the barrier rows
are added with a weight ``BARRIER_WEIGHT`` times the
command's and the tension floor as a hard bound, and the command actually sent is the solution
of that small QP (:func:`cablerobot.core.give_way.give_way_into`), computed only where the nominal
command breaks a barrier row or the floor. Before that, near an obstacle, the nominal command
and every row are shifted by the filter's estimate of ``Δ``
(:mod:`cablerobot.core.accel_observer`); the robustness share above is kept whole (halved, it
cost collisions on the tuning seeds).

Derivatives: with ``r`` from the obstacle centre ``c`` to the nearest point ``q`` of the part,
``d = ‖r‖``, ``n̂ = r / d`` and ``w = q̇ − ċ``,

    ḋ = n̂·w,     d̈ = n̂·(q̈ − c̈) + (‖w‖² − (n̂·w)²) / d.

An obstacle moves at constant velocity between waypoints (``c̈ = 0``). A cable's nearest point
is taken at its current parameter ``s`` (``q = a + s (b − a)``, anchor ``a``, attachment
``b = x + R b_B``): ``q̇ = s ḃ``, ``ḃ = ẋ + ω × (R b_B)`` with the world angular velocity
``ω = R P Θ̇`` (``P Θ̇`` is the body's, Eq. (1)), whose rate is ``R (P Θ̈ + Ṗ Θ̇)``, and

    n̂·q̈ = s [n̂·ẍ + (Pᵀ Rᵀ (R b_B × n̂))·Θ̈ + n̂·((R Ṗ Θ̇) × R b_B + ω × (ω × R b_B))].

Holding ``s`` gives the exact first derivative (the envelope theorem). The second derivative
of the held distance ``f(s, t) = ‖q(s, t) − c(t)‖`` over-estimates ``d̈``: where the nearest
point lies inside the segment (``0 < s < 1``) it moves along the cable, and

    d̈ = f_tt − f_st² / f_ss,     f_ss = L² / d,     f_st = n̂·ḃ + (b − a)·w / d

(``L = ‖b − a‖``; ``f_tt`` the held form above), the term subtracted being, for a cable at
rest, the ``‖w_∥‖²/d`` of an obstacle sliding along it, which the held form would count as
the distance opening. With it the rows are exact; at an end of the segment (``s`` clamped) the
nearest point is that end and the held form is exact. The barrier margin ``δ`` carries the
1 ms hold of the command and the penalty's give where a barrier and the tension floor cannot
both be kept.

Where a speed limit ``v̄`` is set, one more row keeps ``v̄ − ‖ẋ‖ ≥ 0`` (relative degree one,
:func:`speed_row_into`): with the tension floor hard, falling is the escape always open to a
suspended robot, and a barrier that keeps asking for it would otherwise let the end-effector
fall ever faster.

Where a ceiling is set, one more row keeps the end-effector below it (:func:`ceiling_row_into`,
relative degree two, like the clearances): a barrier met by an obstacle that rises under the
end-effector, or along a cable towards its anchor, pushes the robot up, and a suspended robot
pushed up reaches the anchors' plane, where its cables lie flat and no command keeps them clear.
The ceiling is a bound the filter sets itself, not an obstacle: its row weighs
``CEILING_WEIGHT``, a hundredth of a clearance's, so that where the two cannot both be kept
with the tension floor the QP breaks the ceiling's row by about 99 % of the conflict and the
clearance's by 1 % (with equal weights each broke by half; in hard-campaign runs a robot
pressed against the ceiling by a rising obstacle was then struck).
"""

import numpy as np
from numba import njit

from .vec3 import cross, dot, norm, sub, vec

#: weight of a barrier row's violation against the command's own (the approach bounds of the
#: guarded law weigh PENALTY_WEIGHT): large, so that a barrier gives way only where it cannot
#: be kept together with the tension floor
BARRIER_WEIGHT = 1.0e4
#: weight of the ceiling's row: well above the command's and its approach rows', well below a
#: clearance's, so that where the ceiling and a clearance cannot both be kept with the tension
#: floor the ceiling, a bound the filter sets itself, gives way before a clearance does
CEILING_WEIGHT = 1.0e2
#: the least weight of a row the filter keeps (barrier, speed and ceiling rows); the nominal
#: command's approach rows weigh less and never call for the give-way
KEPT_WEIGHT = CEILING_WEIGHT
#: the ceiling's row is written where its bound is below the one it has at rest this far
#: below the ceiling [m]: k²·0.15 − Δ_max, 8.6 m/s² (k = 8 /s, Δ_max = 1). A climb meets the
#: row with that bound whatever its speed (0.15 m below the ceiling at rest, 0.40 m at
#: 1 m/s): as it appears it binds only a command of more than 8.6 m/s² towards the ceiling.
#: Written within a fixed 0.15 m instead, it met a climb faster than (k²·0.15 − Δ_max)/2k,
#: 0.54 m/s, with a bound already negative: a step in the command
CEILING_BAND = 0.15


@njit(cache=True, inline="always")
def _mat_vec(A, x):
    """``A x`` of a 3×3 array and a 3-tuple, as a tuple."""
    return (A[0, 0] * x[0] + A[0, 1] * x[1] + A[0, 2] * x[2],
            A[1, 0] * x[0] + A[1, 1] * x[1] + A[1, 2] * x[2],
            A[2, 0] * x[0] + A[2, 1] * x[1] + A[2, 2] * x[2])  # fmt: skip


@njit(cache=True, inline="always")
def _mat_t_vec(A, x):
    """``Aᵀ x`` of a 3×3 array and a 3-tuple, as a tuple."""
    return (A[0, 0] * x[0] + A[1, 0] * x[1] + A[2, 0] * x[2],
            A[0, 1] * x[0] + A[1, 1] * x[1] + A[2, 1] * x[2],
            A[0, 2] * x[0] + A[1, 2] * x[1] + A[2, 2] * x[2])  # fmt: skip


@njit(cache=True, _nrt=False)
def barrier_row(limits, bounds, weights, q, n_hat, lever_rot, s, h, h_dot, curv, extra, k,
                d_max):  # fmt: skip
    """Write barrier row ``q``:
    ``−s [n̂, lever_rot]·v ≤ 2 k ḣ + k² h + curv + s·extra − s·d_max``.

    ``n̂`` and ``lever_rot`` are 3-tuples (translation and Euler-angle parts of ``∂d/∂X / s``),
    ``curv = (‖w‖² − (n̂·w)²)/d`` and ``extra`` the velocity part of ``n̂·q̈ / s``.
    """
    for a in range(3):
        limits[q, a] = -s * n_hat[a]
        limits[q, 3 + a] = -s * lever_rot[a]
    bounds[q] = 2.0 * k * h_dot + k * k * h + curv + s * (extra - d_max)
    weights[q] = BARRIER_WEIGHT


@njit(cache=True, inline="always")
def barrier_rows_into(X, Xd, R, P, Pd, anchors, radius, geometry, avoid, limits, bounds,
                      weights, n0):  # fmt: skip
    """Append the barrier rows of every clearance within the safety sphere; returns ``n_bound``.

    Parameters
    ----------
    X, Xd : ndarray, shape (6,)
        Pose and pose rate (world frame; the measured state the controller uses).
    R : ndarray, shape (3, 3)
        Rotation at ``X`` (body to world).
    P, Pd : ndarray, shape (3, 3)
        ``ω_b = P Θ̇`` (body angular velocity) and the time derivative of ``P`` at ``X``
        (:func:`cablerobot.core.rotation.euler_rate_matrix`, ``euler_rate_matrix_dot``).
    anchors : ndarray, shape (n, 3)
    radius : ndarray, shape (m,)
        Obstacle radii [m].
    geometry : Geometry
        The scene at ``X`` and the current time (centres, velocities, attachment points,
        cable parameters and distances).
    avoid : AvoidSettings
        ``safety_radius``, ``ee_radius``, ``t_min``, ``barrier_rate`` (``k``, 1/s),
        ``barrier_margin`` (``δ``, m) and ``barrier_accel_error`` (``Δ_max``, m/s²);
        ``ee_on`` / ``cables_on`` choose the parts guarded.
    limits, bounds, weights : ndarray
        Rows ``n0, n0 + 1, …`` written (``E``, right-hand side, penalty weight).
    n0 : int
        First row to write.
    """
    k = avoid.barrier_rate
    d_max = avoid.barrier_accel_error
    delta = avoid.barrier_margin
    RR = avoid.safety_radius
    p = vec(X)
    pd = (Xd[0], Xd[1], Xd[2])
    td = (Xd[3], Xd[4], Xd[5])
    om = _mat_vec(R, _mat_vec(P, td))  # world angular velocity
    al = _mat_vec(R, _mat_vec(Pd, td))  # the part of its rate that Θ̈ does not give
    zero = (0.0, 0.0, 0.0)
    q = n0
    for j in range(radius.shape[0]):
        c = vec(geometry.centers[j])
        vo = vec(geometry.velocities[j])
        if avoid.ee_on:
            r = sub(p, c)
            d = norm(r)
            if 0.0 < d < RR:
                n_hat = (r[0] / d, r[1] / d, r[2] / d)
                w = sub(pd, vo)
                h_dot = dot(n_hat, w)
                curv = (dot(w, w) - h_dot * h_dot) / d
                h = d - (radius[j] + avoid.ee_radius + delta)
                barrier_row(limits, bounds, weights, q, n_hat, zero, 1.0, h, h_dot, curv, 0.0, k,
                            d_max)  # fmt: skip
                q += 1
        if not avoid.cables_on:
            continue
        for i in range(anchors.shape[0]):
            d = geometry.dist[j, i]
            if d >= RR or d == 0.0:
                continue
            s = min(max(geometry.tpar[j, i], 0.0), 1.0)
            if s < avoid.t_min:
                continue  # next to the anchor the pose moves the cable too little to steer
            a = vec(anchors[i])
            tip = vec(geometry.tips[i])
            rb = sub(tip, p)  # R b_B, the attachment's lever in the world frame
            qpt = (a[0] + s * (tip[0] - a[0]), a[1] + s * (tip[1] - a[1]),
                   a[2] + s * (tip[2] - a[2]))  # fmt: skip
            r = sub(qpt, c)
            n_hat = (r[0] / d, r[1] / d, r[2] / d)
            wr = cross(om, rb)
            w = (s * (pd[0] + wr[0]) - vo[0], s * (pd[1] + wr[1]) - vo[1],
                 s * (pd[2] + wr[2]) - vo[2])  # fmt: skip
            h_dot = dot(n_hat, w)
            curv = (dot(w, w) - h_dot * h_dot) / d
            if 0.0 < geometry.tpar[j, i] < 1.0:
                # the nearest point slides along the cable as both move: held, it would count
                # that sliding as curvature, ‖w_∥‖²/d, an opening that is not there (the
                # envelope correction of the module docstring)
                ax = sub(tip, a)
                f_st = dot(n_hat, (pd[0] + wr[0], pd[1] + wr[1], pd[2] + wr[2])) + dot(ax, w) / d
                curv -= d * f_st * f_st / dot(ax, ax)
            h = d - (radius[j] + delta)
            lever_rot = _mat_t_vec(P, _mat_t_vec(R, cross(rb, n_hat)))
            acc = cross(al, rb)
            cen = cross(om, wr)
            extra = dot(n_hat, (acc[0] + cen[0], acc[1] + cen[1], acc[2] + cen[2]))
            barrier_row(limits, bounds, weights, q, n_hat, lever_rot, s, h, h_dot, curv, extra, k,
                        d_max)  # fmt: skip
            q += 1
    return q


@njit(cache=True, _nrt=False)
def speed_row_into(Xd, avoid, limits, bounds, weights, q):
    """Append the speed barrier's row, where it applies; returns the next free row.

    ``h = v̄ − ‖ẋ‖ ≥ 0`` (``v̄ = avoid.speed_limit``, the end-effector's translational speed
    in the world frame) has relative degree one, ``ḣ = −ẋ̂·ẍ``, so the filter keeps
    ``ḣ + k h ≥ 0`` (``k = avoid.barrier_rate``), robust to ``‖Δ‖ ≤ Δ_max`` as the clearance
    rows are:

        ẋ̂·v ≤ k (v̄ − ‖ẋ‖) − Δ_max.

    The row is written only above ``v̄ / 2``: below, its bound (``k v̄ / 2 − Δ_max``) leaves far
    more than any regulator's push, and at rest its direction is not defined.

    Why: with the tension floor as a hard bound, the one escape always open to a suspended
    robot is to fall. A cable barrier met by an obstacle that follows the cable can keep
    asking for it, and without a speed bound the filter let the end-effector reach 4.8 m/s
    in a hard-campaign case (the fastest obstacle-free run of those tasks: 0.56 m/s).
    """
    vbar = avoid.speed_limit
    sp = norm(Xd)  # its first three entries: the translational speed
    if not sp > 0.5 * vbar:  # also where the limit is inf (none)
        return q
    for a in range(3):
        limits[q, a] = Xd[a] / sp
        limits[q, 3 + a] = 0.0
    bounds[q] = avoid.barrier_rate * (vbar - sp) - avoid.barrier_accel_error
    weights[q] = BARRIER_WEIGHT
    return q + 1


@njit(cache=True, _nrt=False)
def ceiling_row_into(X, Xd, avoid, limits, bounds, weights, q):
    """Append the ceiling barrier's row, where it applies; returns the next free row.

    ``h = ĝ·x − c ≥ 0`` keeps the end-effector's reference point ``x`` at least ``c`` down
    along gravity's unit vector ``ĝ`` (``avoid.down``; ``c = avoid.ceiling``, the lowest
    anchor's ``ĝ·a`` plus the settings' gap, set by
    :meth:`cablerobot.obstacles.AvoidanceSettings.pack`). It has relative degree two,
    ``ḧ = ĝ·ẍ``, and is kept as the clearances are, robust to ``‖Δ‖ ≤ Δ_max``:

        −ĝ·v ≤ 2k ĝ·ẋ + k² h − Δ_max.

    The row is written only where a ceiling is set (``c`` finite) and its bound is below
    ``k² CEILING_BAND − Δ_max``, the bound it has at rest ``CEILING_BAND`` below the ceiling: a
    climb, however fast, meets it with that bound, so that as it appears it binds only a
    command pushing that hard towards the ceiling. Its weight is ``CEILING_WEIGHT`` (it gives
    way before a clearance's row).

    Why: on a suspended robot, up is where a clearance's barrier sends the end-effector when an
    obstacle rises under it or along a cable towards the cable's anchor; near the anchors'
    plane the cables lie flat, the tensions for a given wrench grow without bound, and in
    hard-campaign runs the cable was struck there.
    """
    h = ceiling_height(X, avoid)
    if h == np.inf:
        return q  # no ceiling set
    down = avoid.down
    h_dot = down[0] * Xd[0] + down[1] * Xd[1] + down[2] * Xd[2]
    k = avoid.barrier_rate
    bound = 2.0 * k * h_dot + k * k * h - avoid.barrier_accel_error
    if not bound < k * k * CEILING_BAND - avoid.barrier_accel_error:
        return q
    for a in range(3):
        limits[q, a] = 0.0 - down[a]
        limits[q, 3 + a] = 0.0
    bounds[q] = bound
    weights[q] = CEILING_WEIGHT
    return q + 1


@njit(cache=True, inline="always")
def ceiling_height(p, avoid):
    """``h = ĝ·p − c``, how far the point ``p`` (world frame [m]) lies below the ceiling of
    :func:`ceiling_row_into` (negative above it; inf where no ceiling is set)."""
    c = avoid.ceiling
    if not c < np.inf:
        return np.inf
    down = avoid.down
    return down[0] * p[0] + down[1] * p[1] + down[2] * p[2] - c


@njit(cache=True, _nrt=False)
def rests_below_ceiling(p, avoid):
    """Whether the ceiling's row (:func:`ceiling_row_into`) lets the robot rest with its
    end-effector at ``p`` (world frame [m]): at ``ẋ = 0`` it admits the command ``v = 0``
    where ``k² h ≥ Δ_max``, ``h ≥ Δ_max / k²``. True where no ceiling is set.

    Why: a refuge or via pose (:mod:`cablerobot.core.refuge`, :mod:`cablerobot.core.escape`)
    above that height is one the ceiling holds the robot away from; steering to it leaves the
    robot pressed against the ceiling short of its target.
    """
    h = ceiling_height(p, avoid)
    if h == np.inf:
        return True
    k = avoid.barrier_rate
    return k * k * h >= avoid.barrier_accel_error
