"""Rigid-body dynamics of the end-effector, Eq. (1): ``D Ẍ + C + ĝ = −S_Jᵀ T``.

The robot is passed as one :class:`~cablerobot.core.model.Model` (named fields: anchors,
attachments, mass, inertia, gravity, drum parameters; SI units). ``mass`` already includes any
payload (a point mass at the end-effector's centre, so the inertia about the centre is
unchanged). ``inertia`` is the body-frame inertia about the centre.
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from .kinematics import cable_state
from .linalg import mv3, solve, solve_into
from .rotation import euler_rate_matrix, euler_rate_matrix_dot


class DynamicsWork(NamedTuple):
    """Scratch of the allocation-free dynamics (:func:`forward_dynamics_into` and friends)."""

    IP: np.ndarray  #: (3, 3) I P
    rot: np.ndarray  #: (3, 3) the rotational block Pᵀ I P of D [kg·m²]
    lu: np.ndarray  #: (3, 3) elimination scratch of the rotational solve
    rhs3: np.ndarray  #: (3,) right-hand side of the rotational solve
    x3: np.ndarray  #: (3,) its solution
    C: np.ndarray  #: (6,) velocity-product vector C of Eq. (1)


@njit(cache=True)
def dynamics_work():
    """An uninitialised :class:`DynamicsWork`."""
    return DynamicsWork(np.empty((3, 3)), np.empty((3, 3)), np.empty((3, 3)), np.empty(3),
                        np.empty(3), np.empty(6))  # fmt: skip


@njit(cache=True)
def rotational_inertia(X, inertia):
    """Rotational block ``Pᵀ I P`` of ``D`` (Eq. (1)), shape (3, 3) [kg·m²]."""
    M = np.empty((3, 3))
    rotational_inertia_into(euler_rate_matrix(X[3:6]), inertia, np.empty((3, 3)), M)
    return M


@njit(cache=True, inline="always")
def rotational_inertia_into(P, inertia, IP, M):
    """``M = Pᵀ I P`` (Eq. (1)) for the Euler-rate map ``P``, with ``IP`` as scratch."""
    for i in range(3):
        for j in range(3):
            s = 0.0
            for k in range(3):
                s += inertia[i, k] * P[k, j]
            IP[i, j] = s
    for i in range(3):
        for j in range(3):
            s = 0.0
            for k in range(3):
                s += P[k, i] * IP[k, j]
            M[i, j] = s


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
    C = np.empty(6)
    coriolis_into(Xd, inertia, euler_rate_matrix(X[3:6]), euler_rate_matrix_dot(X[3:6], Xd[3:6]), C)
    return C


@njit(cache=True, inline="always")
def coriolis_into(Xd, inertia, P, Pd, C):
    """:func:`coriolis` written into ``C``, shape (6,), from ``P`` and ``Ṗ`` at the pose."""
    o0, o1, o2 = Xd[3], Xd[4], Xd[5]
    w0, w1, w2 = mv3(P, o0, o1, o2)
    a0, a1, a2 = mv3(Pd, o0, o1, o2)
    Iw0, Iw1, Iw2 = mv3(inertia, w0, w1, w2)
    Ia0, Ia1, Ia2 = mv3(inertia, a0, a1, a2)
    g0 = Ia0 + (w1 * Iw2 - w2 * Iw1)
    g1 = Ia1 + (w2 * Iw0 - w0 * Iw2)
    g2 = Ia2 + (w0 * Iw1 - w1 * Iw0)
    for k in range(3):
        C[k] = 0.0
        C[3 + k] = P[0, k] * g0 + P[1, k] * g1 + P[2, k] * g2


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
    ok = solve_mass_matrix_into(euler_rate_matrix(X[3:6]), mass, inertia, rhs, out, dynamics_work())
    return out, ok


@njit(cache=True, inline="always")
def solve_mass_matrix_into(P, mass, inertia, rhs, out, dw):
    """:func:`solve_mass_matrix` into ``out`` with the scratch ``dw`` (:class:`DynamicsWork`);
    ``P`` is the Euler-rate map at the pose. Returns ``ok``."""
    for k in range(3):
        out[k] = rhs[k] / mass
    rotational_inertia_into(P, inertia, dw.IP, dw.rot)
    for k in range(3):
        dw.rhs3[k] = rhs[3 + k]
    ok = solve_into(dw.rot, dw.rhs3, dw.x3, dw.lu)
    for k in range(3):
        out[3 + k] = dw.x3[k]
    return ok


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
    out = np.empty(6)
    o, od = X[3:6], Xd[3:6]
    ok = forward_dynamics_into(Xd, T, model, S, euler_rate_matrix(o),
                               euler_rate_matrix_dot(o, od), out, dynamics_work())  # fmt: skip
    return out, ok


@njit(cache=True, inline="always")
def forward_dynamics_into(Xd, T, model, S, P, Pd, out, dw):
    """:func:`forward_dynamics` into ``out`` (allocates nothing).

    ``S``, ``P`` and ``Ṗ`` are the Jacobian and the Euler-rate map and its rate at the pose
    (:class:`cablerobot.core.kinematics.CableState` holds all three); ``dw`` is a
    :class:`DynamicsWork`. Returns ``ok``.
    """
    mass, gravity = model.mass, model.gravity
    C = dw.C
    coriolis_into(Xd, model.inertia, P, Pd, C)
    n = S.shape[0]
    rhs = out  # the right-hand side −S_Jᵀ T − C − ĝ, solved in place
    for j in range(6):
        y = 0.0
        for i in range(n):
            y += S[i, j] * T[i]
        gh = -mass * gravity[j] if j < 3 else 0.0
        rhs[j] = -y - C[j] - gh
    return solve_mass_matrix_into(P, mass, model.inertia, rhs, out, dw)


@njit(cache=True, inline="always")
def generalized_force(X, Xd, Xdd, model):
    """Generalised force the cables must supply, ``w = D Ẍ + C + ĝ``, so that ``S_Jᵀ T = −w``."""
    w = np.empty(6)
    o, od = X[3:6], Xd[3:6]
    generalized_force_into(Xd, Xdd, model, euler_rate_matrix(o), euler_rate_matrix_dot(o, od), w,
                           dynamics_work())  # fmt: skip
    return w


@njit(cache=True, inline="always")
def generalized_force_into(Xd, Xdd, model, P, Pd, w, dw):
    """:func:`generalized_force` into ``w`` from ``P`` and ``Ṗ`` at the pose (allocates nothing)."""
    mass, gravity = model.mass, model.gravity
    coriolis_into(Xd, model.inertia, P, Pd, w)
    for k in range(3):
        w[k] += -mass * gravity[k]
        w[k] += mass * Xdd[k]
    rotational_inertia_into(P, model.inertia, dw.IP, dw.rot)
    for j in range(3):
        w[3 + j] += dw.rot[j, 0] * Xdd[3] + dw.rot[j, 1] * Xdd[4] + dw.rot[j, 2] * Xdd[5]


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
