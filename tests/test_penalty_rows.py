"""The penalised command of core.penalty_rows: its answer, cold and warm-started."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize

import cablerobot as cr
from cablerobot.core.control import feedback_linearization
from cablerobot.core.give_way import give_way, give_way_work
from cablerobot.core.kinematics import cable_state
from cablerobot.core.penalty_rows import penalty_passes_into, row_broken
from cablerobot.core.tension_distribution import METHOD_CLOSED_FORM, Distribution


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


def _solve(u, W, E, bound, weights, warm=None):
    """``penalty_passes_into`` with ``warm`` as the last call's set; returns v and the set."""
    k = len(bound)
    gw = give_way_work(6, k)
    if warm is not None:
        gw.warm[:] = warm
    assert penalty_passes_into(u, W, E, bound, weights, k, gw)
    return gw.v.copy(), gw.warm.copy()


@given(st.integers(0, 10_000), st.integers(0, 2**12 - 1))
@settings(max_examples=60, deadline=None)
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
    assert c <= c_ref + 1e-9 * c_ref


def test_the_last_answer_carries_over_to_a_nearby_command():
    # consecutive control steps: the set found for u serves u + a small change, and the
    # answer is again the cold start's of that command
    u, W, E, bound, weights = _problem(7)
    k = len(bound)
    gw = give_way_work(6, k)
    assert penalty_passes_into(u, W, E, bound, weights, k, gw)
    first = gw.warm.copy()
    assert first.any()
    u2 = u + 1e-3
    assert penalty_passes_into(u2, W, E, bound, weights, k, gw)
    v_cold, set_cold = _solve(u2, W, E, bound, weights)
    np.testing.assert_allclose(gw.v, v_cold, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(gw.warm, set_cold)


def test_fewer_rows_than_the_last_call_forget_the_others():
    # rows past n_bound are not part of the problem: they are left out of the answer and
    # cleared from the set kept
    u, W, E, bound, weights = _problem(3)
    k = len(bound)
    gw = give_way_work(6, k)
    gw.warm[:] = True
    assert penalty_passes_into(u, W, E, bound, weights, 4, gw)
    v_cold, _ = _solve(u, W, E[:4], bound[:4], weights[:4])
    np.testing.assert_allclose(gw.v, v_cold, rtol=1e-9, atol=1e-9)
    assert not gw.warm[4:].any()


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


@pytest.mark.xfail(strict=True, raises=AssertionError,
                   reason="give_way_general_into's passes in the tensions are still undamped: "
                   "in 7 of 300 such random problems they cycle")  # fmt: skip
def test_the_tension_space_passes_do_not_cycle_either():
    # the same problem through the give-way's general part (the closed-form distribution with
    # limits far away takes it; a floor far below every tension leaves the rows alone): a
    # known defect, kept as a test that will pass once those passes are damped too
    u, W, E, bound, weights = _problem(164)
    model = cr.load_robot("icasbot").model(1.0)
    wide = model._replace(t_min=np.full(6, -1e6), t_max=np.full(6, 1e6))
    closed = Distribution(METHOD_CLOSED_FORM, np.zeros(6))
    X, Xd = np.array([0.0, 0.0, 0.35, 0, 0, 0]), np.zeros(6)
    _, S, bias = cable_state(X, Xd, model.anchors, model.attachments)
    T_u, tau_u, ok, res_u = feedback_linearization(X, Xd, u, wide, closed)
    assert ok
    v = give_way(X, Xd, u, T_u, tau_u, res_u, wide, closed, -1e5, W, E, bound, weights,
                 len(bound), S, bias)[0]  # fmt: skip
    v_min, _ = _solve(u, W, E, bound, weights)
    c, c_min = _cost(v, u, W, E, bound, weights), _cost(v_min, u, W, E, bound, weights)
    assert c <= c_min * (1 + 1e-6)
