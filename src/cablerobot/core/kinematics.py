"""Cable kinematics: vectors, lengths, Jacobian ``S_J = ∂q/∂X`` and its rate.

Cable ``i`` runs from the fixed anchor ``a_i`` (world frame) to the attachment ``b_i``
(body frame): ``l_i = p + R b_i − a_i``, ``q_i = ‖l_i‖``, ``u_i = l_i / q_i``. The Jacobian is
taken with respect to the pose ``X = [x, y, z, ψ, θ, φ]`` (Euler angles, not angular velocity),
as in Eq. (1) of the paper.
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from .linalg import cross, matvec, mv3, rmatvec
from .rotation import euler_rate_matrix, euler_rate_matrix_dot, pose_maps_into, rotation_matrix


@njit(cache=True)
def cable_vectors(X, anchors, attachments):
    """World-frame cable vectors ``l_i = p + R b_i − a_i`` from anchor to attachment.

    Parameters
    ----------
    X : ndarray, shape (6,)
        Pose ``[x, y, z, ψ, θ, φ]`` [m, rad].
    anchors : ndarray, shape (n, 3)
        Fixed anchors ``a_i``, world frame [m].
    attachments : ndarray, shape (n, 3)
        Attachments ``b_i``, body frame [m].

    Returns
    -------
    ndarray, shape (n, 3)
        Cable vectors [m], world frame.
    """
    R = rotation_matrix(X[3:6])
    n = anchors.shape[0]
    L = np.empty((n, 3))
    for i in range(n):
        for k in range(3):
            L[i, k] = (
                X[k]
                + R[k, 0] * attachments[i, 0]
                + R[k, 1] * attachments[i, 1]
                + R[k, 2] * attachments[i, 2]
                - anchors[i, k]
            )
    return L


@njit(cache=True)
def cable_lengths(X, anchors, attachments):
    """Cable lengths ``q(X)`` [m], shape (n,)."""
    L = cable_vectors(X, anchors, attachments)
    n = L.shape[0]
    q = np.empty(n)
    for i in range(n):
        q[i] = np.sqrt(L[i, 0] ** 2 + L[i, 1] ** 2 + L[i, 2] ** 2)
    return q


class CableState(NamedTuple):
    """Lengths, Jacobian and the pose's rotation maps at one ``(X, Ẋ)`` (:func:`cable_state_into`).

    The hot loop keeps one per evaluation point and rewrites it; the dynamics and the
    controller read ``R``, ``P`` and ``Ṗ`` from it instead of recomputing them.
    """

    q: np.ndarray  #: (n,) cable lengths [m]
    S: np.ndarray  #: (n, 6) Jacobian S_J = ∂q/∂X
    bias: np.ndarray  #: (n,) Ṡ_J Ẋ [m/s²]
    R: np.ndarray  #: (3, 3) rotation body → world
    P: np.ndarray  #: (3, 3) Euler-rate map, ω_b = P ȯ
    Pd: np.ndarray  #: (3, 3) its time derivative Ṗ [1/s]


@njit(cache=True)
def cable_state_buffers(n):
    """An uninitialised :class:`CableState` for ``n`` cables."""
    return CableState(np.empty(n), np.empty((n, 6)), np.empty(n), np.empty((3, 3)),
                      np.empty((3, 3)), np.empty((3, 3)))  # fmt: skip


@njit(cache=True)
def cable_state(X, Xd, anchors, attachments):
    """Lengths, Jacobian and velocity-product term of all cables in one pass.

    Parameters
    ----------
    X, Xd : ndarray, shape (6,)
        Pose [m, rad] and pose rate [m/s, rad/s].
    anchors, attachments : ndarray, shape (n, 3)
        World anchors and body attachments [m].

    Returns
    -------
    q : ndarray, shape (n,)
        Cable lengths [m].
    S : ndarray, shape (n, 6)
        Jacobian ``S_J = ∂q/∂X``; row ``i`` is ``[u_iᵀ, (b_i × Rᵀu_i)ᵀ P]``.
    bias : ndarray, shape (n,)
        ``Ṡ_J Ẋ`` [m/s²]: the cable acceleration at ``Ẍ = 0``, so that
        ``q̈ = S_J Ẍ + Ṡ_J Ẋ``.

    Notes
    -----
    A virtual rotation ``δθ_b = P δo`` moves the attachment by ``R (δθ_b × b_i)``, so
    ``δq_i = u_i · R(δθ_b × b_i) = (b_i × Rᵀu_i) · P δo``. A zero-length cable has no
    direction; its row is left as NaN so that callers detect it.
    """
    cs = cable_state_buffers(anchors.shape[0])
    cable_state_into(X, Xd, anchors, attachments, cs, True)
    return cs.q, cs.S, cs.bias


@njit(cache=True, inline="always")
def cable_state_into(X, Xd, anchors, attachments, cs, with_bias):
    """:func:`cable_state` written into the :class:`CableState` ``cs`` (allocates nothing).

    With ``with_bias`` False, ``cs.bias`` is left as it was: the tension plant's RK4 stages
    need the Jacobian only, and the bias is a quarter of the work.
    """
    o = X[3:6]
    od = Xd[3:6]
    R, P, Pd = cs.R, cs.P, cs.Pd
    pose_maps_into(o, od, R, P, Pd)
    q, S, bias = cs.q, cs.S, cs.bias
    # body angular velocity ω_b = P ȯ, its rate at Ẍ = 0, and both in the world frame
    wb0, wb1, wb2 = mv3(P, od[0], od[1], od[2])
    wbd0, wbd1, wbd2 = mv3(Pd, od[0], od[1], od[2])
    ww0, ww1, ww2 = mv3(R, wb0, wb1, wb2)
    wwd0, wwd1, wwd2 = mv3(R, wbd0, wbd1, wbd2)
    n = anchors.shape[0]
    for i in range(n):
        b = attachments[i]
        rb0, rb1, rb2 = mv3(R, b[0], b[1], b[2])
        l0 = X[0] + rb0 - anchors[i, 0]
        l1 = X[1] + rb1 - anchors[i, 1]
        l2 = X[2] + rb2 - anchors[i, 2]
        qi = np.sqrt(l0 * l0 + l1 * l1 + l2 * l2)
        q[i] = qi
        if qi == 0.0:
            for k in range(6):
                S[i, k] = np.nan
            bias[i] = np.nan
            continue
        u0, u1, u2 = l0 / qi, l1 / qi, l2 / qi
        # body-frame unit vector Rᵀu
        ub0 = R[0, 0] * u0 + R[1, 0] * u1 + R[2, 0] * u2
        ub1 = R[0, 1] * u0 + R[1, 1] * u1 + R[2, 1] * u2
        ub2 = R[0, 2] * u0 + R[1, 2] * u1 + R[2, 2] * u2
        c0 = b[1] * ub2 - b[2] * ub1
        c1 = b[2] * ub0 - b[0] * ub2
        c2 = b[0] * ub1 - b[1] * ub0
        S[i, 0] = u0
        S[i, 1] = u1
        S[i, 2] = u2
        for k in range(3):
            S[i, 3 + k] = c0 * P[0, k] + c1 * P[1, k] + c2 * P[2, k]
        if not with_bias:
            continue
        # l̇ = ṗ + ω × Rb ; l̈ (Ẍ = 0) = ω̇ × Rb + ω × (ω × Rb)
        wrb0 = ww1 * rb2 - ww2 * rb1
        wrb1 = ww2 * rb0 - ww0 * rb2
        wrb2 = ww0 * rb1 - ww1 * rb0
        ld0 = Xd[0] + wrb0
        ld1 = Xd[1] + wrb1
        ld2 = Xd[2] + wrb2
        ldd0 = wwd1 * rb2 - wwd2 * rb1 + ww1 * wrb2 - ww2 * wrb1
        ldd1 = wwd2 * rb0 - wwd0 * rb2 + ww2 * wrb0 - ww0 * wrb2
        ldd2 = wwd0 * rb1 - wwd1 * rb0 + ww0 * wrb1 - ww1 * wrb0
        uld = u0 * ld0 + u1 * ld1 + u2 * ld2
        ld_sq = ld0 * ld0 + ld1 * ld1 + ld2 * ld2
        bias[i] = u0 * ldd0 + u1 * ldd1 + u2 * ldd2 + (ld_sq - uld * uld) / qi


@njit(cache=True, _nrt=False)
def cable_state_call(X, Xd, anchors, attachments, cs, with_bias):
    """:func:`cable_state_into` compiled as a call, not inlined: for call sites off the
    per-step path, whose compile it keeps small (see
    :func:`cablerobot.core.control.feedback_linearization_call`)."""
    cable_state_into(X, Xd, anchors, attachments, cs, with_bias)


@njit(cache=True)
def jacobian(X, anchors, attachments):
    """Jacobian ``S_J = ∂q/∂X`` (Eq. (1)), shape (n, 6).

    Examples
    --------
    >>> import numpy as np
    >>> a = np.array([[0.0, 0.0, 0.0]]); b = np.array([[0.0, 0.0, 0.0]])
    >>> jacobian(np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0]), a, b)[0, :3].tolist()
    [0.0, 0.0, 1.0]
    """
    _, S, _ = cable_state(X, np.zeros(6), anchors, attachments)
    return S


@njit(cache=True)
def jacobian_dot(X, Xd, anchors, attachments):
    """Time derivative ``Ṡ_J`` of the Jacobian along the motion, shape (n, 6).

    Parameters
    ----------
    X, Xd : ndarray, shape (6,)
        Pose and pose rate.
    anchors, attachments : ndarray, shape (n, 3)
        World anchors and body attachments [m].

    Returns
    -------
    ndarray, shape (n, 6)
        ``dS_J/dt`` [1/s for the translational columns, m/s per rad for the angular ones].
    """
    o = X[3:6]
    od = Xd[3:6]
    R = rotation_matrix(o)
    P = euler_rate_matrix(o)
    Pd = euler_rate_matrix_dot(o, od)
    wb = matvec(P, od)
    ww = matvec(R, wb)
    n = anchors.shape[0]
    Sd = np.empty((n, 6))
    for i in range(n):
        b = attachments[i]
        rb = matvec(R, b)
        li = X[0:3] + rb - anchors[i]
        qi = np.sqrt(np.sum(li * li))
        u = li / qi
        ld = Xd[0:3] + cross(ww, rb)
        ud = (ld - u * np.dot(u, ld)) / qi
        ub = rmatvec(R, u)
        # d(Rᵀu)/dt = Rᵀu̇ − ω_b × Rᵀu
        ubd = rmatvec(R, ud) - cross(wb, ub)
        c = cross(b, ub)
        cd = cross(b, ubd)
        Sd[i, 0:3] = ud
        Sd[i, 3:6] = rmatvec(P, cd) + rmatvec(Pd, c)
    return Sd
