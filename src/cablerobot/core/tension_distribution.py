"""Tension distribution: cable tensions that produce a wanted wrench within the tension limits.

Eq. (1) asks the cables for the generalised force ``w = D Ẍ + C + ĝ``; tensions ``T`` produce
it when ``S_Jᵀ T = −w``. With ``A = S_Jᵀ`` (6 × n) and ``b = −w`` the problem is

    A T = b,   t_min ≤ T ≤ t_max.

For n = 6 and a regular ``S_J`` the solution is unique (the paper's ``T = −S_J⁻ᵀ w``); for
n > 6 there is an (n − 6)-dimensional family, and the field's methods pick one:

``METHOD_QP``
    The tensions nearest (Euclidean) to a reference ``T_ref`` (by default the middle of the
    limits) that balance the wrench within the limits: a strictly convex quadratic programme,
    solved exactly by the dual active-set method of Goldfarb and Idnani (:func:`qp_tensions`).
    It proves infeasibility when no tension vector exists.
``METHOD_CLOSED_FORM``
    The "improved closed-form" method of the cable-robot literature (Pott): the least-norm
    correction of ``T_ref``, ``T = T_ref + A⁺(b − A T_ref)``; a cable outside its limits is set to
    the limit it violates most and the rest is solved again, until every tension lies inside
    or fewer than six cables are left (:func:`closed_form_tensions`). Continuous in the wrench
    while no cable is at a limit, and cheap.
``METHOD_EXACT``
    ``T = A⁻¹ b`` for n = 6, with no limits (the paper's Eq. (6)); negative tensions are
    reported by the caller, never clamped.

Where no tension within the limits balances the wrench, the policy is the nearest feasible
wrench: the tensions within the limits that minimise ``‖A T − b‖`` (with a vanishing pull
towards ``T_ref`` that makes them unique), and the residual ``‖A T − b‖`` is returned so that
the caller can name it (``wrench infeasible``).
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from .bounded_lsq import box_lsq
from .linalg import solve

METHOD_EXACT = 0
METHOD_QP = 1
METHOD_CLOSED_FORM = 2
QP_OPTIMAL = 0
QP_INFEASIBLE = 1
QP_SINGULAR = 2
#: the reference tension's pull in the nearest-wrench problem, relative to ``AᵀA``'s scale
NEAREST_REGULARISATION = 1e-9


class Distribution(NamedTuple):
    """How the controller turns a wanted wrench into cable tensions."""

    method: int  #: METHOD_EXACT, METHOD_QP or METHOD_CLOSED_FORM
    reference: np.ndarray  #: (n,) reference tension T_ref [N] (QP and closed form)


@njit(cache=True)
def _normal(c, n, m_eq, A, i):
    """Entry ``i`` of the normal of constraint ``c`` (``c < m_eq``: row of ``A``; then
    ``T_j ≥ lb_j`` for ``c = m_eq + j`` and ``−T_j ≥ −ub_j`` for ``c = m_eq + n + j``)."""
    if c < m_eq:
        return A[c, i]
    j = c - m_eq
    if j < n:
        return 1.0 if i == j else 0.0
    return -1.0 if i == j - n else 0.0


@njit(cache=True)
def _slack(c, x, n, m_eq, lb, ub):
    """``nᵀx − rhs`` of inequality ``c`` (negative: violated)."""
    j = c - m_eq
    if j < n:
        return x[j] - lb[j]
    return ub[j - n] - x[j - n]


@njit(cache=True)
def qp_tensions(A, b, lb, ub, T_ref):
    """Tensions nearest to ``T_ref`` with ``A T = b`` and ``lb ≤ T ≤ ub`` (exact).

    Minimises ``½‖T − T_ref‖²`` by the dual active-set method of Goldfarb and Idnani: start
    from the minimum under the equalities alone, then repeatedly add the most violated bound,
    stepping in the primal and dual spaces and dropping a bound whose multiplier would turn
    negative, until every bound holds (optimal) or the violated bound's normal lies in the span
    of the active ones with no multiplier to give (infeasible). Each step re-solves the small
    projected system, so no factorisation is updated.

    Parameters
    ----------
    A : ndarray, shape (m, n)
        Wrench matrix ``S_Jᵀ`` (m = 6), full row rank.
    b : ndarray, shape (m,)
        Wanted ``A T`` [N, N·m].
    lb, ub : ndarray, shape (n,)
        Tension limits [N] (``ub`` may be ``inf``).
    T_ref : ndarray, shape (n,)
        Reference tensions [N].

    Returns
    -------
    T : ndarray, shape (n,)
        The optimum (status ``QP_OPTIMAL``), else the last iterate.
    status : int
        ``QP_OPTIMAL``; ``QP_INFEASIBLE`` when no tension within the limits balances the
        wrench; ``QP_SINGULAR`` when ``A`` is rank deficient.

    Examples
    --------
    >>> import numpy as np
    >>> A = np.array([[1.0, 1.0, 1.0]])
    >>> lb, ub = np.zeros(3), np.full(3, 10.0)
    >>> T, status = qp_tensions(A, np.array([3.0]), lb, ub, np.array([0, 0, 3.0]))
    >>> np.round(T, 12).tolist(), status == QP_OPTIMAL
    ([0.0, 0.0, 3.0], True)
    """
    m_eq, n = A.shape
    n_c = m_eq + 2 * n
    active = np.empty(m_eq + n, np.int64)
    u = np.zeros(m_eq + n)
    n_act = m_eq
    for k in range(m_eq):
        active[k] = k
    # minimum under the equalities: T = T_ref + Aᵀ μ with (A Aᵀ) μ = b − A T_ref
    AAt = np.empty((m_eq, m_eq))
    rhs = b.copy()
    for p in range(m_eq):
        for q in range(m_eq):
            s = 0.0
            for i in range(n):
                s += A[p, i] * A[q, i]
            AAt[p, q] = s
        for i in range(n):
            rhs[p] -= A[p, i] * T_ref[i]
    mu, ok = solve(AAt, rhs)
    x = T_ref.copy()
    if not ok:
        return x, QP_SINGULAR
    for i in range(n):
        for p in range(m_eq):
            x[i] += A[p, i] * mu[p]
    scale = 1.0
    for i in range(n):
        scale = max(scale, abs(x[i]))
    tol = 1e-10 * scale
    z = np.empty(n)
    for _ in range(4 * n + 10):
        p_new = -1
        worst = -tol
        for c in range(m_eq, n_c):
            if c >= m_eq + n and not np.isfinite(ub[c - m_eq - n]):
                continue
            s = _slack(c, x, n, m_eq, lb, ub)
            if s < worst:
                worst = s
                p_new = c
        if p_new < 0:
            for i in range(n):  # active bounds hold to rounding: make them exact
                x[i] = min(max(x[i], lb[i]), ub[i])
            return x, QP_OPTIMAL
        u_p = 0.0
        for _inner in range(n + m_eq + 2):
            # r = (NᵀN)⁻¹ Nᵀ n_p and z = n_p − N r, N the active normals
            NtN = np.empty((n_act, n_act))
            Ntn = np.empty(n_act)
            for a in range(n_act):
                for c in range(n_act):
                    s = 0.0
                    for i in range(n):
                        s += _normal(active[a], n, m_eq, A, i) * _normal(active[c], n, m_eq, A, i)
                    NtN[a, c] = s
                s = 0.0
                for i in range(n):
                    s += _normal(active[a], n, m_eq, A, i) * _normal(p_new, n, m_eq, A, i)
                Ntn[a] = s
            r, ok = solve(NtN, Ntn)
            if not ok:
                return x, QP_INFEASIBLE  # active normals dependent: degenerate, treat as infeasible
            zz = 0.0
            for i in range(n):
                zi = _normal(p_new, n, m_eq, A, i)
                for a in range(n_act):
                    zi -= _normal(active[a], n, m_eq, A, i) * r[a]
                z[i] = zi
                zz += zi * zi
            t1 = np.inf
            drop = -1
            for a in range(m_eq, n_act):
                if r[a] > 1e-14 and u[a] / r[a] < t1:
                    t1 = u[a] / r[a]
                    drop = a
            s_p = _slack(p_new, x, n, m_eq, lb, ub)
            full = zz > 1e-20
            t2 = -s_p / zz if full else np.inf
            if not full and drop < 0:
                return x, QP_INFEASIBLE  # the violated bound cannot be met with the active ones
            t = min(t1, t2)
            if full:
                for i in range(n):
                    x[i] += t * z[i]
            for a in range(m_eq, n_act):
                u[a] -= t * r[a]
            u_p += t
            if t == t2:
                active[n_act] = p_new
                u[n_act] = u_p
                n_act += 1
                break
            for a in range(drop, n_act - 1):
                active[a] = active[a + 1]
                u[a] = u[a + 1]
            n_act -= 1
    return x, QP_INFEASIBLE


@njit(cache=True)
def _least_norm_correction(A, b, T, free):
    """``T[free] += A_fᵀ (A_f A_fᵀ)⁻¹ (b − A T)``, the least-norm change of the free entries."""
    m, n = A.shape
    res = b.copy()
    for p in range(m):
        for i in range(n):
            res[p] -= A[p, i] * T[i]
    M = np.zeros((m, m))
    for p in range(m):
        for q in range(m):
            s = 0.0
            for i in range(n):
                if free[i]:
                    s += A[p, i] * A[q, i]
            M[p, q] = s
    mu, ok = solve(M, res)
    if ok:
        for i in range(n):
            if free[i]:
                for p in range(m):
                    T[i] += A[p, i] * mu[p]
    return ok


@njit(cache=True)
def closed_form_tensions(A, b, lb, ub, T_ref):
    """The improved closed-form tension distribution (Pott).

    ``T = T_ref + A⁺(b − A T_ref)``; while some tension lies outside its limits, the cable with
    the largest violation is fixed at that limit and the others are solved again.

    Parameters
    ----------
    A, b, lb, ub, T_ref
        As in :func:`qp_tensions`.

    Returns
    -------
    T : ndarray, shape (n,)
    feasible : bool
        False when fewer than ``m`` cables are left free, or the reduced system is singular.

    Examples
    --------
    >>> import numpy as np
    >>> A = np.array([[1.0, 1.0]])
    >>> T, ok = closed_form_tensions(A, np.array([4.0]), np.zeros(2), np.full(2, 10.0),
    ...                              np.array([5.0, 5.0]))
    >>> T.tolist(), ok
    ([2.0, 2.0], True)
    """
    m, n = A.shape
    free = np.ones(n, np.bool_)
    T = T_ref.copy()
    for n_free in range(n, m - 1, -1):
        if not _least_norm_correction(A, b, T, free):
            return T, False
        worst = -1
        most = 0.0
        for i in range(n):
            if free[i]:
                v = max(lb[i] - T[i], T[i] - ub[i])
                if v > most * (1.0 + 1e-12) and v > 1e-12 * (1.0 + abs(T[i])):
                    most = v
                    worst = i
        if worst < 0:
            return T, True
        if n_free == m:
            return T, False
        T[worst] = lb[worst] if T[worst] < lb[worst] else ub[worst]
        free[worst] = False
    return T, False


@njit(cache=True)
def nearest_wrench_tensions(A, b, lb, ub, T_ref):
    """Tensions within the limits whose wrench is nearest to ``b`` (the infeasible policy).

    Minimises ``‖A T − b‖² + ε ‖T − T_ref‖²`` over ``lb ≤ T ≤ ub`` (``ε`` = 10⁻⁹ of ``AᵀA``'s
    mean diagonal, which only makes the minimiser unique).

    Returns
    -------
    T : ndarray, shape (n,)
        Always within the limits.
    residual : float
        ``‖A T − b‖`` [N, N·m mixed].
    """
    m, n = A.shape
    H = np.zeros((n, n))
    g = np.zeros(n)
    for i in range(n):
        for j in range(n):
            s = 0.0
            for p in range(m):
                s += A[p, i] * A[p, j]
            H[i, j] = s
        for p in range(m):
            g[i] += A[p, i] * b[p]
    tr = 0.0
    for i in range(n):
        tr += H[i, i]
    eps = NEAREST_REGULARISATION * max(tr / n, 1e-300)
    for i in range(n):
        H[i, i] += eps
        g[i] += eps * T_ref[i]
    x0, ok = solve(H, g)
    start = T_ref.copy() if not ok else x0
    T, _ = box_lsq(H, start, lb, ub)
    res = 0.0
    for p in range(m):
        s = -b[p]
        for i in range(n):
            s += A[p, i] * T[i]
        res += s * s
    return T, np.sqrt(res)


@njit(cache=True)
def distribute(A, b, lb, ub, dist):
    """Cable tensions for the wrench ``b`` by the chosen method, never outside the limits.

    Parameters
    ----------
    A : ndarray, shape (6, n)
        ``S_Jᵀ``.
    b : ndarray, shape (6,)
        ``−w``, the wrench the cables must produce [N, N·m].
    lb, ub : ndarray, shape (n,)
        Tension limits [N].
    dist : Distribution

    Returns
    -------
    T : ndarray, shape (n,)
        Tensions [N].
    residual : float
        0 where the wrench is met within the limits; else ``‖A T − b‖`` of the nearest
        feasible wrench that ``T`` produces instead (``wrench infeasible``).
    ok : bool
        False when ``A`` is rank deficient (singular Jacobian).
    """
    if dist.method == METHOD_CLOSED_FORM:
        T, feasible = closed_form_tensions(A, b, lb, ub, dist.reference)
        status = QP_OPTIMAL if feasible else QP_INFEASIBLE
    else:
        T, status = qp_tensions(A, b, lb, ub, dist.reference)
    if status == QP_OPTIMAL:
        return T, 0.0, True
    if status == QP_SINGULAR:
        return T, 0.0, False
    T, residual = nearest_wrench_tensions(A, b, lb, ub, dist.reference)
    return T, residual, np.isfinite(residual)


@njit(cache=True, _nrt=True)
def distribute_into(A, b, lb, ub, dist, T):
    """:func:`distribute` into ``T`` (shape (n,)); returns ``residual, ok``.

    The form the compiled loop calls. The loop runs without numba's reference counting
    (:func:`cablerobot.core.integrator.closed_loop_steps`) and the active-set solvers allocate,
    so this function keeps it (``_nrt=True``): its arrays are freed here, and it hands back
    nothing but numbers.
    """
    T_d, residual, ok = distribute(A, b, lb, ub, dist)
    for i in range(T.shape[0]):
        T[i] = T_d[i]
    return residual, ok
