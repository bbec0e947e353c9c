"""Bounded least squares: the quadratic ``(x − x₀)ᵀ H (x − x₀)`` minimised over a box.

The tension distributions with limits (:mod:`cablerobot.core.tension_distribution`) and the
give-way's passes in the tensions (:mod:`cablerobot.core.penalty_rows`) solve these, the
give-way at control rate: :func:`box_lsq_into` allocates nothing.
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from .linalg import solve_leading_into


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
    x, fixed, g = bw.x, bw.fixed, bw.g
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
    # after a full step the free variables are at their minimiser: solving again would give
    # a step of round-off, which for an ill-conditioned H (the give-way's, ~1e7) exceeds any
    # fixed tolerance and would be taken, again and again, until the limit
    at_min = False
    for _ in range(4 * n):
        for i in range(n):
            s = 0.0
            for j in range(n):
                s += H[i, j] * (x[j] - x0[j])
            g[i] = s
        big_g = 0.0
        for i in range(n):
            big_g = max(big_g, abs(g[i]))
        if not at_min:
            ok, moved, full = free_step_into(H, g, lb, ub, bw, n)
            if not ok:
                return False
            if moved:
                at_min = full
                continue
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
        at_min = False
    return False


@njit(cache=True, inline="always")
def free_step_into(H, g, lb, ub, bw, n):
    """One step of :func:`box_lsq_into` over its free variables (those not in ``bw.fixed``),
    with ``g`` the gradient at ``bw.x``: the Newton step of the free variables' problem
    (``bw.p``), cut at the first bound it meets, which is then fixed.

    Returns ``ok, moved, full``: ``ok`` False where the free variables' block of ``H`` is
    singular; ``moved`` False where the step is round-off (the free variables are at their
    minimiser: ``bw.x`` and ``bw.fixed`` are left as they were); ``full`` where the whole step
    was taken (no bound met).
    """
    x, fixed, p, free = bw.x, bw.fixed, bw.p, bw.free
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
            return False, False, False
        for a in range(nf):
            p[free[a]] = pf[a]
    step = 0.0
    big_x = 0.0
    for i in range(n):
        step = max(step, abs(p[i]))
        big_x = max(big_x, abs(x[i]))
    if not step > 1e-12 * (1.0 + big_x):
        return True, False, False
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
    if block < 0:
        return True, True, True
    x[block] = lb[block] if p[block] < 0.0 else ub[block]
    fixed[block] = True
    return True, True, False
