"""Rows ``G_j·y ≤ s_j`` as one-sided penalties, and the damped passes that minimise them.

The give-way (:mod:`cablerobot.core.give_way`) keeps limits on the command, the guarded law's
approach bounds and the barrier filter's rows, as penalties ``w_j max(0, G_j·y − s_j)²``
rather than constraints, and solves one problem in two spaces: in the command itself (its
shortcut, no tension floor; most calls of the barrier filter) and in the tensions, with the
floor as a lower bound. Both are the problem of :func:`damped_passes_into`, solved here once.
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from .bounded_lsq import BoxWork, box_lsq_into, box_work
from .linalg import cholesky_solve_sized_into, solve_leading_into


class PenaltyWork(NamedTuple):
    """Buffers of :func:`damped_passes_into` for ``m`` unknowns and up to ``k`` rows
    (:func:`penalty_work`)."""

    H: np.ndarray  #: (m, m) the normal matrix of a pass
    f: np.ndarray  #: (m,) its right-hand side
    y: np.ndarray  #: (m,) a pass's answer; the minimiser on return
    x: np.ndarray  #: (m,) the point the damped passes have reached
    crossed: np.ndarray  #: (k,) bool, the rows a pass penalises
    warm: np.ndarray  #: (k,) bool, the rows the last answer penalised (the warm start)
    L: np.ndarray  #: (m, m) factor / elimination scratch
    y0: np.ndarray  #: (m,) a bounded pass's minimiser before the bounds
    box: BoxWork  #: a bounded pass's scratch (of size 0 where no pass is bounded)


@njit(cache=True)
def penalty_work(m, k, bounded=True):
    """A :class:`PenaltyWork` for ``m`` unknowns and up to ``k`` rows; its box scratch is
    empty unless the problems it serves are ``bounded``."""
    return PenaltyWork(np.empty((m, m)), np.empty(m), np.empty(m), np.empty(m),
                       np.zeros(k, np.bool_), np.zeros(k, np.bool_), np.empty((m, m)),
                       np.empty(m), box_work(m if bounded else 0))  # fmt: skip


@njit(cache=True, inline="always")
def row_broken(G, j, y, s):
    """True if ``y`` breaks row ``j``, ``G_j·y ≤ s_j``, beyond round-off."""
    e = 0.0
    for k in range(y.shape[0]):
        e += G[j, k] * y[k]
    return e > s[j] + 1e-9 * (1.0 + abs(s[j]))


@njit(cache=True, inline="always")
def recross(G, y, s, n_rows, crossed):
    """Set ``crossed[j]`` to whether ``y`` breaks row ``j`` (``j < n_rows``); returns whether
    that set changed (a pass of :func:`damped_passes_into` has converged when not)."""
    changed = False
    for j in range(n_rows):
        now = row_broken(G, j, y, s)
        if now != crossed[j]:
            crossed[j] = now
            changed = True
    return changed


@njit(cache=True, _nrt=False)
def breaks_rows(y, G, s, weights, n_rows, min_weight):
    """True if ``y`` breaks a row ``G_j·y ≤ s_j`` (``j < n_rows``) of weight ≥
    ``min_weight``, beyond round-off."""
    for j in range(n_rows):
        if weights[j] >= min_weight and row_broken(G, j, y, s):
            return True
    return False


#: Armijo's sufficient-decrease fraction for the damped passes of :func:`damped_passes_into`
ARMIJO = 1e-4
#: most step halvings in one damped pass
MAX_HALVINGS = 40


@njit(cache=True, _nrt=False)
def damped_passes_into(A, c, G, s, weights, n_rows, lb, ub, bounded, warm_start, m, pw):
    """Minimise the penalised quadratic

        F(y) = (y − c)ᵀ A (y − c) + Σ_{j < n_rows} w_j max(0, G_j·y − s_j)²

    over ``y`` (``m`` unknowns; where ``bounded``, over the box ``lb ≤ y ≤ ub``) into
    ``pw.y``; returns ``ok`` (False where a normal matrix is singular).

    A pass minimises the quadratic ``F_S`` that penalises a set ``S`` of rows (those taken as
    broken; the others taken as kept): unbounded, by the ``m × m`` normal equations
    ``(A + Σ_S w_j G_jᵀ G_j) y = A c + Σ_S w_j s_j G_jᵀ`` (Cholesky); bounded, by the bounded
    least squares of that quadratic (:func:`cablerobot.core.bounded_lsq.box_lsq_into`). Where the
    rows that answer breaks are ``S`` again, it is the minimiser of ``F`` (convex and, with
    ``A`` positive definite, strictly: the one such fixed point, up to rows within round-off of
    their bound).

    The passes are a semismooth Newton method, damped. They start from ``c`` (where
    ``bounded`` and ``c`` lies outside the box, from the pass with no row penalised) and the
    rows it breaks. A pass's answer ``y`` is taken where it lowers ``F`` enough (Armijo's rule
    on the slope of ``F_S`` at the point ``x`` reached), else the step from ``x`` towards it
    is halved until it does; the next set is the rows that the point taken breaks. Both ends
    keep the bounds, so every point of the segment does. Undamped (every answer taken), the
    passes can cycle among a few sets and end anywhere: in random problems of 12 rows they
    ended at up to thousands of times the minimum. Where every answer is taken the two are the
    same passes, bit for bit. After ``2 n_rows + 1`` passes the point reached is returned
    (``F`` never rises along them).

    Where ``warm_start``, the first pass takes the set of the last answer (``pw.warm``; at
    consecutive control steps it rarely changes, and one pass then suffices); the set of each
    answer is kept there for the next call.

    Parameters
    ----------
    A : ndarray, shape (m, m)
        Symmetric positive-definite metric.
    c : ndarray, shape (m,)
        The point wanted (``F``'s minimiser without rows).
    G : ndarray, shape (k, m)
    s : ndarray, shape (k,)
        Rows ``G_j·y ≤ s_j``; only the first ``n_rows`` are used.
    weights : ndarray, shape (k,)
        Each row's penalty weight.
    lb, ub : ndarray, shape (m,)
        The box (read only where ``bounded``).
    bounded, warm_start : bool
    m : int
        ``c``'s size.
    pw : PenaltyWork
    """
    y, x, crossed, warm = pw.y, pw.x, pw.crossed, pw.warm
    if warm_start:
        for j in range(n_rows, warm.shape[0]):
            warm[j] = False  # rows past n_rows are not in this problem
        any_warm = False
        for j in range(n_rows):
            crossed[j] = warm[j]
            any_warm = any_warm or warm[j]
        if any_warm:
            ok = penalty_pass_into(A, c, G, s, weights, n_rows, lb, ub, bounded, m, pw)
            if ok and not recross(G, y, s, n_rows, crossed):
                return True  # the set repeated: warm holds it already
    inside = True
    if bounded:
        for a in range(m):
            inside = inside and lb[a] <= c[a] <= ub[a]
    passes = 2 * n_rows + 1
    converged = False
    if inside:
        for a in range(m):
            x[a] = c[a]
        for j in range(n_rows):
            crossed[j] = row_broken(G, j, c, s)
        ok = True
    else:
        for j in range(n_rows):
            crossed[j] = False
        ok = penalty_pass_into(A, c, G, s, weights, n_rows, lb, ub, bounded, m, pw)
        if ok:
            for a in range(m):
                x[a] = y[a]
            converged = not recross(G, y, s, n_rows, crossed)
        else:
            passes = 0
    if converged:
        passes = 0
    fx = penalised_cost(x, x, 0.0, c, A, G, s, weights, n_rows, m) if passes > 0 else 0.0
    for _ in range(passes):
        ok = penalty_pass_into(A, c, G, s, weights, n_rows, lb, ub, bounded, m, pw)
        if not ok:
            break
        # the slope at x along y − x of the pass's quadratic (F's own where its set is the
        # one x breaks, as it is here)
        slope = model_slope(x, y, c, A, G, s, weights, n_rows, crossed, m)
        if not recross(G, y, s, n_rows, crossed):
            converged = True
            break
        if not slope < 0.0:
            break  # x is the pass's minimiser to round-off: no descent left
        fy = penalised_cost(x, y, 1.0, c, A, G, s, weights, n_rows, m)
        if fy <= fx + ARMIJO * slope:
            for a in range(m):
                x[a] = y[a]
            fx = fy
            continue
        t = 0.5
        for _ in range(MAX_HALVINGS):
            ft = penalised_cost(x, y, t, c, A, G, s, weights, n_rows, m)
            if ft <= fx + ARMIJO * t * slope:
                break
            t *= 0.5
        for a in range(m):
            x[a] += t * (y[a] - x[a])
        fx = penalised_cost(x, x, 0.0, c, A, G, s, weights, n_rows, m)
        for j in range(n_rows):
            crossed[j] = row_broken(G, j, x, s)
    if ok and not converged:
        for a in range(m):
            y[a] = x[a]
        for j in range(n_rows):
            crossed[j] = row_broken(G, j, y, s)
    if warm_start:
        for j in range(n_rows):
            warm[j] = ok and crossed[j]
    return ok


@njit(cache=True, inline="always")
def penalised_cost(x, y, t, c, A, G, s, weights, n_rows, m):
    """``F(x + t (y − x))`` of :func:`damped_passes_into` (no point is stored)."""
    cost = 0.0
    for a in range(m):
        ea = x[a] + t * (y[a] - x[a]) - c[a]
        for b in range(m):
            cost += ea * A[a, b] * (x[b] + t * (y[b] - x[b]) - c[b])
    for j in range(n_rows):
        r = -s[j]
        for a in range(m):
            r += G[j, a] * (x[a] + t * (y[a] - x[a]))
        if r > 0.0:
            cost += weights[j] * r * r
    return cost


@njit(cache=True, inline="always")
def model_slope(x, y, c, A, G, s, weights, n_rows, crossed, m):
    """The slope at ``x`` along ``y − x`` of the quadratic that penalises the rows of
    ``crossed``: ``2 [(x − c)ᵀ A + Σ_crossed w_j (G_j·x − s_j) G_j]·(y − x)``."""
    g = 0.0
    for a in range(m):
        pa = y[a] - x[a]
        for b in range(m):
            g += (x[b] - c[b]) * A[b, a] * pa
    for j in range(n_rows):
        if crossed[j]:
            r = -s[j]
            gp = 0.0
            for a in range(m):
                r += G[j, a] * x[a]
                gp += G[j, a] * (y[a] - x[a])
            g += weights[j] * r * gp
    return 2.0 * g


@njit(cache=True, inline="always")
def penalty_pass_into(A, c, G, s, weights, n_rows, lb, ub, bounded, m, pw):
    """One pass of :func:`damped_passes_into`: ``pw.y`` minimises the quadratic with the rows
    of ``pw.crossed`` penalised (within the box where ``bounded``); returns ``ok``."""
    H, f, crossed = pw.H, pw.f, pw.crossed
    for a in range(m):
        acc = 0.0
        for b in range(m):
            H[a, b] = A[a, b]
            acc += A[a, b] * c[b]
        f[a] = acc
    for j in range(n_rows):
        if crossed[j]:
            w = weights[j]
            for a in range(m):
                wa = w * G[j, a]
                f[a] += wa * s[j]
                for b in range(m):
                    H[a, b] += wa * G[j, b]
    if not bounded:
        return cholesky_solve_sized_into(H, f, pw.y, pw.L, m)
    if not solve_leading_into(H, f, pw.y0, pw.L, m):
        return False
    box_lsq_into(H, pw.y0, lb, ub, pw.box)  # within the box even where not converged
    for a in range(m):
        pw.y[a] = pw.box.x[a]
    return True
