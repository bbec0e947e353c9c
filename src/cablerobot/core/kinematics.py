"""Cable kinematics: vectors, lengths, Jacobian ``S_J = ∂q/∂X`` and its rate.

Cable ``i`` runs from the fixed anchor ``a_i`` (world frame) to the attachment ``b_i``
(body frame): ``l_i = p + R b_i − a_i``, ``q_i = ‖l_i‖``, ``u_i = l_i / q_i``. The Jacobian is
taken with respect to the pose ``X = [x, y, z, ψ, θ, φ]`` (Euler angles, not angular velocity),
as in Eq. (1) of the paper.
"""

import numpy as np
from numba import njit

from .linalg import cross, matvec, rmatvec
from .rotation import euler_rate_matrix, euler_rate_matrix_dot, rotation_matrix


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
    o = X[3:6]
    od = Xd[3:6]
    R = rotation_matrix(o)
    P = euler_rate_matrix(o)
    Pd = euler_rate_matrix_dot(o, od)
    wb = matvec(P, od)
    wbd = matvec(Pd, od)  # body angular acceleration when Ẍ = 0
    ww = matvec(R, wb)
    wwd = matvec(R, wbd)
    n = anchors.shape[0]
    q = np.empty(n)
    S = np.empty((n, 6))
    bias = np.empty(n)
    rb = np.empty(3)
    ld = np.empty(3)
    ldd = np.empty(3)
    wrb = np.empty(3)
    for i in range(n):
        b = attachments[i]
        for k in range(3):
            rb[k] = R[k, 0] * b[0] + R[k, 1] * b[1] + R[k, 2] * b[2]
        l0 = X[0] + rb[0] - anchors[i, 0]
        l1 = X[1] + rb[1] - anchors[i, 1]
        l2 = X[2] + rb[2] - anchors[i, 2]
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
        # l̇ = ṗ + ω × Rb ; l̈ (Ẍ = 0) = ω̇ × Rb + ω × (ω × Rb)
        wrb[0] = ww[1] * rb[2] - ww[2] * rb[1]
        wrb[1] = ww[2] * rb[0] - ww[0] * rb[2]
        wrb[2] = ww[0] * rb[1] - ww[1] * rb[0]
        for k in range(3):
            ld[k] = Xd[k] + wrb[k]
        ldd[0] = wwd[1] * rb[2] - wwd[2] * rb[1] + ww[1] * wrb[2] - ww[2] * wrb[1]
        ldd[1] = wwd[2] * rb[0] - wwd[0] * rb[2] + ww[2] * wrb[0] - ww[0] * wrb[2]
        ldd[2] = wwd[0] * rb[1] - wwd[1] * rb[0] + ww[0] * wrb[1] - ww[1] * wrb[0]
        uld = u0 * ld[0] + u1 * ld[1] + u2 * ld[2]
        ld2 = ld[0] * ld[0] + ld[1] * ld[1] + ld[2] * ld[2]
        bias[i] = u0 * ldd[0] + u1 * ldd[1] + u2 * ldd[2] + (ld2 - uld * uld) / qi
    return q, S, bias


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
