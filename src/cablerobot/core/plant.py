"""The true plant: end-effector (Eq. (1)) driven through drums and motors (Eq. (2)).

Inputs are motor torques. With inextensible cables the drum angles follow the cable
lengths, ``β̈ = −(S_J Ẍ + Ṡ_J Ẋ)/r``, so eliminating the tension from Eq. (1) and Eq. (2)
gives one equation for ``Ẍ`` in which each drum adds a reflected inertia ``J/r²`` and a
reflected viscous damping ``C_v/r²`` along its cable::

    (D + S_Jᵀ J/r² S_J) Ẍ = −S_Jᵀ τ/r − C − ĝ − S_Jᵀ J/r² Ṡ_J Ẋ − S_Jᵀ C_v/r² S_J Ẋ

The cable tension that results is ``T = (τ − J β̈ − C_v β̇)/r``; a negative value means the
cable would have gone slack, which the rigid-cable model cannot represent, so callers report it.
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from .dynamics import coriolis_into, dynamics_work, rotational_inertia_into
from .kinematics import cable_state
from .linalg import solve_into
from .rotation import euler_rate_matrix, euler_rate_matrix_dot


class PlantWork(NamedTuple):
    """Scratch of :func:`plant_acceleration_into`, reused at every evaluation."""

    M: np.ndarray  #: (6, 6) D plus the drums' reflected inertia
    lu: np.ndarray  #: (6, 6) elimination scratch
    rhs: np.ndarray  #: (6,) right-hand side
    qd: np.ndarray  #: (n,) cable-length rates [m/s]
    f: np.ndarray  #: (n,) the drum terms along each cable [N]


@njit(cache=True)
def plant_work(n):
    """An uninitialised :class:`PlantWork` for ``n`` cables."""
    return PlantWork(np.empty((6, 6)), np.empty((6, 6)), np.empty(6), np.empty(n), np.empty(n))


@njit(cache=True)
def plant_acceleration(X, Xd, tau, model):
    """Pose acceleration and cable tensions of the motor-driven plant.

    Parameters
    ----------
    X, Xd : ndarray, shape (6,)
        Pose and pose rate.
    tau : ndarray, shape (n,)
        Motor torques [N·m], positive reeling the cable in.
    model : Model
        See :mod:`cablerobot.core.dynamics`.

    Returns
    -------
    Xdd : ndarray, shape (6,)
        Pose acceleration.
    T : ndarray, shape (n,)
        Cable tensions [N] that the motion implies (negative: slack, unmodelled).
    ok : bool
        False when the reflected inertia matrix is singular or a cable has zero length.
    """
    _, S, bias = cable_state(X, Xd, model.anchors, model.attachments)
    return plant_acceleration_given(X, Xd, tau, model, S, bias)


@njit(cache=True)
def plant_acceleration_given(X, Xd, tau, model, S, bias):
    """:func:`plant_acceleration` with ``S_J`` and ``Ṡ_J Ẋ`` at ``(X, Ẋ)`` already computed."""
    n = S.shape[0]
    Xdd = np.empty(6)
    T = np.empty(n)
    o, od = X[3:6], Xd[3:6]
    P, Pd = euler_rate_matrix(o), euler_rate_matrix_dot(o, od)
    ok = plant_acceleration_into(Xd, tau, model, S, P, Pd, bias, Xdd, T, plant_work(n),
                                 dynamics_work())  # fmt: skip
    return Xdd, T, ok


@njit(cache=True, _nrt=False)
def plant_acceleration_into(Xd, tau, model, S, P, Pd, bias, Xdd, T, pw, dw):
    """:func:`plant_acceleration` into ``Xdd`` and ``T`` (allocates nothing); returns ``ok``.

    ``S``, ``P``, ``Ṗ`` and ``bias`` are the Jacobian, the Euler-rate map, its rate and
    ``Ṡ_J Ẋ`` at the state; ``pw`` is a :class:`PlantWork`, ``dw`` a
    :class:`~cablerobot.core.dynamics.DynamicsWork`.
    """
    mass, gravity = model.mass, model.gravity
    r, J, Cv = model.drum_radius, model.drum_inertia, model.viscous
    n = S.shape[0]
    M, rhs, qd, f = pw.M, pw.rhs, pw.qd, pw.f
    rotational_inertia_into(P, model.inertia, dw.IP, dw.rot)
    for a in range(6):
        for b in range(6):
            M[a, b] = 0.0
    for k in range(3):
        M[k, k] = mass
        for j in range(3):
            M[3 + k, 3 + j] = dw.rot[k, j]
    coriolis_into(Xd, model.inertia, P, Pd, dw.C)
    for i in range(n):
        s = 0.0
        for k in range(6):
            s += S[i, k] * Xd[k]
        qd[i] = s
    # the drum terms, each along its own cable
    for i in range(n):
        jr2 = J[i] / (r[i] * r[i])
        f[i] = tau[i] / r[i] + jr2 * bias[i] + Cv[i] / (r[i] * r[i]) * qd[i]
    for j in range(6):
        gh = -mass * gravity[j] if j < 3 else 0.0
        y = 0.0
        for i in range(n):
            y += S[i, j] * f[i]
        rhs[j] = -dw.C[j] - gh - y
    for i in range(n):
        jr2 = J[i] / (r[i] * r[i])
        for a in range(6):
            sa = S[i, a] * jr2
            for b in range(6):
                M[a, b] += sa * S[i, b]
    ok = solve_into(M, rhs, Xdd, pw.lu)
    for i in range(n):
        s = 0.0
        for k in range(6):
            s += S[i, k] * Xdd[k]
        qdd = s + bias[i]
        # T = (τ − J β̈ − C_v β̇)/r with β = −q/r
        T[i] = (tau[i] + J[i] * qdd / r[i] + Cv[i] * qd[i] / r[i]) / r[i]
    return ok
