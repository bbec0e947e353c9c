"""Rigid-body dynamics of the end-effector, Eq. (1): ``D Ẍ + C + ĝ = −S_Jᵀ T``.

The robot is passed as one :class:`~cablerobot.core.model.Model` (named fields: anchors,
attachments, mass, inertia, gravity, drum parameters; SI units). ``mass`` already includes any
payload (a point mass at the end-effector's centre, so the inertia about the centre is
unchanged). ``inertia`` is the body-frame inertia about the centre.
"""

import numpy as np
from numba import njit

from .kinematics import cable_state
from .linalg import cross, matvec, rmatvec, solve
from .rotation import euler_rate_matrix, euler_rate_matrix_dot


@njit(cache=True)
def rotational_inertia(X, inertia):
    """Rotational block ``Pᵀ I P`` of ``D`` (Eq. (1)), shape (3, 3) [kg·m²]."""
    P = euler_rate_matrix(X[3:6])
    IP = np.zeros((3, 3))
    for i in range(3):
        for j in range(3):
            s = 0.0
            for k in range(3):
                s += inertia[i, k] * P[k, j]
            IP[i, j] = s
    M = np.zeros((3, 3))
    for i in range(3):
        for j in range(3):
            s = 0.0
            for k in range(3):
                s += P[k, i] * IP[k, j]
            M[i, j] = s
    return M


@njit(cache=True)
def mass_matrix(X, mass, inertia):
    """Inertia matrix ``D = blockdiag(m I₃, Pᵀ I P)`` of Eq. (1), shape (6, 6)."""
    D = np.zeros((6, 6))
    for k in range(3):
        D[k, k] = mass
    D[3:6, 3:6] = rotational_inertia(X, inertia)
    return D


@njit(cache=True)
def coriolis(X, Xd, inertia):
    """Velocity-product vector ``C = [0₃; Pᵀ(I Ṗ ȯ + (P ȯ) × I (P ȯ))]`` of Eq. (1).

    This is Euler's equation ``I ω̇ + ω × I ω`` with ``ω̇ = P ö + Ṗ ȯ``, mapped to the Euler
    rates by ``Pᵀ`` (the OCR of the paper lost a ``P`` in the last factor; see
    docs/paper-reading.md).

    Returns
    -------
    ndarray, shape (6,)
        [N, N·m].
    """
    o = X[3:6]
    od = Xd[3:6]
    P = euler_rate_matrix(o)
    Pd = euler_rate_matrix_dot(o, od)
    w = matvec(P, od)
    gyro = matvec(inertia, matvec(Pd, od)) + cross(w, matvec(inertia, w))
    C = np.zeros(6)
    C[3:6] = rmatvec(P, gyro)
    return C


@njit(cache=True)
def gravity_vector(mass, gravity):
    """Generalised gravity term ``ĝ = [−m g; 0₃]`` of Eq. (1), shape (6,) [N].

    With the paper's z-down frame ``g = [0, 0, 9.81]`` this is ``[0, 0, −m g, 0, 0, 0]``.
    """
    gh = np.zeros(6)
    for k in range(3):
        gh[k] = -mass * gravity[k]
    return gh


@njit(cache=True, inline="always")
def solve_mass_matrix(X, mass, inertia, rhs):
    """Solve ``D Ẍ = rhs`` using the block structure of ``D``; returns ``Ẍ, ok``."""
    out = np.empty(6)
    for k in range(3):
        out[k] = rhs[k] / mass
    rot, ok = solve(rotational_inertia(X, inertia), rhs[3:6].copy())
    out[3:6] = rot
    return out, ok


@njit(cache=True)
def forward_dynamics(X, Xd, T, model):
    """Pose acceleration from cable tensions, Eq. (1) solved for ``Ẍ``.

    Parameters
    ----------
    X, Xd : ndarray, shape (6,)
        Pose and pose rate.
    T : ndarray, shape (n,)
        Cable tensions [N], positive when pulling.
    model : Model
        See the module docstring.

    Returns
    -------
    Xdd : ndarray, shape (6,)
        ``Ẍ = D⁻¹(−S_Jᵀ T − C − ĝ)``.
    ok : bool
        False if ``D`` is singular (Euler-angle singularity θ = ±π/2) or a cable has zero length.
    """
    _, S, _ = cable_state(X, Xd, model.anchors, model.attachments)
    return forward_dynamics_given(X, Xd, T, model, S)


@njit(cache=True, inline="always")
def forward_dynamics_given(X, Xd, T, model, S):
    """:func:`forward_dynamics` with the Jacobian ``S`` at ``X`` already computed."""
    mass, inertia, gravity = model.mass, model.inertia, model.gravity
    rhs = -rmatvec(S, T) - coriolis(X, Xd, inertia) - gravity_vector(mass, gravity)
    return solve_mass_matrix(X, mass, inertia, rhs)


@njit(cache=True, inline="always")
def generalized_force(X, Xd, Xdd, model):
    """Generalised force the cables must supply, ``w = D Ẍ + C + ĝ``, so that ``S_Jᵀ T = −w``."""
    mass, inertia, gravity = model.mass, model.inertia, model.gravity
    w = coriolis(X, Xd, inertia) + gravity_vector(mass, gravity)
    for k in range(3):
        w[k] += mass * Xdd[k]
    w[3:6] += matvec(rotational_inertia(X, inertia), Xdd[3:6])
    return w


@njit(cache=True)
def inverse_dynamics_square(X, Xd, Xdd, model):
    """Cable tensions for a wanted acceleration, square case (n = 6), Eq. (2).

    Returns
    -------
    T : ndarray, shape (6,)
        ``T = −S_J⁻ᵀ (D Ẍ + C + ĝ)`` [N]; negative entries mean the motion needs a cable to push.
    ok : bool
        False if ``S_J`` is singular at ``X``.
    """
    _, S, _ = cable_state(X, Xd, model.anchors, model.attachments)
    w = generalized_force(X, Xd, Xdd, model)
    return solve(S.T.copy(), -w)
