"""Optimal feedback-linearization regulation, Eq. (3)–(6).

The feedback-linearization law turns a wanted pose acceleration ``v`` into cable tensions
and motor torques using the controller's own model ``m̂`` (a
:class:`~cablerobot.core.model.Model`), so that with a perfect model the closed loop is ``Ẍ = v``.
The regulator gives ``v = Ẍ_d + u*`` with ``Ẍ_d = 0`` and ``u* = −K e_r`` (Eq. (5)).
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from .dynamics import DynamicsWork, dynamics_work, generalized_force_into, solve_mass_matrix
from .kinematics import cable_state
from .linalg import lower_bounded_lsq, matvec, solve, solve_into
from .motors import drum_motion_into, motor_torques_into
from .rotation import euler_rate_matrix, euler_rate_matrix_dot
from .tension_distribution import METHOD_EXACT, distribute

#: weight of a crossed limit in :func:`tension_feasible_command`, against 1 for the command
#: (10 to 100 give the same campaign rate; 1e4, a near-hard limit, lets the give-way run the
#: robot out of its workspace more often)
PENALTY_WEIGHT = 10.0


class ControlWork(NamedTuple):
    """Scratch of :func:`feedback_linearization_into`, reused at every control step."""

    w: np.ndarray  #: (6,) generalised force D̂ v + Ĉ + ĝ̂ [N, N·m]
    wrench: np.ndarray  #: (6,) −w, the wrench the cables must produce
    A: np.ndarray  #: (6, n) S_Jᵀ
    lu: np.ndarray  #: (6, 6) elimination scratch of the square solve
    betad: np.ndarray  #: (n,) drum speeds [rad/s]
    betadd: np.ndarray  #: (n,) drum accelerations the command asks for [rad/s²]
    dynamics: DynamicsWork  #: scratch of the model's dynamics


@njit(cache=True)
def control_work(n):
    """An uninitialised :class:`ControlWork` for ``n`` cables."""
    return ControlWork(np.empty(6), np.empty(6), np.empty((6, n)), np.empty((6, 6)), np.empty(n),
                       np.empty(n), dynamics_work())  # fmt: skip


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


@njit(cache=True)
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
        ok = solve_into(A, wrench, T, cw.lu)
        residual = 0.0
    else:
        T_d, residual, ok = distribute(A, wrench, model_hat.t_min, model_hat.t_max, dist)
        T[:] = T_d
    # Eq. (2): τ = r T + J β̈ + C_v β̇ with β̇ = −q̇/r, β̈ = −q̈/r
    drum_motion_into(S, Xd, v, bias, r, cw.betad, cw.betadd)
    motor_torques_into(T, cw.betadd, cw.betad, r, model_hat.drum_inertia, model_hat.viscous, tau)
    return ok, residual


@njit(cache=True)
def tension_feasible_command(X, Xd, u, model_hat, dist, floor, W, E, bound, n_bound):
    """The command nearest to ``u`` whose commanded tensions all stay at or above ``floor``.

    Commanded tensions are affine in the commanded acceleration (Eq. (6)):
    ``T(v) = T_u + S_J⁻ᵀ D̂ (u − v)``, so ``v(T) = u − D̂⁻¹ S_Jᵀ (T − T_u)``, and every tension
    vector ``T ≥ floor`` has a command. The one returned minimises

        (v − u)ᵀ W (v − u) + w Σ_j max(0, E_j·v − bound_j)²,

    ``w = PENALTY_WEIGHT`` (one per row in :func:`give_way`): the rows ``E_j v ≤ bound_j``
    (which ``u`` keeps) are limits the command must not cross to become feasible, such as the
    approach bounds of the avoidance law. They are penalties of weight ``w`` against 1 for the
    command, not constraints: braking may itself need a slack cable, and a limit too costly to
    keep exactly is partly given up.
    Each pass solves a bounded least-squares problem in ``T``
    (:func:`cablerobot.core.linalg.lower_bounded_lsq`) with the penalties of the rows the
    previous pass crossed, until that set repeats. Where ``T_u`` already keeps the floor, ``u``
    is returned unchanged.

    Parameters
    ----------
    X, Xd : ndarray, shape (6,)
    u : ndarray, shape (6,)
        Wanted pose acceleration [m/s², rad/s²].
    model_hat : Model
        The controller's model.
    dist : Distribution
        Tension distribution (see :func:`feedback_linearization`).
    floor : float
        Smallest commanded tension [N].
    W : ndarray, shape (6, 6)
        Symmetric positive-definite metric of the acceleration error.
    E : ndarray, shape (k, 6)
    bound : ndarray, shape (k,)
        Limits ``E_j v ≤ bound_j`` on the command; only the first ``n_bound`` rows are used.

    Returns
    -------
    v : ndarray, shape (6,)
        The command.
    T, tau : ndarray, shape (n,)
        Its tensions [N] and motor torques [N·m] (Eq. (6)).
    changed : bool
        True if ``u`` had to give way.
    ok : bool
        False if ``S_J`` or ``D̂`` is singular.
    residual : float
        Wrench error of the returned command's tensions (see :func:`feedback_linearization`).
    """
    _, S, bias = cable_state(X, Xd, model_hat.anchors, model_hat.attachments)
    T_u, tau_u, ok, res_u = feedback_linearization_given(X, Xd, u, model_hat, dist, S, bias)
    if not ok or T_u.min() >= floor:
        return u, T_u, tau_u, False, ok, res_u
    weights = np.full(max(n_bound, 1), PENALTY_WEIGHT)
    return give_way(X, Xd, u, T_u, tau_u, res_u, model_hat, dist, floor, W, E, bound, weights,
                    n_bound, S, bias)  # fmt: skip


@njit(cache=True)
def breaks_rows(u, E, bound, weights, n_bound, min_weight):
    """True if ``u`` breaks a row ``E_j·u ≤ bound_j`` (``j < n_bound``) of weight ≥
    ``min_weight``, beyond round-off."""
    for j in range(n_bound):
        if weights[j] < min_weight:
            continue
        e = 0.0
        for k in range(6):
            e += E[j, k] * u[k]
        if e > bound[j] + 1e-9 * (1.0 + abs(bound[j])):
            return True
    return False


@njit(cache=True)
def give_way(X, Xd, u, T_u, tau_u, res_u, model_hat, dist, floor, W, E, bound, weights, n_bound,
             S, bias):  # fmt: skip
    """The part of :func:`tension_feasible_command` after ``u``'s own tensions ``T_u``
    (torques ``tau_u``, residual ``res_u``) were computed; same returns.

    Row ``j``'s penalty weighs ``weights[j]`` against the command's 1 (the barrier rows of
    :mod:`cablerobot.core.avoidance_cbf` much more than the guarded law's approach bounds).
    The loops compute ``T_u`` into their buffers and call this only where it is needed: where
    ``T_u`` crosses the floor, or (barrier filter) ``u`` breaks a barrier row.
    """
    n = T_u.shape[0]
    N = np.empty((6, n))  # v(T) = u + N (T − T_u), N = −D̂⁻¹ S_Jᵀ
    for i in range(n):
        col, okm = solve_mass_matrix(X, model_hat.mass, model_hat.inertia, -S[i, :].copy())
        if not okm:
            return u, T_u, tau_u, False, False, res_u
        N[:, i] = col
    H0 = np.zeros((n, n))
    for a in range(n):
        for b in range(n):
            for k in range(6):
                for q in range(6):
                    H0[a, b] += N[k, a] * W[k, q] * N[q, b]
    if n > 6:
        # redundant cables: many tension vectors give one command; a vanishing pull to T_u
        # makes the minimiser unique (H0 alone has rank 6)
        tr = 0.0
        for a in range(n):
            tr += H0[a, a]
        for a in range(n):
            H0[a, a] += 1e-9 * tr / n
    G = np.zeros((n_bound, n))  # row j: how the tensions move E_j v
    for j in range(n_bound):
        for a in range(n):
            for k in range(6):
                G[j, a] += E[j, k] * N[k, a]
    lb = floor - T_u  # in d = T − T_u
    # semismooth Newton on the one-sided penalties: each pass penalises exactly the limits the
    # previous pass crossed, until that set repeats (a convex piecewise-quadratic problem)
    crossed = np.zeros(n_bound, np.bool_)
    v = u
    for _ in range(2 * n_bound + 2):
        H = H0.copy()
        f = np.zeros(n)
        for j in range(n_bound):
            if crossed[j]:
                s_j = bound[j]
                for k in range(6):
                    s_j -= E[j, k] * u[k]
                for a in range(n):
                    f[a] += weights[j] * s_j * G[j, a]
                    for b in range(n):
                        H[a, b] += weights[j] * G[j, a] * G[j, b]
        d0, okh = solve(H, f)
        if not okh:
            return u, T_u, tau_u, False, False, res_u
        d, _ = lower_bounded_lsq(H, d0, lb)  # feasible even where not converged
        v = u + matvec(N, d)
        changed_set = False
        for j in range(n_bound):
            Ev = 0.0
            for k in range(6):
                Ev += E[j, k] * v[k]
            now = Ev > bound[j] + 1e-9 * (1.0 + abs(bound[j]))
            if now != crossed[j]:
                crossed[j] = now
                changed_set = True
        if not changed_set:
            break
    T2, tau2, ok2, res2 = feedback_linearization_given(X, Xd, v, model_hat, dist, S, bias)
    return v, T2, tau2, True, ok2, res2
