"""The tension-feasible give-way: the command nearest a wanted one that keeps the floor.

Near an obstacle the guarded law (:mod:`cablerobot.core.avoidance_guarded`) never asks a cable
to pull less than a floor, and the barrier filter (:mod:`cablerobot.core.avoidance_cbf`) also
keeps its barrier rows. Where the wanted command breaks one of these, :func:`give_way_into`
finds the command that replaces it: a small penalised QP in the tensions, solved with the
buffers of a :class:`GiveWayWork` made once per run, so that a control step that gives way
allocates nothing. It has two parts: with six cables and the exact distribution, a shortcut
(:func:`give_way_shortcut_into`) solves the problem in the command and keeps its answer where
that keeps the floor; otherwise :func:`give_way_general_into` solves it in the tensions. The
closed loop calls the two itself, the shortcut inlined. :func:`give_way` and
:func:`tension_feasible_command` are the same with fresh buffers, for callers outside the hot
loop.
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from .control import (
    control_work,
    feedback_linearization_call,
    feedback_linearization_given,
)
from .dynamics import rotational_inertia_into
from .kinematics import cable_state
from .linalg import lu_solve_into, min_of, solve_into
from .motors import drum_motion_into, motor_torques_into
from .penalty_rows import PenaltyWork, damped_passes_into, penalty_work
from .rotation import euler_rate_matrix, euler_rate_matrix_dot
from .tension_distribution import METHOD_EXACT

#: weight of a crossed limit in :func:`tension_feasible_command`, against 1 for the command
#: (10 to 100 give the same campaign rate; 1e4, a near-hard limit, lets the give-way run the
#: robot out of its workspace more often)
PENALTY_WEIGHT = 10.0
#: the pull to the command's own tensions that makes the give-way's tension problem strictly
#: convex where it is not (redundant cables), as a share of the normal matrix's trace per
#: unknown: vanishing against every term of the command's cost
GIVE_WAY_PULL = 1e-9


class GiveWayWork(NamedTuple):
    """Buffers of :func:`give_way_into` for ``n`` cables, ``k`` rows (:func:`give_way_work`)."""

    N: np.ndarray  #: (6, n) −D̂⁻¹ S_Jᵀ: how the tensions move the command, v = u + N (T − T_u)
    H0: np.ndarray  #: (n, n) Nᵀ W N, the command's metric in the tensions
    G: np.ndarray  #: (k, n) row j: E_j N, how the tensions move E_j·v
    s: np.ndarray  #: (k,) bound_j − E_j·u, row j's bound in the tensions
    zero: np.ndarray  #: (n,) zeros: the tensions' change wanted, none
    d0: np.ndarray  #: (n,) the exact distribution's change of the tensions [N]
    lb: np.ndarray  #: (n,) floor − T_u, the lower bound on d = T − T_u [N]
    ub: np.ndarray  #: (n,) +inf (no upper bound)
    v: np.ndarray  #: (6,) the command found [m/s², rad/s²]
    command: PenaltyWork  #: the shortcut's problem, in the command (6 unknowns)
    tension: PenaltyWork  #: the general problem, in d = T − T_u (n unknowns)


@njit(cache=True)
def give_way_work(n, k):
    """A :class:`GiveWayWork` for ``n`` cables and up to ``k`` rows."""
    return GiveWayWork(np.empty((6, n)), np.empty((n, n)), np.empty((k, n)), np.empty(k),
                       np.zeros(n), np.empty(n), np.empty(n), np.full(n, np.inf), np.empty(6),
                       penalty_work(6, k, False), penalty_work(n, k))  # fmt: skip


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
    It is solved in the tensions, ``d = T − T_u ≥ floor − T_u``, by the damped passes of
    :func:`cablerobot.core.penalty_rows.damped_passes_into`: each a least-squares problem
    bounded below by the floor (:func:`cablerobot.core.bounded_lsq.box_lsq_into`, no upper
    bounds) with the penalties of the rows the point reached breaks, until that set repeats.
    Where ``T_u`` already keeps the floor, ``u`` is returned unchanged.

    Parameters
    ----------
    X, Xd : ndarray, shape (6,)
    u : ndarray, shape (6,)
        Wanted pose acceleration [m/s², rad/s²].
    model_hat : Model
        The controller's model.
    dist : Distribution
        Tension distribution (see :func:`cablerobot.core.control.feedback_linearization`).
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
        Wrench error of the returned command's tensions (see
        :func:`cablerobot.core.control.feedback_linearization`).
    """
    _, S, bias = cable_state(X, Xd, model_hat.anchors, model_hat.attachments)
    T_u, tau_u, ok, res_u = feedback_linearization_given(X, Xd, u, model_hat, dist, S, bias)
    if not ok or T_u.min() >= floor:
        return u, T_u, tau_u, False, ok, res_u
    weights = np.full(max(n_bound, 1), PENALTY_WEIGHT)
    return give_way(X, Xd, u, T_u, tau_u, res_u, model_hat, dist, floor, W, E, bound, weights,
                    n_bound, S, bias)  # fmt: skip


@njit(cache=True)
def give_way(X, Xd, u, T_u, tau_u, res_u, model_hat, dist, floor, W, E, bound, weights, n_bound,
             S, bias):  # fmt: skip
    """:func:`give_way_into` with fresh buffers, at the state ``(X, Ẋ)``; the returns of
    :func:`tension_feasible_command` (``v`` is ``u``'s values where nothing gave way)."""
    n = T_u.shape[0]
    T = T_u.copy()
    tau = tau_u.copy()
    gw = give_way_work(n, max(n_bound, 1))
    o, od = X[3:6], Xd[3:6]
    P, Pd = euler_rate_matrix(o), euler_rate_matrix_dot(o, od)
    cw = control_work(n)
    # give_way_into reads u's linearization from cw, as the loops leave it there
    feedback_linearization_call(Xd, u, model_hat, dist, S, P, Pd, bias, T, tau, cw)
    for i in range(n):
        T[i], tau[i] = T_u[i], tau_u[i]
    changed, ok, residual = give_way_into(u, T_u, res_u, model_hat, dist, floor, W, E, bound,
                                          weights, n_bound, Xd, S, P, Pd, bias, gw, cw, T,
                                          tau)  # fmt: skip
    return gw.v.copy(), T, tau, changed, ok, residual


@njit(cache=True, inline="always")
def exact_tension_change_into(u, v, model_hat, P, gw, cw):
    """``gw.d0 = S_J⁻ᵀ D̂ (u − v)``: how the paper's exact distribution (six cables) changes the
    tensions when the command ``u`` becomes ``v`` (Eq. (6) is affine in the command), solved
    with the factors of ``S_Jᵀ`` that ``u``'s feedback linearization left in ``cw``."""
    dw = cw.dynamics
    rhs = cw.wrench  # the change of the wrench the cables must produce
    rotational_inertia_into(P, model_hat.inertia, dw.IP, dw.rot)
    for k in range(3):
        rhs[k] = model_hat.mass * (u[k] - v[k])
        rhs[3 + k] = (dw.rot[k, 0] * (u[3] - v[3]) + dw.rot[k, 1] * (u[4] - v[4])
                      + dw.rot[k, 2] * (u[5] - v[5]))  # fmt: skip
    lu_solve_into(cw.lu, cw.piv, rhs, gw.d0)


@njit(cache=True, inline="always")
def exact_command_into(T_u, dT, v, model_hat, S, bias, Xd, cw, T, tau):
    """``T = T_u + dT`` and the torques of Eq. (2) for the command ``v`` (the exact
    distribution: the tensions :func:`cablerobot.core.control.feedback_linearization_into`
    would give ``v``, without solving for them again). ``T_u`` may be ``T`` itself."""
    for i in range(T.shape[0]):
        T[i] = T_u[i] + dT[i]
    drum_motion_into(S, Xd, v, bias, model_hat.drum_radius, cw.betad, cw.betadd)
    motor_torques_into(T, cw.betadd, cw.betad, model_hat.drum_radius, model_hat.drum_inertia,
                       model_hat.viscous, tau)  # fmt: skip


@njit(cache=True, _nrt=False)
def give_way_into(u, T_u, res_u, model_hat, dist, floor, W, E, bound, weights, n_bound, Xd, S, P,
                  Pd, bias, gw, cw, T, tau):  # fmt: skip
    """The part of :func:`tension_feasible_command` after ``u``'s own tensions ``T_u``
    (residual ``res_u``) were computed, into buffers: allocates nothing.

    Row ``j``'s penalty weighs ``weights[j]`` against the command's 1 (the barrier rows of
    :mod:`cablerobot.core.avoidance_cbf` much more than the guarded law's approach bounds).
    Callers compute ``T_u`` into their buffers and call this only where it is needed: where
    ``T_u`` crosses the floor, or (barrier filter) ``u`` breaks a barrier row. The closed loop
    calls its two parts itself: :func:`give_way_shortcut_into` inlined, then, where that finds
    no answer, :func:`give_way_general_into`.

    Parameters
    ----------
    u : ndarray, shape (6,)
        Wanted pose acceleration [m/s², rad/s²].
    T_u : ndarray, shape (n,)
        Its commanded tensions [N] (may be ``T`` itself: read before ``T`` is written).
    res_u : float
        Its wrench residual.
    model_hat, dist, floor, W, E, bound, weights, n_bound
        As in :func:`tension_feasible_command` (``weights``: each row's penalty weight).
    Xd : ndarray, shape (6,)
        Pose rate.
    S, P, Pd, bias : ndarray
        ``S_J``, the Euler-rate map, its rate and ``Ṡ_J Ẋ`` at the state (a
        :class:`~cablerobot.core.kinematics.CableState`).
    gw : GiveWayWork
        Buffers; ``gw.v`` is written with the command found (``u`` where none was).
    cw : ControlWork
        As ``u``'s feedback linearization at this state left it (its factors of ``S_Jᵀ`` serve
        the exact distribution), then the scratch of the command's own.
    T, tau : ndarray, shape (n,)
        Written with its tensions [N] and torques [N·m] (Eq. (6)); left as they were where
        ``ok`` is False.

    Returns
    -------
    changed : bool
        True if ``u`` gave way.
    ok : bool
        False if ``S_J`` or ``D̂`` is singular, or the tension problem's normal matrix fails
        the pivot test even with the pull retried in :func:`give_way_general_into`.
    residual : float
        Wrench error of the returned command's tensions.
    """
    if give_way_shortcut_into(u, T_u, model_hat, dist, floor, W, E, bound, weights, n_bound, Xd,
                              S, P, bias, gw, cw, T, tau):  # fmt: skip
        return True, True, 0.0
    return give_way_general_into(u, T_u, res_u, model_hat, dist, floor, W, E, bound, weights,
                                 n_bound, Xd, S, P, Pd, bias, gw, cw, T, tau)  # fmt: skip


@njit(cache=True, inline="always")
def give_way_shortcut_into(u, T_u, model_hat, dist, floor, W, E, bound, weights, n_bound, Xd, S,
                           P, bias, gw, cw, T, tau):  # fmt: skip
    """The first part of :func:`give_way_into`, for six cables and the exact distribution
    where ``u`` keeps the floor (most calls of the barrier filter: ``u`` breaks a barrier row):
    the answer without the floor (:func:`cablerobot.core.penalty_rows.damped_passes_into` in
    the command, warm-started), where its tensions keep the floor too. Returns True where it
    found the answer (written into ``gw.v``, ``T``, ``tau``); otherwise ``T``, ``tau`` are as
    they were and :func:`give_way_general_into` must solve. Inlined where the loop calls it,
    with no structure passed.
    """
    if not (dist.method == METHOD_EXACT and T_u.shape[0] == 6 and min_of(T_u) >= floor):
        return False
    # the box is not read: the command is unbounded
    if not damped_passes_into(W, u, E, bound, weights, n_bound, gw.lb, gw.ub, False, True, 6,
                              gw.command):  # fmt: skip
        return False
    for k in range(6):
        gw.v[k] = gw.command.y[k]
    exact_tension_change_into(u, gw.v, model_hat, P, gw, cw)
    for i in range(6):
        if T_u[i] + gw.d0[i] < floor:
            return False
    exact_command_into(T_u, gw.d0, gw.v, model_hat, S, bias, Xd, cw, T, tau)
    return True


@njit(cache=True, _nrt=False)
def give_way_general_into(u, T_u, res_u, model_hat, dist, floor, W, E, bound, weights, n_bound,
                          Xd, S, P, Pd, bias, gw, cw, T, tau):  # fmt: skip
    """The part of :func:`give_way_into` after its shortcut: the penalised QP in the
    tensions, with the floor as a bound; arguments and returns as there."""
    n = T_u.shape[0]
    N, H0, G, lb, v = gw.N, gw.H0, gw.G, gw.lb, gw.v
    for k in range(6):
        v[k] = u[k]
    # N = −D̂⁻¹ S_Jᵀ column by column, with D̂ = blockdiag(m I, Pᵀ I P) (Eq. (1))
    dw = cw.dynamics
    rotational_inertia_into(P, model_hat.inertia, dw.IP, dw.rot)
    for i in range(n):
        for k in range(3):
            N[k, i] = -S[i, k] / model_hat.mass
            dw.rhs3[k] = -S[i, 3 + k]
        if not solve_into(dw.rot, dw.rhs3, dw.x3, dw.lu):
            return False, False, res_u
        for k in range(3):
            N[3 + k, i] = dw.x3[k]
    for a in range(n):
        for b in range(n):
            H0[a, b] = 0.0
    # W is diagonal in use: a zero entry adds nothing, so it is skipped before the inner
    # loops (each H0[a, b] still sums its terms in the order k, q)
    for k in range(6):
        for q in range(6):
            w_kq = W[k, q]
            if w_kq == 0.0:
                continue
            for a in range(n):
                for b in range(n):
                    H0[a, b] += N[k, a] * w_kq * N[q, b]
    if n > 6:
        # redundant cables: many tension vectors give one command; a vanishing pull to T_u
        # makes the minimiser unique (H0 alone has rank 6)
        tr = 0.0
        for a in range(n):
            tr += H0[a, a]
        for a in range(n):
            H0[a, a] += GIVE_WAY_PULL * tr / n
    for j in range(n_bound):
        s_j = bound[j]
        for k in range(6):
            s_j -= E[j, k] * u[k]
        gw.s[j] = s_j
        for a in range(n):
            s = 0.0
            for k in range(6):
                s += E[j, k] * N[k, a]
            G[j, a] = s
    for a in range(n):
        lb[a] = floor - T_u[a]  # in d = T − T_u
    # the command's problem in the tensions: min dᵀ H0 d + Σ_j w_j max(0, G_j·d − s_j)² over
    # d ≥ lb (from d = 0, u itself, where that keeps the floor)
    ok = damped_passes_into(H0, gw.zero, G, gw.s, weights, n_bound, lb, gw.ub, True, False, n,
                            gw.tension)  # fmt: skip
    if not ok:
        # A pass's normal matrix failed the pivot test (1e-12 of its largest entry) although
        # S_J and D̂ are regular (u's own linearization succeeded): a barrier row of weight
        # 1e4 next to H0's own pull, which for redundant cables is 1e-9 of H0's trace, or an
        # ill-conditioned N near the anchors' plane. Retried once with a pull to T_u sized to
        # the largest normal matrix a pass can form (its trace is at most
        # tr H0 + Σ_j w_j ‖G_j‖²), so that it stays 1e-9 / n of every pass's largest entry.
        big = 0.0
        for a in range(n):
            big += H0[a, a]
        for j in range(n_bound):
            for a in range(n):
                big += weights[j] * G[j, a] * G[j, a]
        for a in range(n):
            H0[a, a] += GIVE_WAY_PULL * big / n
        ok = damped_passes_into(H0, gw.zero, G, gw.s, weights, n_bound, lb, gw.ub, True, False,
                                n, gw.tension)  # fmt: skip
    if not ok:
        return False, False, res_u  # v is u
    d = gw.tension.y
    for k in range(6):
        s = 0.0
        for a in range(n):
            s += N[k, a] * d[a]
        v[k] = u[k] + s
    # (with the exact distribution these are T_u + d; solved afresh, the guarded law's
    # commands stay bit for bit those of the record in tests/data)
    ok, residual = feedback_linearization_call(Xd, v, model_hat, dist, S, P, Pd, bias, T, tau, cw)
    return True, ok, residual
