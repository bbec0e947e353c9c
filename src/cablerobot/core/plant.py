"""The true plant: end-effector (Eq. (1)) driven through drums and motors (Eq. (2)).

Inputs are motor torques. With inextensible cables the drum angles follow the cable
lengths, ``β̈ = −(S_J Ẍ + Ṡ_J Ẋ)/r``, so eliminating the tension from Eq. (1) and Eq. (2)
gives one equation for ``Ẍ`` in which each drum adds a reflected inertia ``J/r²`` and a
reflected viscous damping ``C_v/r²`` along its cable::

    (D + S_Jᵀ J/r² S_J) Ẍ = −S_Jᵀ τ/r − C − ĝ − S_Jᵀ J/r² Ṡ_J Ẋ − S_Jᵀ C_v/r² S_J Ẋ

The cable tension that results is ``T = (τ − J β̈ − C_v β̇)/r``; a negative value means the
cable would have gone slack, which the rigid-cable model cannot represent, so callers report it.
"""

import numpy as np
from numba import njit

from .dynamics import coriolis, gravity_vector, mass_matrix
from .kinematics import cable_state
from .linalg import matvec, rmatvec, solve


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
    mass, inertia, gravity = model.mass, model.inertia, model.gravity
    r, J, Cv = model.drum_radius, model.drum_inertia, model.viscous
    n = S.shape[0]
    M = mass_matrix(X, mass, inertia)
    qd = matvec(S, Xd)
    jr2 = J / (r * r)
    rhs = -coriolis(X, Xd, inertia) - gravity_vector(mass, gravity)
    # the drum terms, each along its own cable
    f = np.empty(n)
    for i in range(n):
        f[i] = tau[i] / r[i] + jr2[i] * bias[i] + Cv[i] / (r[i] * r[i]) * qd[i]
    rhs -= rmatvec(S, f)
    for i in range(n):
        for a in range(6):
            sa = S[i, a] * jr2[i]
            for b in range(6):
                M[a, b] += sa * S[i, b]
    Xdd, ok = solve(M, rhs)
    qdd = matvec(S, Xdd) + bias
    T = np.empty(n)
    for i in range(n):
        # T = (τ − J β̈ − C_v β̇)/r with β = −q/r
        T[i] = (tau[i] + J[i] * qdd[i] / r[i] + Cv[i] * qd[i] / r[i]) / r[i]
    return Xdd, T, ok
