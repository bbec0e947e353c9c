"""Obstacles and their geometry against the robot: motion, projections, clearances.

Obstacles are spheres whose centres follow piecewise-linear paths (:class:`Obstacles`); at each
sample the geometry that the avoidance laws and the clearance log share is computed once
(:class:`Geometry`). The laws themselves are in :mod:`cablerobot.core.avoidance`.
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from .rotation import rotation_matrix
from .vec3 import dot, norm, sub


class Obstacles(NamedTuple):
    """Spheres on piecewise-linear paths (world frame, SI units).

    Obstacle ``j`` owns waypoints ``wp_start[j] … wp_start[j+1]−1``. Before its first waypoint
    it rests there, after its last it moves on at ``velocity_after[j]``. A static obstacle is
    one waypoint with zero velocity; the moving obstacle of Eq. (22) one waypoint at t = 0 with
    a velocity. Built by :func:`cablerobot.obstacles.pack_obstacles`.
    """

    radius: np.ndarray  #: (m,) sphere radius r_o [m]
    wp_start: np.ndarray  #: (m + 1,) int64, first waypoint of each obstacle
    wp_times: np.ndarray  #: (K,) waypoint times [s], increasing per obstacle
    wp_points: np.ndarray  #: (K, 3) waypoint centres [m]
    velocity_after: np.ndarray  #: (m, 3) velocity after the last waypoint [m/s]


class Geometry(NamedTuple):
    """Obstacle–robot geometry at one sample (:func:`scene_geometry`)."""

    centers: np.ndarray  #: (m, 3) obstacle centres [m]
    velocities: np.ndarray  #: (m, 3) obstacle velocities [m/s]
    tips: np.ndarray  #: (n, 3) cable attachment points, world frame [m]
    tpar: np.ndarray  #: (m, n) projection parameter of each centre on each cable (Eq. (12))
    dist: np.ndarray  #: (m, n) distance from each centre to each cable segment [m]


@njit(cache=True)
def obstacle_center_into(obstacles, j, t, c, v):
    """Write the centre [m] and velocity [m/s] of obstacle ``j`` at ``t`` into ``c`` and ``v``."""
    c[0], c[1], c[2], v[0], v[1], v[2] = obstacle_motion(
        obstacles.wp_start, obstacles.wp_times, obstacles.wp_points, obstacles.velocity_after, j, t
    )


@njit(cache=True, inline="always")
def obstacle_motion(wp_start, wp_t, wp_p, v_after, j, t):
    """Centre and velocity of obstacle ``j`` at ``t`` as six floats ``(c₀, c₁, c₂, v₀, v₁, v₂)``
    from the waypoint arrays of :class:`Obstacles` (no array is made or passed whole: this
    runs for every obstacle at every sample)."""
    a, b = wp_start[j], wp_start[j + 1]
    if t <= wp_t[a]:
        moving = b - a == 1 and t == wp_t[a]
        return (wp_p[a, 0], wp_p[a, 1], wp_p[a, 2],
                v_after[j, 0] if moving else 0.0, v_after[j, 1] if moving else 0.0,
                v_after[j, 2] if moving else 0.0)  # fmt: skip
    for k in range(a, b - 1):
        if t <= wp_t[k + 1]:
            h = wp_t[k + 1] - wp_t[k]
            s = (t - wp_t[k]) / h
            d0 = wp_p[k + 1, 0] - wp_p[k, 0]
            d1 = wp_p[k + 1, 1] - wp_p[k, 1]
            d2 = wp_p[k + 1, 2] - wp_p[k, 2]
            return (wp_p[k, 0] + s * d0, wp_p[k, 1] + s * d1, wp_p[k, 2] + s * d2, d0 / h, d1 / h,
                    d2 / h)  # fmt: skip
    dt = t - wp_t[b - 1]
    e = b - 1
    return (wp_p[e, 0] + dt * v_after[j, 0], wp_p[e, 1] + dt * v_after[j, 1],
            wp_p[e, 2] + dt * v_after[j, 2], v_after[j, 0], v_after[j, 1],
            v_after[j, 2])  # fmt: skip


@njit(cache=True)
def obstacle_center(obstacles, j, t):
    """Centre [m] and velocity [m/s] of obstacle ``j`` at time ``t`` (world frame).

    Before its first waypoint the obstacle rests there (velocity zero, except a single-waypoint
    obstacle at exactly that time, which is already moving on); between waypoints it moves
    linearly; after the last it moves on at its final velocity (Eq. (22) for one waypoint).
    """
    c = np.empty(3)
    v = np.empty(3)
    obstacle_center_into(obstacles, j, t, c, v)
    return c, v


@njit(cache=True, _nrt=False)
def segment_distance(X1, X2, Xo):
    """Distance from ``Xo`` to the segment ``X1 → X2`` [m] (tuples or arrays)."""
    d = sub(X2, X1)
    o = sub(Xo, X1)
    dd = dot(d, d)
    t = 0.0 if dd == 0.0 else dot(o, d) / dd
    tc = min(max(t, 0.0), 1.0)
    return norm((o[0] - tc * d[0], o[1] - tc * d[1], o[2] - tc * d[2]))


@njit(cache=True, inline="always")
def segment_point(X1, X2, Xo):
    """Projection of ``Xo`` on the line ``X1 → X2`` (Eq. (12)) as ``t, Xm``, ``Xm`` a tuple.

    The form the compiled loop calls: it allocates nothing (see :func:`segment_projection`).
    """
    d = sub(X2, X1)
    dd = dot(d, d)
    t = 0.0 if dd == 0.0 else dot(sub(Xo, X1), d) / dd
    return t, (X1[0] + t * d[0], X1[1] + t * d[1], X1[2] + t * d[2])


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
    t, Xm = segment_point(X1, X2, Xo)
    return t, np.array(Xm), segment_distance(X1, X2, Xo)


@njit(cache=True)
def geometry_buffers(m, n):
    """An uninitialised :class:`Geometry` for ``m`` obstacles and ``n`` cables."""
    return Geometry(np.empty((m, 3)), np.empty((m, 3)), np.empty((n, 3)), np.empty((m, n)),
                    np.empty((m, n)))  # fmt: skip


@njit(cache=True)
def scene_geometry_into(X, t, anchors, attachments, obstacles, geometry):
    """:func:`scene_geometry` written into the buffers of a :class:`Geometry`."""
    scene_geometry_rotated_into(X, rotation_matrix(X[3:6]), t, anchors, attachments, obstacles,
                                geometry)  # fmt: skip


@njit(cache=True, inline="always")
def attachment_points_into(X, R, attachments, tips):
    """The attachment points ``x + R b_i`` of the pose ``X`` (rotation ``R``), world frame [m],
    into ``tips`` (n, 3)."""
    for i in range(attachments.shape[0]):
        for k in range(3):
            tips[i, k] = (
                X[k] + R[k, 0] * attachments[i, 0] + R[k, 1] * attachments[i, 1]
                + R[k, 2] * attachments[i, 2]
            )  # fmt: skip


@njit(cache=True, inline="always")
def scene_geometry_rotated_into(X, R, t, anchors, attachments, obstacles, geometry):
    """:func:`scene_geometry_into` with the pose's rotation matrix ``R`` already computed (the
    hot loop has it from the cable state)."""
    centers, velocities, tips = geometry.centers, geometry.velocities, geometry.tips
    tpar, dist = geometry.tpar, geometry.dist
    m = obstacles.radius.shape[0]
    n = anchors.shape[0]
    attachment_points_into(X, R, attachments, tips)
    for j in range(m):
        (centers[j, 0], centers[j, 1], centers[j, 2], velocities[j, 0], velocities[j, 1],
         velocities[j, 2]) = obstacle_motion(obstacles.wp_start, obstacles.wp_times,
                                             obstacles.wp_points, obstacles.velocity_after, j,
                                             t)  # fmt: skip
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

    Parameters
    ----------
    X : ndarray, shape (6,)
        Pose [m, rad].
    t : float
        Time [s].
    anchors, attachments : ndarray, shape (n, 3)
        World-frame anchors and body-frame attachments [m].
    obstacles : Obstacles

    Returns
    -------
    Geometry
    """
    geometry = geometry_buffers(obstacles.radius.shape[0], anchors.shape[0])
    scene_geometry_into(X, t, anchors, attachments, obstacles, geometry)
    return geometry


@njit(cache=True)
def clearances_into(X, geometry, radius, r_ee, ee, cab):
    """Signed clearances from a :class:`Geometry` written into ``ee`` (m,), ``cab`` (m, n)."""
    clearances_of(X, geometry.centers, geometry.dist, radius, r_ee, ee, cab)


@njit(cache=True, inline="always")
def clearances_of(X, centers, dist, radius, r_ee, ee, cab):
    """:func:`clearances_into` from the geometry's ``centers`` (m, 3) and ``dist`` (m, n)."""
    m, n = dist.shape
    for j in range(m):
        e0, e1, e2 = X[0] - centers[j, 0], X[1] - centers[j, 1], X[2] - centers[j, 2]
        ee[j] = np.sqrt(e0 * e0 + e1 * e1 + e2 * e2) - r_ee - radius[j]
        for i in range(n):
            cab[j, i] = dist[j, i] - radius[j]


@njit(cache=True)
def clearances_from(X, geometry, radius, r_ee):
    """Signed clearances from a :class:`Geometry` (see :func:`clearances`)."""
    m, n = geometry.dist.shape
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
    return clearances_from(X, geometry, obstacles.radius, r_ee)
