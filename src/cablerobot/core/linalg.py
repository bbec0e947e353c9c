"""Small dense solves for the hot loop, with a status flag instead of an exception.

``numpy.linalg.solve`` inside numba raises on a singular matrix, which would abort a compiled
simulation loop with no record of where it failed; these return ``ok = False`` instead.
"""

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
    in the same order: the same bits); its one other caller, the penalty passes
    (:func:`cablerobot.core.penalty_rows.damped_passes_into`, a call since its inlining cost
    compile time), passes ``m`` at run time."""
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
