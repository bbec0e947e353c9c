"""Optimal feedback-linearization regulation, Eq. (3)–(6).

The feedback-linearization law turns a wanted pose acceleration ``v`` into cable tensions
and motor torques using the controller's own model ``m̂`` (a model tuple, see
:mod:`cablerobot.core.dynamics`), so that with a perfect model the closed loop is ``Ẍ = v``.
The regulator gives ``v = Ẍ_d + u*`` with ``Ẍ_d = 0`` and ``u* = −K e_r`` (Eq. (5)).
"""

import numpy as np
from numba import njit

from .dynamics import generalized_force
from .kinematics import cable_state
from .linalg import matvec, solve
from .motors import drum_speeds, motor_torques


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


@njit(cache=True)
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
def feedback_linearization(X, Xd, v, model_hat):
    """Cable tensions and motor torques that realise ``Ẍ = v`` in the model, Eq. (6).

    Parameters
    ----------
    X, Xd : ndarray, shape (6,)
        Measured pose and pose rate.
    v : ndarray, shape (6,)
        Wanted pose acceleration ``Ẍ_d + u*``.
    model_hat : tuple
        The controller's model (its mass may differ from the plant's).

    Returns
    -------
    T : ndarray, shape (6,)
        Commanded tensions ``T = −S_J⁻ᵀ(D̂ v + Ĉ + ĝ̂)`` [N] (the printed minus sign of Eq. (2)
        is restored; see the notes).
    tau : ndarray, shape (6,)
        Motor torques ``τ = r T + Ĵ β̈ + Ĉ_v β̇`` with ``β̈ = −(S_J v + Ṡ_J Ẋ)/r``,
        ``β̇ = −S_J Ẋ / r`` [N·m].
    ok : bool
        False if ``S_J`` is singular at ``X``.
    """
    _, S, bias = cable_state(X, Xd, model_hat[0], model_hat[1])
    return feedback_linearization_given(X, Xd, v, model_hat, S, bias)


@njit(cache=True)
def feedback_linearization_given(X, Xd, v, model_hat, S, bias):
    """:func:`feedback_linearization` with ``S_J`` and ``Ṡ_J Ẋ`` at ``(X, Ẋ)`` already computed."""
    r = model_hat[5]
    w = generalized_force(X, Xd, v, model_hat)
    T, ok = solve(S.T.copy(), -w)
    betad = drum_speeds(matvec(S, Xd), r)
    betadd = drum_speeds(matvec(S, v) + bias, r)
    return T, motor_torques(T, betadd, betad, r, model_hat[6], model_hat[7]), ok


@njit(cache=True)
def tension_feasible_blend(X, Xd, u_base, u, model_hat, floor):
    """Largest share of ``u − u_base`` whose commanded tensions stay at or above ``floor``.

    Commanded tensions and torques are affine in the commanded acceleration (Eq. (6)), so
    along ``u_base + λ (u − u_base)`` they are ``T(λ) = T_base + λ (T_u − T_base)`` (and
    likewise ``τ``), and the largest feasible ``λ ∈ [0, 1]`` follows cable by cable. Where
    ``u_base`` itself commands a tension below the floor, that cable does not limit ``λ`` (the
    base command is not this function's to change).

    Returns
    -------
    u_out : ndarray, shape (6,)
        ``u_base + λ (u − u_base)``.
    T, tau : ndarray, shape (6,)
        Commanded tensions [N] and motor torques [N·m] of ``u_out`` (Eq. (6)).
    lam : float
        The share kept, in [0, 1].
    ok : bool
        False if ``S_J`` is singular.
    """
    _, S, bias = cable_state(X, Xd, model_hat[0], model_hat[1])
    return tension_feasible_blend_given(X, Xd, u_base, u, model_hat, floor, S, bias)


@njit(cache=True)
def tension_feasible_blend_given(X, Xd, u_base, u, model_hat, floor, S, bias):
    """:func:`tension_feasible_blend` with ``S_J`` and ``Ṡ_J Ẋ`` already computed."""
    T_u, tau_u, ok1 = feedback_linearization_given(X, Xd, u, model_hat, S, bias)
    if T_u.min() >= floor:
        return u, T_u, tau_u, 1.0, ok1
    T_b, tau_b, ok2 = feedback_linearization_given(X, Xd, u_base, model_hat, S, bias)
    lam = 1.0
    for i in range(T_u.shape[0]):
        if T_u[i] < floor and T_b[i] >= floor:
            lam = min(lam, (T_b[i] - floor) / (T_b[i] - T_u[i]))
    lam = max(lam, 0.0)
    return (
        u_base + lam * (u - u_base),
        T_b + lam * (T_u - T_b),
        tau_b + lam * (tau_u - tau_b),
        lam,
        ok1 and ok2,
    )
