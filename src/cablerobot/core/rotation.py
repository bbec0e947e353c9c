"""Rotation matrix and Euler-rate map for the pose convention of the paper.

Pose ``X = [x, y, z, ψ, θ, φ]`` with ``R = Rz(φ) · Ry(θ) · Rx(ψ)`` (ψ roll about x,
θ pitch about y, φ yaw about z). The body-frame angular velocity is ``ω_b = P(ψ, θ) · ȯ``
with ``ȯ = [ψ̇, θ̇, φ̇]``; ``P`` is the matrix printed under Eq. (1) of the paper.
"""

import numpy as np
from numba import njit


@njit(cache=True)
def rotation_matrix(o):
    """Rotation body → world, ``R = Rz(φ) Ry(θ) Rx(ψ)``.

    Parameters
    ----------
    o : ndarray, shape (3,)
        Euler angles ``[ψ, θ, φ]`` [rad].

    Returns
    -------
    ndarray, shape (3, 3)
        Rotation matrix taking body-frame vectors to the world frame.

    Examples
    --------
    >>> import numpy as np
    >>> R = rotation_matrix(np.array([0.0, 0.0, np.pi / 2]))
    >>> np.round(R @ np.array([1.0, 0.0, 0.0]), 12).tolist()
    [0.0, 1.0, 0.0]
    """
    R = np.empty((3, 3))
    rotation_matrix_into(o, R)
    return R


@njit(cache=True, inline="always")
def rotation_matrix_into(o, R):
    """:func:`rotation_matrix` written into ``R``, shape (3, 3) (allocates nothing)."""
    _rotation_entries(np.cos(o[0]), np.sin(o[0]), np.cos(o[1]), np.sin(o[1]), np.cos(o[2]),
                      np.sin(o[2]), R)  # fmt: skip


@njit(cache=True, inline="always")
def _rotation_entries(cps, sps, cth, sth, cph, sph, R):
    """``R`` from the cosines and sines of ψ, θ, φ."""
    R[0, 0] = cph * cth
    R[0, 1] = cph * sth * sps - sph * cps
    R[0, 2] = cph * sth * cps + sph * sps
    R[1, 0] = sph * cth
    R[1, 1] = sph * sth * sps + cph * cps
    R[1, 2] = sph * sth * cps - cph * sps
    R[2, 0] = -sth
    R[2, 1] = cth * sps
    R[2, 2] = cth * cps


@njit(cache=True)
def euler_rate_matrix(o):
    """Map ``P`` from Euler rates to body angular velocity, ``ω_b = P ȯ`` (Eq. (1)).

    Parameters
    ----------
    o : ndarray, shape (3,)
        Euler angles ``[ψ, θ, φ]`` [rad]; only ψ and θ enter.

    Returns
    -------
    ndarray, shape (3, 3)
        ``P = [[1, 0, -sθ], [0, cψ, sψ cθ], [0, -sψ, cψ cθ]]``; singular at θ = ±π/2.
    """
    P = np.empty((3, 3))
    euler_rate_matrix_into(o, P)
    return P


@njit(cache=True, inline="always")
def euler_rate_matrix_into(o, P):
    """:func:`euler_rate_matrix` written into ``P``, shape (3, 3) (allocates nothing)."""
    _rate_entries(np.cos(o[0]), np.sin(o[0]), np.cos(o[1]), np.sin(o[1]), P)


@njit(cache=True, inline="always")
def _rate_entries(cps, sps, cth, sth, P):
    """``P`` from the cosines and sines of ψ and θ."""
    P[0, 0] = 1.0
    P[0, 1] = 0.0
    P[0, 2] = -sth
    P[1, 0] = 0.0
    P[1, 1] = cps
    P[1, 2] = sps * cth
    P[2, 0] = 0.0
    P[2, 1] = -sps
    P[2, 2] = cps * cth


@njit(cache=True)
def euler_rate_matrix_dot(o, od):
    """Time derivative ``Ṗ`` of :func:`euler_rate_matrix`.

    Parameters
    ----------
    o : ndarray, shape (3,)
        Euler angles ``[ψ, θ, φ]`` [rad].
    od : ndarray, shape (3,)
        Euler rates ``[ψ̇, θ̇, φ̇]`` [rad/s].

    Returns
    -------
    ndarray, shape (3, 3)
        ``dP/dt`` [1/s].
    """
    Pd = np.empty((3, 3))
    euler_rate_matrix_dot_into(o, od, Pd)
    return Pd


@njit(cache=True, inline="always")
def euler_rate_matrix_dot_into(o, od, Pd):
    """:func:`euler_rate_matrix_dot` written into ``Pd``, shape (3, 3) (allocates nothing)."""
    _rate_dot_entries(np.cos(o[0]), np.sin(o[0]), np.cos(o[1]), np.sin(o[1]), od[0], od[1], Pd)


@njit(cache=True, inline="always")
def _rate_dot_entries(cps, sps, cth, sth, dps, dth, Pd):
    """``Ṗ`` from the cosines and sines of ψ and θ and the rates ψ̇, θ̇."""
    Pd[0, 0] = 0.0
    Pd[0, 1] = 0.0
    Pd[0, 2] = -cth * dth
    Pd[1, 0] = 0.0
    Pd[1, 1] = -sps * dps
    Pd[1, 2] = cps * cth * dps - sps * sth * dth
    Pd[2, 0] = 0.0
    Pd[2, 1] = -cps * dps
    Pd[2, 2] = -sps * cth * dps - cps * sth * dth


@njit(cache=True, inline="always")
def pose_maps_into(o, od, R, P, Pd):
    """``R``, ``P`` and ``Ṗ`` at the angles ``o`` and rates ``od`` at once (each sine and cosine
    computed once; the entries are those of :func:`rotation_matrix_into`,
    :func:`euler_rate_matrix_into` and :func:`euler_rate_matrix_dot_into`, bit for bit)."""
    cps, sps = np.cos(o[0]), np.sin(o[0])
    cth, sth = np.cos(o[1]), np.sin(o[1])
    _rotation_entries(cps, sps, cth, sth, np.cos(o[2]), np.sin(o[2]), R)
    _rate_entries(cps, sps, cth, sth, P)
    _rate_dot_entries(cps, sps, cth, sth, od[0], od[1], Pd)


@njit(cache=True)
def euler_from_matrix(R):
    """Euler angles ``[ψ, θ, φ]`` of a rotation matrix, ``R = Rz(φ) Ry(θ) Rx(ψ)``.

    Each angle lies in (−π, π], θ in [−π/2, π/2]; at θ = ±π/2 (the Euler-rate singularity)
    ψ is set to 0 and φ takes the whole rotation about z.

    Examples
    --------
    >>> import numpy as np
    >>> o = np.array([0.1, -0.2, 0.3])
    >>> np.round(euler_from_matrix(rotation_matrix(o)), 12).tolist()
    [0.1, -0.2, 0.3]
    """
    s = -R[2, 0]
    s = min(1.0, max(-1.0, s))
    theta = np.arcsin(s)
    if abs(s) < 1.0 - 1e-12:
        psi = np.arctan2(R[2, 1], R[2, 2])
        phi = np.arctan2(R[1, 0], R[0, 0])
    else:
        psi = 0.0
        phi = np.arctan2(-R[0, 1], R[1, 1])
    return np.array([psi, theta, phi])
