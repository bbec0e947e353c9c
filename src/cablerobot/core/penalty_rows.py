"""Rows ``E_j·v ≤ bound_j`` on a command as one-sided penalties, and the penalised command.

The give-way (:mod:`cablerobot.core.give_way`) keeps limits on the command, the guarded law's
approach bounds and the barrier filter's rows, as penalties ``w_j max(0, E_j·v − bound_j)²``
rather than constraints. The functions here test rows and solve that penalised problem in the
command itself (no tension floor), the part of the give-way that the barrier filter needs at
most control steps.
"""

from numba import njit

from .linalg import cholesky_solve_sized_into


@njit(cache=True, inline="always")
def row_broken(E, j, x, bound):
    """True if ``x`` breaks row ``j``, ``E_j·x ≤ bound_j``, beyond round-off."""
    e = 0.0
    for k in range(6):
        e += E[j, k] * x[k]
    return e > bound[j] + 1e-9 * (1.0 + abs(bound[j]))


@njit(cache=True, inline="always")
def recross(E, x, bound, n_bound, crossed):
    """Set ``crossed[j]`` to whether ``x`` breaks row ``j`` (``j < n_bound``); returns whether
    that set changed (a pass of the give-way's penalty iteration has converged when not)."""
    changed = False
    for j in range(n_bound):
        now = row_broken(E, j, x, bound)
        if now != crossed[j]:
            crossed[j] = now
            changed = True
    return changed


@njit(cache=True, _nrt=False)
def breaks_rows(u, E, bound, weights, n_bound, min_weight):
    """True if ``u`` breaks a row ``E_j·u ≤ bound_j`` (``j < n_bound``) of weight ≥
    ``min_weight``, beyond round-off."""
    for j in range(n_bound):
        if weights[j] >= min_weight and row_broken(E, j, u, bound):
            return True
    return False


#: Armijo's sufficient-decrease fraction for the damped passes of :func:`penalty_passes_into`
ARMIJO = 1e-4
#: most step halvings in one damped pass
MAX_HALVINGS = 40


@njit(cache=True, inline="always")
def penalty_passes_into(u, W, E, bound, weights, n_bound, gw):
    """The penalised problem of :func:`cablerobot.core.give_way.tension_feasible_command`
    without the tension floor, solved in the command: ``gw.v`` minimises

        f(v) = (v − u)ᵀ W (v − u) + Σ_j w_j max(0, E_j·v − bound_j)²;

    returns ``ok`` (False where a normal matrix is singular).

    A pass solves the 6 × 6 normal equations ``(W + Σ_S w_j E_jᵀ E_j) v = W u + Σ_S w_j
    E_jᵀ bound_j`` of a set ``S`` of penalised rows (the minimiser of ``f`` with the rows of
    ``S`` taken as broken and the others as kept). Where the rows that answer breaks are ``S``
    again, it is the minimiser of ``f`` (strictly convex: the one such fixed point, up to rows
    within round-off of their bound).

    The first pass takes the set of this function's last answer (``gw.warm``): at consecutive
    control steps it rarely changes, and one pass then suffices. Otherwise the passes start
    from ``u`` and the rows it breaks (a semismooth Newton method on ``f``): each pass's
    answer is taken where it lowers ``f`` enough (Armijo's rule), else the step towards it
    is halved until it does, and the next set is the rows that the point taken breaks. The
    undamped passes (every answer taken) can cycle among a few sets and end anywhere: in a
    random problem of 12 rows they ended at a cost 560 times the minimum. Where every answer
    is taken, the two are the same passes. After ``2 n_bound + 1`` passes the last point
    taken is returned (``f`` never rises from ``u``'s). Where the floor turns out not to bind,
    this is the whole give-way, with no tension map to build.
    """
    H, f, v, x, crossed, warm = gw.Hv, gw.fv, gw.v, gw.iterate, gw.crossed, gw.warm
    for j in range(n_bound, warm.shape[0]):
        warm[j] = False  # rows past n_bound are not in this problem
    any_warm = False
    for j in range(n_bound):
        crossed[j] = warm[j]
        any_warm = any_warm or warm[j]
    if any_warm:
        ok = penalty_pass_into(u, W, E, bound, weights, n_bound, H, f, v, crossed, gw.luv)
        if ok and not recross(E, v, bound, n_bound, crossed):
            return True  # the set repeated: warm holds it already
    for k in range(6):
        x[k] = u[k]
    fx = penalised_cost(x, x, 0.0, u, W, E, bound, weights, n_bound)
    for j in range(n_bound):
        crossed[j] = row_broken(E, j, u, bound)
    ok = True
    converged = False
    for _ in range(2 * n_bound + 1):
        ok = penalty_pass_into(u, W, E, bound, weights, n_bound, H, f, v, crossed, gw.luv)
        if not ok:
            break
        # the slope at x along v − x of the pass's model (f's own where the model's set is
        # the one x breaks, as it is here)
        slope = model_slope(x, v, u, W, E, bound, weights, n_bound, crossed)
        if not recross(E, v, bound, n_bound, crossed):
            converged = True
            break
        if not slope < 0.0:
            break  # x is the model's minimiser to round-off: no descent left
        fv = penalised_cost(x, v, 1.0, u, W, E, bound, weights, n_bound)
        if fv <= fx + ARMIJO * slope:
            for k in range(6):
                x[k] = v[k]
            fx = fv
            continue
        t = 0.5
        for _ in range(MAX_HALVINGS):
            ft = penalised_cost(x, v, t, u, W, E, bound, weights, n_bound)
            if ft <= fx + ARMIJO * t * slope:
                break
            t *= 0.5
        for k in range(6):
            x[k] += t * (v[k] - x[k])
        fx = penalised_cost(x, x, 0.0, u, W, E, bound, weights, n_bound)
        for j in range(n_bound):
            crossed[j] = row_broken(E, j, x, bound)
    if ok and not converged:
        for k in range(6):
            v[k] = x[k]
        for j in range(n_bound):
            crossed[j] = row_broken(E, j, v, bound)
    for j in range(n_bound):
        warm[j] = ok and crossed[j]
    return ok


@njit(cache=True, inline="always")
def penalised_cost(x, v, t, u, W, E, bound, weights, n_bound):
    """``f(x + t (v − x))`` of :func:`penalty_passes_into` (no point is stored)."""
    c = 0.0
    for a in range(6):
        ea = x[a] + t * (v[a] - x[a]) - u[a]
        for b in range(6):
            c += ea * W[a, b] * (x[b] + t * (v[b] - x[b]) - u[b])
    for j in range(n_bound):
        r = -bound[j]
        for a in range(6):
            r += E[j, a] * (x[a] + t * (v[a] - x[a]))
        if r > 0.0:
            c += weights[j] * r * r
    return c


@njit(cache=True, inline="always")
def model_slope(x, v, u, W, E, bound, weights, n_bound, crossed):
    """The slope at ``x`` along ``v − x`` of the quadratic that penalises the rows of
    ``crossed``: ``2 [(x − u)ᵀ W + Σ_crossed w_j (E_j·x − bound_j) E_j]·(v − x)``."""
    g = 0.0
    for a in range(6):
        pa = v[a] - x[a]
        for b in range(6):
            g += (x[b] - u[b]) * W[b, a] * pa
    for j in range(n_bound):
        if crossed[j]:
            r = -bound[j]
            ep = 0.0
            for a in range(6):
                r += E[j, a] * x[a]
                ep += E[j, a] * (v[a] - x[a])
            g += weights[j] * r * ep
    return 2.0 * g


@njit(cache=True, inline="always")
def penalty_pass_into(u, W, E, bound, weights, n_bound, H, f, v, crossed, L):
    """One pass of :func:`penalty_passes_into`: ``v`` solves the normal equations with the
    rows of ``crossed`` penalised; returns ``ok``."""
    for a in range(6):
        s = 0.0
        for b in range(6):
            H[a, b] = W[a, b]
            s += W[a, b] * u[b]
        f[a] = s
    for j in range(n_bound):
        if crossed[j]:
            w = weights[j]
            for a in range(6):
                wa = w * E[j, a]
                f[a] += wa * bound[j]
                for b in range(6):
                    H[a, b] += wa * E[j, b]
    return cholesky_solve_sized_into(H, f, v, L, 6)
