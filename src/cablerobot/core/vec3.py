"""Small 3-vectors as tuples of floats, for the per-sample work of the avoidance laws.

numba keeps a tuple of three floats in registers, where a 3-element array would be a heap
allocation; the avoidance laws run at every control step and allocate nothing on their path.
Each function accepts tuples or 1-D arrays of length 3 and returns a tuple.
"""

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def vec(a):
    """``(a[0], a[1], a[2])``."""
    return (a[0], a[1], a[2])


@njit(cache=True, inline="always")
def sub(a, b):
    """``a − b``."""
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@njit(cache=True, inline="always")
def axpy(a, x, y):
    """``a·x + y``."""
    return (a * x[0] + y[0], a * x[1] + y[1], a * x[2] + y[2])


@njit(cache=True, inline="always")
def scale(a, x):
    """``a·x``."""
    return (a * x[0], a * x[1], a * x[2])


@njit(cache=True, inline="always")
def dot(a, b):
    """``a·b``."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True, inline="always")
def norm(v):
    """``‖v‖``."""
    return np.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])


@njit(cache=True, inline="always")
def cross(a, b):
    """``a × b``."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@njit(cache=True, _nrt=False)
def unit(v):
    """``v / ‖v‖`` for ``v ≠ 0``, scaled first so that tiny vectors do not lose precision."""
    s = max(abs(v[0]), abs(v[1]), abs(v[2]))
    w = (v[0] / s, v[1] / s, v[2] / s)
    n = norm(w)
    return (w[0] / n, w[1] / n, w[2] / n)
