"""Feedback linearization, the tension-feasible command and its solver (core.control)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import cablerobot as cr
from cablerobot.core.control import feedback_linearization, tension_feasible_command
from cablerobot.core.linalg import lower_bounded_lsq
from cablerobot.core.tension_distribution import METHOD_EXACT, Distribution

vec = st.tuples(*(st.floats(-1, 1),) * 3).map(np.array)


#: the paper's exact inverse of S_J (ICaSbot has six cables)
EXACT = Distribution(METHOD_EXACT, np.zeros(6))


def _qp_reference(X, Xd, u, model, floor, W, E, b, weight=0.0):
    """SLSQP on ``(v − u)ᵀ W (v − u) + weight Σ max(0, E v − b)²`` with ``T(v) ≥ floor``."""
    from scipy.optimize import minimize

    T = lambda v: feedback_linearization(X, Xd, v, model, EXACT)[0]  # noqa: E731
    cost = lambda v: (v - u) @ W @ (v - u) + weight * np.sum(np.maximum(E @ v - b, 0) ** 2)  # noqa: E731
    cons = [{"type": "ineq", "fun": lambda v: T(v) - floor}]
    res = minimize(cost, np.zeros(6), constraints=cons, method="SLSQP",
                   options={"ftol": 1e-10, "maxiter": 500})  # fmt: skip
    assert res.success
    return res.x


@given(st.integers(0, 10_000))
def test_lower_bounded_lsq_matches_scipy(seed):
    from scipy.optimize import lsq_linear

    rng = np.random.default_rng(seed)
    A = rng.normal(size=(6, 6)) + 3 * np.eye(6)
    x0 = rng.normal(size=6)
    lb = rng.normal(size=6) * 0.5
    x, ok = lower_bounded_lsq(A.T @ A, x0, lb)
    ref = lsq_linear(A, A @ x0, bounds=(lb, np.inf), tol=1e-12).x
    assert ok and np.all(x >= lb)
    np.testing.assert_allclose(x, ref, atol=1e-7)


def test_tension_feasible_command_keeps_the_floor_and_is_the_nearest():
    robot = cr.load_robot("icasbot")
    model = robot.model(1.0)
    X, Xd = np.array([0.05, 0.0, 0.3, 0, 0, 0]), np.zeros(6)
    W = np.diag([1.0, 1, 1, 9, 9, 9])
    # 30 m/s² downward: the cables would have to push
    u = np.array([2.0, 0.0, 30.0, 0, 0, 0])
    assert feedback_linearization(X, Xd, u, model, EXACT)[0].min() < 0
    E, b = np.zeros((1, 6)), np.zeros(1)
    v, T, tau, changed, ok, _ = tension_feasible_command(X, Xd, u, model, EXACT, 1.0, W, E, b, 0)
    assert ok and changed and T.min() == pytest.approx(1.0, abs=1e-9) and T.min() >= 1.0 - 1e-9
    np.testing.assert_allclose(v, _qp_reference(X, Xd, u, model, 1.0, W, E, b), atol=1e-4)
    # the tensions and torques returned are those of the command returned (Eq. (6))
    T2, tau2, _, _ = feedback_linearization(X, Xd, v, model, EXACT)
    np.testing.assert_allclose(T, T2, atol=1e-9)
    np.testing.assert_allclose(tau, tau2, atol=1e-12)
    # a feasible command passes unchanged
    u_ok = np.array([0.0, 0.0, -1.0, 0, 0, 0])
    v, _, _, changed, _, _ = tension_feasible_command(X, Xd, u_ok, model, EXACT, 1.0, W, E, b, 0)
    assert not changed and np.array_equal(v, u_ok)


@given(st.integers(0, 100_000))
def test_tension_feasible_command_always_keeps_the_floor(seed):
    # random poses, rates, wanted accelerations and limits: the command returned never needs a
    # tension below the floor, and is the command whose tensions are returned
    rng = np.random.default_rng(seed)
    model = cr.load_robot("icasbot").model(1.0)
    X = np.array([*rng.uniform(-0.12, 0.12, 2), rng.uniform(0.15, 0.6), *rng.uniform(-0.3, 0.3, 3)])
    Xd = rng.normal(scale=0.5, size=6)
    u = rng.normal(scale=15.0, size=6)
    k = int(rng.integers(0, 4))
    E = np.zeros((4, 6))
    E[:k, :3] = rng.normal(size=(k, 3))
    b = rng.normal(scale=3.0, size=4)
    W = np.diag([1.0, 1, 1, 9, 9, 9])
    v, T, tau, changed, ok, _ = tension_feasible_command(X, Xd, u, model, EXACT, 1.0, W, E, b, k)
    assert ok and np.all(np.isfinite(v))
    assert T.min() >= 1.0 - 1e-7
    T2, tau2, _, _ = feedback_linearization(X, Xd, v, model, EXACT)
    np.testing.assert_allclose(T, T2, atol=1e-9)
    np.testing.assert_allclose(tau, tau2, atol=1e-12)
    if not changed:
        assert np.array_equal(v, u)


def test_tension_feasible_command_keeps_the_approach_limits():
    # the limit forbids giving way along +x (towards an obstacle): it is a penalty, so the
    # answer is the minimiser of the penalised problem, which gives way less than without it
    from cablerobot.core.control import PENALTY_WEIGHT

    robot = cr.load_robot("icasbot")
    model = robot.model(1.0)
    X, Xd = np.array([0.05, 0.0, 0.3, 0, 0, 0]), np.zeros(6)
    W = np.diag([1.0, 1, 1, 9, 9, 9])
    u = np.array([-3.0, 1.0, 25.0, 0, 0, 0])
    E = np.array([[1.0, 0, 0, 0, 0, 0]])
    b = np.array([-3.0])
    free, *_ = tension_feasible_command(X, Xd, u, model, EXACT, 1.0, W, E, b, 0)
    assert free[0] > -3.0 + 0.05  # unlimited, the nearest command gives way along +x
    v, T, _, _, ok, _ = tension_feasible_command(X, Xd, u, model, EXACT, 1.0, W, E, b, 1)
    assert ok and T.min() >= 1.0 - 1e-9
    assert v[0] < free[0] - 0.1
    ref = _qp_reference(X, Xd, u, model, 1.0, W, E, b, PENALTY_WEIGHT)
    np.testing.assert_allclose(v, ref, atol=1e-4)
