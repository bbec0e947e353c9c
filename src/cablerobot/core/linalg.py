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
    m = A.shape[0]
    M = A.copy()
    x = b.copy()
    scale = 0.0
    for i in range(m):
        for j in range(m):
            if abs(M[i, j]) > scale:
                scale = abs(M[i, j])
    if scale == 0.0 or not np.isfinite(scale):
        return x, False
    tol = 1e-12 * scale
    for k in range(m):
        p = k
        big = abs(M[k, k])
        for i in range(k + 1, m):
            if abs(M[i, k]) > big:
                big = abs(M[i, k])
                p = i
        if big <= tol:
            return x, False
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
    return x, True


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
def cross(a, b):
    """Cross product of two 3-vectors."""
    c = np.empty(3)
    c[0] = a[1] * b[2] - a[2] * b[1]
    c[1] = a[2] * b[0] - a[0] * b[2]
    c[2] = a[0] * b[1] - a[1] * b[0]
    return c
