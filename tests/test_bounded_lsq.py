"""The bounded least squares of core.bounded_lsq, against scipy's ``lsq_linear``."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import lsq_linear

from cablerobot.core.bounded_lsq import box_lsq, box_lsq_into, box_work, lower_bounded_lsq


@given(st.integers(0, 10_000))
def test_lower_bounded_lsq_matches_scipy(seed):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(6, 6)) + 3 * np.eye(6)
    x0 = rng.normal(size=6)
    lb = rng.normal(size=6) * 0.5
    x, ok = lower_bounded_lsq(A.T @ A, x0, lb)
    ref = lsq_linear(A, A @ x0, bounds=(lb, np.inf), tol=1e-12).x
    assert ok and np.all(x >= lb)
    np.testing.assert_allclose(x, ref, atol=1e-7)


def test_box_lsq_into_reuses_its_buffers_without_carrying_state():
    # one BoxWork serves problem after problem (the give-way's passes): each answer must be
    # the fresh solver's, bit for bit, whatever the previous problem left in the buffers
    rng = np.random.default_rng(3)
    bw = box_work(6)
    fixed_seen = 0
    for _ in range(40):
        A = rng.normal(size=(6, 6)) + 2 * np.eye(6)
        H = A.T @ A
        x0 = rng.normal(size=6)
        lb = rng.normal(size=6) * 0.5
        ub = lb + rng.uniform(0.1, 2.0, size=6)
        ok = box_lsq_into(H, x0, lb, ub, bw)
        x, ok_fresh = box_lsq(H, x0, lb, ub)
        assert ok == ok_fresh
        np.testing.assert_array_equal(bw.x, x)
        fixed_seen += int(np.sum(bw.fixed))
    assert fixed_seen > 0  # the draws did bind bounds, so the reset of the set was exercised


def test_box_lsq_matches_scipy():
    rng = np.random.default_rng(2)
    for _ in range(50):
        M = rng.normal(size=(7, 5))
        y = rng.normal(size=7) * 3
        lb, ub = -np.abs(rng.normal(size=5)), np.abs(rng.normal(size=5))
        H = M.T @ M
        x0 = np.linalg.solve(H, M.T @ y)
        x, ok = box_lsq(H, x0, lb, ub)
        ref = lsq_linear(M, y, bounds=(lb, ub), tol=1e-12)
        assert ok
        np.testing.assert_allclose(x, ref.x, atol=1e-7)


@given(st.integers(0, 10_000))
@settings(max_examples=60, deadline=None)
def test_an_ill_conditioned_problem_is_solved_too(seed):
    # the give-way's normal matrices: a small metric plus a few rows of weight 1e4 (condition
    # ~2e7 here, 1e7 in the give-way's case that showed it). A solve of the free variables'
    # problem there leaves a round-off step of ~1e-10, which no fixed tolerance tells from a
    # real one: taken again and again, it used up the iteration limit before the bounds'
    # multipliers were ever checked (in a quarter of these draws)
    rng = np.random.default_rng(seed)
    B = 0.03 * (rng.normal(size=(6, 6)) + 2 * np.eye(6))
    rows = rng.normal(size=(rng.integers(2, 6), 6))
    H = B.T @ B + 1e4 * rows.T @ rows
    x0 = rng.normal(scale=10.0, size=6)
    lb = x0 + rng.normal(scale=10.0, size=6)  # about half of the bounds bind
    x, ok = box_lsq(H, x0, lb, np.full(6, np.inf))
    A = np.linalg.cholesky(H).T  # (x − x0)ᵀ H (x − x0) = ‖A (x − x0)‖²
    ref = lsq_linear(A, A @ x0, bounds=(lb, np.inf), tol=1e-14, method="bvls").x
    # the cost as the squared norm: the quadratic form's terms (H ~1e5 times steps of ~30)
    # cancel to ~1e-8 of the cost, above the tolerance below (seed 274 fell there, with the
    # two points' costs 3e-14 apart as the squared norm; over 3000 draws the quadratic form
    # failed 12, the norm none)
    cost = lambda z: float(np.sum((A @ (z - x0)) ** 2))  # noqa: E731
    assert ok and np.all(x >= lb)
    assert cost(x) <= cost(ref) * (1 + 1e-9) + 1e-9
