"""Small dense solves for the hot loop, with a status flag instead of an exception.

``numpy.linalg.solve`` inside numba raises on a singular matrix, which would abort a compiled
simulation loop with no record of where it failed; these return ``ok = False`` instead.
"""

from typing import NamedTuple

import numpy as np
from numba import njit


@njit(cache=True)
def solve(A, b):
    """Solve ``A x = b`` by Gaussian elimination with partial pivoting.

    Parameters
    ----------
    A : ndarray, shape (m, m)
        Matrix (not modified).
    b : ndarray, shape (m,)
        Right-hand side.

    Returns
    -------
    x : ndarray, shape (m,)
        Solution (undefined when ``ok`` is False).
    ok : bool
        False when a pivot is below ``1e-12`` times the largest entry of ``A``, i.e. the
        matrix is singular to working precision.
    """
    M = np.empty_like(A)
    x = np.empty_like(b)
    ok = solve_into(A, b, x, M)
    return x, ok


@njit(cache=True, _nrt=False)
def solve_into(A, b, x, M):
    """:func:`solve` with the solution written into ``x`` and ``M`` (same shape as ``A``) as
    the elimination's scratch; allocates nothing. Returns ``ok``."""
    return solve_leading_into(A, b, x, M, A.shape[0])


@njit(cache=True, inline="always")
def copy_with_tolerance(A, M, m):
    """Copy the leading ``m × m`` block of ``A`` into ``M``; returns the pivot tolerance of the
    elimination, ``1e-12`` of its largest entry, or ``-1`` where that entry is zero or not
    finite (singular)."""
    for i in range(m):
        for j in range(m):
            M[i, j] = A[i, j]
    scale = 0.0
    for i in range(m):
        for j in range(m):
            if abs(M[i, j]) > scale:
                scale = abs(M[i, j])
    if scale == 0.0 or not np.isfinite(scale):
        return -1.0
    return 1e-12 * scale


@njit(cache=True, inline="always")
def pivot_row(M, k, m):
    """Partial pivoting at step ``k``: the first row ``p ≥ k`` of largest ``|M[p, k]|``, and
    that value."""
    p = k
    big = abs(M[k, k])
    for i in range(k + 1, m):
        if abs(M[i, k]) > big:
            big = abs(M[i, k])
            p = i
    return p, big


@njit(cache=True, inline="always")
def solve_leading_into(A, b, x, M, m):
    """:func:`solve_into` on the leading ``m × m`` block of ``A`` and the first ``m`` entries of
    ``b``, ``x`` and rows and columns of ``M`` (buffers sized for the largest system, reused
    for smaller ones). Returns ``ok``."""
    for i in range(m):
        x[i] = b[i]
    tol = copy_with_tolerance(A, M, m)
    if tol < 0.0:
        return False
    for k in range(m):
        p, big = pivot_row(M, k, m)
        if big <= tol:
            return False
        if p != k:
            for j in range(m):
                M[k, j], M[p, j] = M[p, j], M[k, j]
            x[k], x[p] = x[p], x[k]
        for i in range(k + 1, m):
            f = M[i, k] / M[k, k]
            if f != 0.0:
                for j in range(k, m):
                    M[i, j] -= f * M[k, j]
                x[i] -= f * x[k]
    for k in range(m - 1, -1, -1):
        s = x[k]
        for j in range(k + 1, m):
            s -= M[k, j] * x[j]
        x[k] = s / M[k, k]
    return True


@njit(cache=True, _nrt=False)
def lu_factor_into(A, M, piv):
    """LU factors of the square ``A`` with partial pivoting, into ``M`` and ``piv``: returns ``ok``.

    The elimination of :func:`solve_into`, operation for operation, with its multipliers kept
    below ``M``'s diagonal and the row exchanged at step ``k`` in ``piv[k]``, so that
    :func:`lu_solve_into` solves one system or several with the factors of one elimination,
    each bit for bit as :func:`solve_into` would (the same singularity test, too).
    """
    m = A.shape[0]
    tol = copy_with_tolerance(A, M, m)
    if tol < 0.0:
        return False
    for k in range(m):
        p, big = pivot_row(M, k, m)
        if big <= tol:
            return False
        piv[k] = p
        if p != k:
            for j in range(m):
                M[k, j], M[p, j] = M[p, j], M[k, j]
        for i in range(k + 1, m):
            f = M[i, k] / M[k, k]
            if f != 0.0:
                for j in range(k + 1, m):
                    M[i, j] -= f * M[k, j]
            M[i, k] = f
    return True


@njit(cache=True, _nrt=False)
def lu_solve_into(M, piv, b, x):
    """Solve ``A x = b`` into ``x`` with the factors of :func:`lu_factor_into` (``ok`` True)."""
    m = M.shape[0]
    for i in range(m):
        x[i] = b[i]
    for k in range(m):
        p = piv[k]
        if p != k:
            x[k], x[p] = x[p], x[k]
    for k in range(m):
        for i in range(k + 1, m):
            f = M[i, k]
            if f != 0.0:
                x[i] -= f * x[k]
    for k in range(m - 1, -1, -1):
        s = x[k]
        for j in range(k + 1, m):
            s -= M[k, j] * x[j]
        x[k] = s / M[k, k]


@njit(cache=True, _nrt=False)
def cholesky_solve_into(H, b, x, L):
    """Solve ``H x = b`` for a symmetric positive-definite ``H`` by its Cholesky factor;
    returns ``ok``, False where a pivot is not positive beyond ``1e-12`` of ``H``'s largest
    diagonal entry (``H`` not positive definite to working precision). About half the work
    of :func:`solve_into`, with no pivot search.

    The factor is written into ``L``'s lower triangle.
    """
    return cholesky_solve_sized_into(H, b, x, L, H.shape[0])


@njit(cache=True, inline="always")
def cholesky_solve_sized_into(H, b, x, L, m):
    """:func:`cholesky_solve_into` of the leading ``m × m`` block. Inlined where ``m`` is a
    constant, its loops have fixed trip counts that the compiler unrolls (the same operations
    in the same order: the same bits)."""
    big = 0.0
    for i in range(m):
        big = max(big, H[i, i])
    if not (big > 0.0 and np.isfinite(big)):
        return False
    tol = 1e-12 * big
    for j in range(m):
        s = H[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        if s <= tol:
            return False
        ljj = np.sqrt(s)
        L[j, j] = ljj
        for i in range(j + 1, m):
            t = H[i, j]
            for k in range(j):
                t -= L[i, k] * L[j, k]
            L[i, j] = t / ljj
    for i in range(m):
        s = b[i]
        for k in range(i):
            s -= L[i, k] * x[k]
        x[i] = s / L[i, i]
    for i in range(m - 1, -1, -1):
        s = x[i]
        for k in range(i + 1, m):
            s -= L[k, i] * x[k]
        x[i] = s / L[i, i]
    return True


@njit(cache=True, inline="always")
def matvec(A, x):
    """``A @ x`` by explicit loops (numba's ``@`` calls BLAS, slow at these sizes)."""
    m, n = A.shape
    y = np.zeros(m)
    for i in range(m):
        s = 0.0
        for j in range(n):
            s += A[i, j] * x[j]
        y[i] = s
    return y


@njit(cache=True, inline="always")
def rmatvec(A, x):
    """``A.T @ x`` by explicit loops."""
    m, n = A.shape
    y = np.zeros(n)
    for i in range(m):
        xi = x[i]
        for j in range(n):
            y[j] += A[i, j] * xi
    return y


@njit(cache=True, inline="always")
def mv3(A, x0, x1, x2):
    """``A @ [x0, x1, x2]`` for a 3×3 ``A``, as three floats (nothing allocated)."""
    return (A[0, 0] * x0 + A[0, 1] * x1 + A[0, 2] * x2,
            A[1, 0] * x0 + A[1, 1] * x1 + A[1, 2] * x2,
            A[2, 0] * x0 + A[2, 1] * x1 + A[2, 2] * x2)  # fmt: skip


@njit(cache=True, inline="always")
def cross(a, b):
    """Cross product of two 3-vectors."""
    c = np.empty(3)
    c[0] = a[1] * b[2] - a[2] * b[1]
    c[1] = a[2] * b[0] - a[0] * b[2]
    c[2] = a[0] * b[1] - a[1] * b[0]
    return c


@njit(cache=True)
def lower_bounded_lsq(H, x0, lb):
    """Minimise ``(x − x₀)ᵀ H (x − x₀)`` subject to ``x ≥ lb`` (:func:`box_lsq` with no upper
    bounds).

    Examples
    --------
    >>> import numpy as np
    >>> x, ok = lower_bounded_lsq(np.eye(2), np.array([-1.0, 2.0]), np.zeros(2))
    >>> x.tolist(), ok
    ([0.0, 2.0], True)
    """
    return box_lsq(H, x0, lb, np.full(x0.shape[0], np.inf))


@njit(cache=True)
def box_lsq(H, x0, lb, ub):
    """Minimise ``(x − x₀)ᵀ H (x − x₀)`` subject to ``lb ≤ x ≤ ub``, by a primal active-set method.

    ``H`` must be symmetric positive definite. The method starts from the feasible point
    ``x₀`` clipped to the bounds, solves the unconstrained problem over the free variables,
    steps as far as the bounds allow (fixing the blocking variable at its bound) and frees the
    fixed variable whose multiplier has the wrong sign (most negative ``(H (x − x₀))_i`` at a
    lower bound, most positive at an upper one), until the KKT conditions hold. For ``n``
    variables it ends in finitely many steps (at most ``4n`` here, then it returns its
    current feasible point with ``ok = False``).

    Parameters
    ----------
    H : ndarray, shape (n, n)
    x0 : ndarray, shape (n,)
        Unconstrained minimiser.
    lb, ub : ndarray, shape (n,)
        Bounds (``±inf`` for none), ``lb ≤ ub``.

    Returns
    -------
    x : ndarray, shape (n,)
        The constrained minimiser (always within the bounds).
    ok : bool
        False if a reduced system was singular or the iteration limit was reached.

    Examples
    --------
    >>> import numpy as np
    >>> x, ok = box_lsq(np.eye(2), np.array([-1.0, 2.0]), np.zeros(2), np.ones(2))
    >>> x.tolist(), ok
    ([0.0, 1.0], True)
    """
    n = x0.shape[0]
    bw = box_work(n)
    ok = box_lsq_into(H, x0, lb, ub, bw)
    return bw.x, ok


class BoxWork(NamedTuple):
    """Scratch of :func:`box_lsq_into` for problems of up to ``n`` variables (:func:`box_work`)."""

    x: np.ndarray  #: (n,) the iterate; the minimiser on return
    fixed: np.ndarray  #: (n,) bool, the variables held at a bound
    g: np.ndarray  #: (n,) gradient H (x − x₀)
    p: np.ndarray  #: (n,) step
    free: np.ndarray  #: (n,) int, indices of the free variables
    Hf: np.ndarray  #: (n, n) H over the free variables
    gf: np.ndarray  #: (n,) −g over them
    pf: np.ndarray  #: (n,) the step over them
    lu: np.ndarray  #: (n, n) elimination scratch


@njit(cache=True)
def box_work(n):
    """An uninitialised :class:`BoxWork` for up to ``n`` variables."""
    return BoxWork(np.empty(n), np.zeros(n, np.bool_), np.empty(n), np.empty(n),
                   np.empty(n, np.int64), np.empty((n, n)), np.empty(n), np.empty(n),
                   np.empty((n, n)))  # fmt: skip


@njit(cache=True, _nrt=False)
def box_lsq_into(H, x0, lb, ub, bw):
    """:func:`box_lsq` with the scratch ``bw`` (:class:`BoxWork` of ``x0``'s size): the
    minimiser is left in ``bw.x``; returns ``ok``. Allocates nothing."""
    n = x0.shape[0]
    x, fixed, g, p, free = bw.x, bw.fixed, bw.g, bw.p, bw.free
    any_fixed = False
    for i in range(n):
        fixed[i] = False
        if x0[i] < lb[i]:
            x[i] = lb[i]
            fixed[i] = True
            any_fixed = True
        elif x0[i] > ub[i]:
            x[i] = ub[i]
            fixed[i] = True
            any_fixed = True
        else:
            x[i] = x0[i]
    if not any_fixed:
        return True  # x0 within the box is the minimiser (the first step would be zero)
    for _ in range(4 * n):
        for i in range(n):
            s = 0.0
            for j in range(n):
                s += H[i, j] * (x[j] - x0[j])
            g[i] = s
        nf = 0
        for i in range(n):
            p[i] = 0.0
            if not fixed[i]:
                free[nf] = i
                nf += 1
        if nf > 0:
            Hf, gf, pf = bw.Hf, bw.gf, bw.pf
            for a in range(nf):
                gf[a] = -g[free[a]]
                for b in range(nf):
                    Hf[a, b] = H[free[a], free[b]]
            if not solve_leading_into(Hf, gf, pf, bw.lu, nf):
                return False
            for a in range(nf):
                p[free[a]] = pf[a]
        step = 0.0
        big_x = 0.0
        big_g = 0.0
        for i in range(n):
            step = max(step, abs(p[i]))
            big_x = max(big_x, abs(x[i]))
            big_g = max(big_g, abs(g[i]))
        if step <= 1e-12 * (1.0 + big_x):
            worst = -1
            mu = -1e-12 * (1.0 + big_g)
            for i in range(n):
                # the multiplier of a bound: g at a lower bound, −g at an upper one, must be ≥ 0
                gi = g[i] if x[i] == lb[i] else -g[i]
                if fixed[i] and gi < mu:
                    mu = gi
                    worst = i
            if worst < 0:
                return True
            fixed[worst] = False
            continue
        alpha = 1.0
        block = -1
        for i in range(n):
            if not fixed[i] and p[i] < 0.0:
                a = (lb[i] - x[i]) / p[i]
                if a < alpha:
                    alpha = a
                    block = i
            elif not fixed[i] and p[i] > 0.0:
                a = (ub[i] - x[i]) / p[i]
                if a < alpha:
                    alpha = a
                    block = i
        for i in range(n):
            x[i] += alpha * p[i]
        if block >= 0:
            x[block] = lb[block] if p[block] < 0.0 else ub[block]
            fixed[block] = True
    return False


@njit(cache=True, inline="always")
def min_of(x):
    """Smallest entry of a 1-D array, NaN if any entry is NaN (as ``x.min()``).

    The compiled loop's form: ``ndarray.min`` needs numba's reference counting, which the loop
    runs without (:func:`cablerobot.core.integrator.closed_loop_steps`).
    """
    lo = np.inf
    for i in range(x.shape[0]):
        if np.isnan(x[i]):
            return np.nan
        lo = min(lo, x[i])
    return lo
