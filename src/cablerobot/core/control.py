"""Optimal feedback-linearization regulation, Eq. (3)–(6).

The feedback-linearization law turns a wanted pose acceleration ``v`` into cable tensions
and motor torques using the controller's own model ``m̂`` (a
:class:`~cablerobot.core.model.Model`), so that with a perfect model the closed loop is ``Ẍ = v``.
The regulator gives ``v = Ẍ_d + u*`` with ``Ẍ_d = 0`` and ``u* = −K e_r`` (Eq. (5)).
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from .dynamics import DynamicsWork, dynamics_work, generalized_force_into
from .kinematics import cable_state
from .linalg import lu_factor_into, lu_solve_into
from .motors import drum_motion_into, motor_torques_into
from .rotation import euler_rate_matrix, euler_rate_matrix_dot
from .tension_distribution import METHOD_EXACT, distribute_into


class ControlWork(NamedTuple):
    """Scratch of :func:`feedback_linearization_into`, reused at every control step."""

    w: np.ndarray  #: (6,) generalised force D̂ v + Ĉ + ĝ̂ [N, N·m]
    wrench: np.ndarray  #: (6,) −w, the wrench the cables must produce
    A: np.ndarray  #: (6, n) S_Jᵀ
    lu: np.ndarray  #: (6, 6) LU factors of S_Jᵀ, exact distribution (``lu_factor_into``)
    piv: np.ndarray  #: (6,) int, their row exchanges
    betad: np.ndarray  #: (n,) drum speeds [rad/s]
    betadd: np.ndarray  #: (n,) drum accelerations the command asks for [rad/s²]
    dynamics: DynamicsWork  #: scratch of the model's dynamics


@njit(cache=True)
def control_work(n):
    """An uninitialised :class:`ControlWork` for ``n`` cables."""
    return ControlWork(np.empty(6), np.empty(6), np.empty((6, n)), np.empty((6, 6)),
                       np.zeros(6, np.int64), np.empty(n), np.empty(n),
                       dynamics_work())  # fmt: skip


@njit(cache=True)
def regulator_input(X, Xd, X_goal, K):
    """Optimal input of the linearised error system, ``u* = −K e_r`` (Eq. (5)).

    Parameters
    ----------
    X, Xd : ndarray, shape (6,)
        Pose and pose rate.
    X_goal : ndarray, shape (6,)
        Set point (desired velocity zero).
    K : ndarray, shape (6, 12)
        Gain ``R⁻¹ Bᵀ S`` from the Riccati equation, or ``[K_p, K_d]`` of a PD law.

    Returns
    -------
    ndarray, shape (6,)
        ``u* = −K [X − X_goal; Ẋ]`` [m/s², rad/s²].
    """
    u = np.zeros(6)
    add_regulator_input(X, Xd, X_goal, X_goal, K, 1.0, u)
    return u


@njit(cache=True, _nrt=False)
def add_regulator_input(X, Xd, p_goal, X_goal, K, scale, out):
    """``out += scale · u*`` for the set point with translation ``p_goal``, orientation ``X_goal``.

    Eq. (5) for a temporary set point (Eq. (10)) without building it: the avoidance law adds
    several of these per control step and allocates nothing.

    Parameters
    ----------
    X, Xd : ndarray, shape (6,)
    p_goal : tuple or ndarray, shape (3,)
        Set-point translation [m].
    X_goal : ndarray, shape (6,)
        Its orientation ``X_goal[3:6]`` is used [rad].
    K : ndarray, shape (6, 12)
    scale : float
    out : ndarray, shape (6,)
        Accumulated into.
    """
    for r in range(6):
        acc = 0.0
        for k in range(3):
            acc += K[r, k] * (X[k] - p_goal[k])
        for k in range(3, 6):
            acc += K[r, k] * (X[k] - X_goal[k])
        for k in range(6):
            acc += K[r, 6 + k] * Xd[k]
        out[r] -= scale * acc


@njit(cache=True)
def feedback_linearization(X, Xd, v, model_hat, dist):
    """Cable tensions and motor torques that realise ``Ẍ = v`` in the model, Eq. (6).

    Parameters
    ----------
    X, Xd : ndarray, shape (6,)
        Measured pose and pose rate.
    v : ndarray, shape (6,)
        Wanted pose acceleration ``Ẍ_d + u*``.
    model_hat : Model
        The controller's model (its mass may differ from the plant's).
    dist : Distribution
        How the wrench is shared among the cables
        (:mod:`cablerobot.core.tension_distribution`): ``METHOD_EXACT`` is the paper's
        ``T = −S_J⁻ᵀ(…)`` (n = 6); the other methods keep the model's tension limits.

    Returns
    -------
    T : ndarray, shape (n,)
        Commanded tensions with ``S_Jᵀ T = −(D̂ v + Ĉ + ĝ̂)`` [N] (the printed minus sign of
        Eq. (2) is restored; see docs/paper-reading.md).
    tau : ndarray, shape (n,)
        Motor torques ``τ = r T + Ĵ β̈ + Ĉ_v β̇`` with ``β̈ = −(S_J v + Ṡ_J Ẋ)/r``,
        ``β̇ = −S_J Ẋ / r`` [N·m].
    ok : bool
        False if ``S_J`` is singular at ``X``.
    residual : float
        0 where the wrench is produced; otherwise the wrench error ``‖S_Jᵀ T + w‖`` of the
        nearest feasible wrench the tensions produce instead (``wrench infeasible``).
    """
    _, S, bias = cable_state(X, Xd, model_hat.anchors, model_hat.attachments)
    return feedback_linearization_given(X, Xd, v, model_hat, dist, S, bias)


@njit(cache=True, inline="always")
def feedback_linearization_given(X, Xd, v, model_hat, dist, S, bias):
    """:func:`feedback_linearization` with ``S_J`` and ``Ṡ_J Ẋ`` at ``(X, Ẋ)`` already computed."""
    n = S.shape[0]
    T = np.empty(n)
    tau = np.empty(n)
    o, od = X[3:6], Xd[3:6]
    ok, residual = feedback_linearization_into(Xd, v, model_hat, dist, S, euler_rate_matrix(o),
                                               euler_rate_matrix_dot(o, od), bias, T, tau,
                                               control_work(n))  # fmt: skip
    return T, tau, ok, residual


@njit(cache=True, inline="always")
def feedback_linearization_into(Xd, v, model_hat, dist, S, P, Pd, bias, T, tau, cw):
    """:func:`feedback_linearization` into ``T`` and ``tau``; returns ``ok, residual``.

    ``S``, ``P``, ``Ṗ`` and ``bias`` are the Jacobian, the Euler-rate map, its rate and
    ``Ṡ_J Ẋ`` at the measured state (a :class:`cablerobot.core.kinematics.CableState`);
    ``cw`` is a :class:`ControlWork`. With the paper's exact distribution nothing is allocated.
    """
    r = model_hat.drum_radius
    w, wrench, A = cw.w, cw.wrench, cw.A
    generalized_force_into(Xd, v, model_hat, P, Pd, w, cw.dynamics)
    n = S.shape[0]
    for k in range(6):
        wrench[k] = -w[k]
        for i in range(n):
            A[k, i] = S[i, k]
    if dist.method == METHOD_EXACT:
        # the factors stay in cw for the give-way (cablerobot.core.give_way)
        ok = lu_factor_into(A, cw.lu, cw.piv)
        if ok:
            lu_solve_into(cw.lu, cw.piv, wrench, T)
        residual = 0.0
    else:
        residual, ok = distribute_into(A, wrench, model_hat.t_min, model_hat.t_max, dist, T)
    # Eq. (2): τ = r T + J β̈ + C_v β̇ with β̇ = −q̇/r, β̈ = −q̈/r
    drum_motion_into(S, Xd, v, bias, r, cw.betad, cw.betadd)
    motor_torques_into(T, cw.betadd, cw.betad, r, model_hat.drum_inertia, model_hat.viscous, tau)
    return ok, residual


@njit(cache=True, _nrt=False)
def feedback_linearization_call(Xd, v, model_hat, dist, S, P, Pd, bias, T, tau, cw):
    """:func:`feedback_linearization_into` compiled as a call, not inlined.

    For call sites off the per-step path (a rare give-way, the refuge lattice set once a run):
    numba's inlining retypes the inlined body at every site, and nested sites multiply it, so
    each one costs compile time (tens of seconds for the closed loop). The results are the
    same, bit for bit; the call costs passing the structures, which matters only per step.
    """
    return feedback_linearization_into(Xd, v, model_hat, dist, S, P, Pd, bias, T, tau, cw)
