"""The damped penalty passes of core.penalty_rows: in the command, cold and warm-started, and
in the tensions (the give-way's general part, bounded by the floor)."""

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize

import cablerobot as cr
from cablerobot.core.control import feedback_linearization
from cablerobot.core.give_way import give_way
from cablerobot.core.kinematics import cable_state
from cablerobot.core.penalty_rows import damped_passes_into, penalty_work, row_broken
from cablerobot.core.tension_distribution import METHOD_CLOSED_FORM, METHOD_EXACT, Distribution


def _problem(seed, k=12):
    """A wanted command ``u``, a diagonal metric and ``k`` rows of mixed weights (the barrier
    filter's 1e4 and the guarded law's 10), a few of which ``u`` breaks."""
    rng = np.random.default_rng(seed)
    u = rng.normal(scale=5.0, size=6)
    W = np.diag(rng.uniform(0.5, 10.0, 6))
    E = rng.normal(size=(k, 6))
    bound = E @ u + rng.normal(scale=3.0, size=k)  # rows both kept and broken by u
    weights = np.where(rng.random(k) < 0.5, 1.0e4, 10.0)
    return u, W, E, bound, weights


def _cost(v, u, W, E, bound, weights):
    e = v - u
    return e @ W @ e + np.sum(weights * np.maximum(0.0, E @ v - bound) ** 2)


def _passes(u, W, E, bound, weights, n_rows, pw):
    """The give-way's shortcut problem: the command, unbounded, warm-started from ``pw``."""
    box = np.empty(6)  # not read: unbounded
    return damped_passes_into(W, u, E, bound, weights, n_rows, box, box, False, True, 6, pw)


def _cost_gradient(v, u, W, E, bound, weights):
    return 2.0 * (W @ (v - u)) + 2.0 * E.T @ (weights * np.maximum(0.0, E @ v - bound))


def _solve(u, W, E, bound, weights, warm=None):
    """:func:`_passes` with ``warm`` as the last call's set; returns v and the set."""
    k = len(bound)
    pw = penalty_work(6, k)
    if warm is not None:
        pw.warm[:] = warm
    assert _passes(u, W, E, bound, weights, k, pw)
    return pw.y.copy(), pw.warm.copy()


@given(st.integers(0, 10_000), st.integers(0, 2**12 - 1))
@settings(max_examples=60, deadline=None)
@example(2334, 0)  # u keeps every row: the optimal cost is 0
def test_a_warm_start_from_any_set_gives_the_cold_answer(seed, mask):
    # the set of the last call is only a first guess: from any set of rows (bits of mask),
    # the answer is the cold start's, the minimiser of the penalised cost (scipy's, from u,
    # is no better), and the set kept for the next call is the rows that answer breaks
    u, W, E, bound, weights = _problem(seed)
    warm = np.array([(mask >> j) & 1 == 1 for j in range(len(bound))])
    v_cold, set_cold = _solve(u, W, E, bound, weights)
    v_warm, set_warm = _solve(u, W, E, bound, weights, warm)
    np.testing.assert_allclose(v_warm, v_cold, rtol=1e-9, atol=1e-9)
    broken = np.array([row_broken(E, j, v_warm, bound) for j in range(len(bound))])
    np.testing.assert_array_equal(set_warm, broken)
    np.testing.assert_array_equal(set_cold, set_warm)
    ref = minimize(_cost, u, args=(u, W, E, bound, weights), method="BFGS",
                   options={"gtol": 1e-10}).x  # fmt: skip
    c, c_ref = _cost(v_warm, u, W, E, bound, weights), _cost(ref, u, W, E, bound, weights)
    # where u keeps every row the minimum is 0 and the answer is u to the last bit (cost
    # ~1e-29); the absolute term is round-off, far below any cost a broken row gives
    assert c <= c_ref + 1e-9 * c_ref + 1e-20


def test_the_last_answer_carries_over_to_a_nearby_command():
    # consecutive control steps: the set found for u serves u + a small change, and the
    # answer is again the cold start's of that command
    u, W, E, bound, weights = _problem(7)
    k = len(bound)
    pw = penalty_work(6, k)
    assert _passes(u, W, E, bound, weights, k, pw)
    first = pw.warm.copy()
    assert first.any()
    u2 = u + 1e-3
    assert _passes(u2, W, E, bound, weights, k, pw)
    v_cold, set_cold = _solve(u2, W, E, bound, weights)
    np.testing.assert_allclose(pw.y, v_cold, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(pw.warm, set_cold)


def test_fewer_rows_than_the_last_call_forget_the_others():
    # rows past n_bound are not part of the problem: they are left out of the answer and
    # cleared from the set kept
    u, W, E, bound, weights = _problem(3)
    k = len(bound)
    pw = penalty_work(6, k)
    pw.warm[:] = True
    assert _passes(u, W, E, bound, weights, 4, pw)
    v_cold, _ = _solve(u, W, E[:4], bound[:4], weights[:4])
    np.testing.assert_allclose(pw.y, v_cold, rtol=1e-9, atol=1e-9)
    assert not pw.warm[4:].any()


def _undamped_sets(u, W, E, bound, weights):
    """The sets of the undamped passes (every answer taken), from the rows ``u`` breaks, for
    ``2 k + 1`` passes or until a set repeats at once; returns the sets (as tuples)."""
    tol = 1e-9 * (1.0 + np.abs(bound))
    crossed = E @ u > bound + tol
    sets = [tuple(crossed)]
    for _ in range(2 * len(bound) + 1):
        S = crossed
        H = W + (E[S].T * weights[S]) @ E[S]
        v = np.linalg.solve(H, W @ u + E[S].T @ (weights[S] * bound[S]))
        crossed = E @ v > bound + tol
        if (crossed == S).all():
            break
        sets.append(tuple(crossed))
    return sets


def test_the_passes_do_not_cycle_where_undamped_ones_do():
    # seed 164's problem: the undamped passes go round six sets without end and stop at a
    # cost hundreds of times the minimum; the damped ones reach the minimum
    u, W, E, bound, weights = _problem(164)
    sets = _undamped_sets(u, W, E, bound, weights)
    assert len(sets) > 2 * len(bound) and len(set(sets)) <= 8  # a cycle, never settling
    v, _ = _solve(u, W, E, bound, weights)
    ref = minimize(_cost, u, args=(u, W, E, bound, weights), method="BFGS",
                   options={"gtol": 1e-10}).x  # fmt: skip
    c, c_ref = _cost(v, u, W, E, bound, weights), _cost(ref, u, W, E, bound, weights)
    assert c <= c_ref + 1e-9 * c_ref


def _tension_space_answer(seed, floor_quantile=None):
    """Problem ``seed`` through the give-way's general part, which solves it in the tensions.

    Without ``floor_quantile``: the closed-form distribution with limits far away (the
    shortcut is for the exact one) and a floor far below every tension, which leaves the rows
    alone. With it: the exact distribution and a floor at that quantile of ``u``'s tensions,
    which binds. Returns the command, the problem and the affine map ``T(v) = T0 + M v`` of
    the distribution used (built from its own evaluations at ``0`` and the unit commands).
    """
    u, W, E, bound, weights = _problem(seed)
    model = cr.load_robot("icasbot").model(1.0)
    wide = model._replace(t_min=np.full(6, -1e6), t_max=np.full(6, 1e6))
    if floor_quantile is None:
        dist, floor = Distribution(METHOD_CLOSED_FORM, np.zeros(6)), -1e5
    else:
        dist = Distribution(METHOD_EXACT, np.zeros(6))
    X, Xd = np.array([0.0, 0.0, 0.35, 0, 0, 0]), np.zeros(6)
    _, S, bias = cable_state(X, Xd, model.anchors, model.attachments)

    def tensions(v):
        T, _, ok, _ = feedback_linearization(X, Xd, v, wide, dist)
        assert ok
        return T

    T0 = tensions(np.zeros(6))
    M = np.column_stack([tensions(e) - T0 for e in np.eye(6)])
    T_u, tau_u, ok, res_u = feedback_linearization(X, Xd, u, wide, dist)
    assert ok
    if floor_quantile is not None:
        floor = float(np.quantile(T_u, floor_quantile))
    v = give_way(X, Xd, u, T_u, tau_u, res_u, wide, dist, floor, W, E, bound, weights,
                 len(bound), S, bias)[0]  # fmt: skip
    return v, (u, W, E, bound, weights), T0, M, floor


@pytest.mark.parametrize("seed", [164, 279])
def test_the_tension_space_passes_do_not_cycle_either(seed):
    # the two random problems whose passes in the tensions, undamped, cycled and ended at
    # 564 and 3200 times the minimum cost; oracle: scipy's L-BFGS-B on the same cost over
    # the command (no floor here)
    v, problem, *_ = _tension_space_answer(seed)
    ref = minimize(lambda y: _cost(y, *problem), problem[0],
                   jac=lambda y: _cost_gradient(y, *problem), method="L-BFGS-B",
                   options={"ftol": 1e-15, "gtol": 1e-11, "maxiter": 10_000})  # fmt: skip
    c, c_ref = _cost(v, *problem), _cost(ref.x, *problem)
    assert c <= c_ref * (1 + 1e-7) + 1e-9


@given(st.integers(0, 10_000), st.sampled_from([0.3, 0.5, 0.8]))
@settings(max_examples=40, deadline=None)
def test_the_tension_space_passes_reach_the_minimum_with_the_floor_binding(seed, quantile):
    # oracle: scipy's L-BFGS-B on the same cost over the tensions, bounded by the floor,
    # through the distribution's own affine map v(T) = M⁻¹ (T − T0); the give-way keeps the
    # floor and costs no more
    v, problem, T0, M, floor = _tension_space_answer(seed, quantile)
    assert np.all(T0 + M @ v >= floor - 1e-9 * (1.0 + abs(floor)))
    Minv = np.linalg.inv(M)
    start = np.maximum(T0 + M @ problem[0], floor)
    ref = minimize(lambda T: _cost(Minv @ (T - T0), *problem), start,
                   jac=lambda T: Minv.T @ _cost_gradient(Minv @ (T - T0), *problem),
                   method="L-BFGS-B", bounds=[(floor, None)] * 6,
                   options={"ftol": 1e-15, "gtol": 1e-11, "maxiter": 10_000})  # fmt: skip
    c, c_ref = _cost(v, *problem), _cost(Minv @ (ref.x - T0), *problem)
    assert c <= c_ref * (1 + 1e-7) + 1e-9
