"""Feedback linearization, the tension-feasible command and its solver (core.control)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import cablerobot as cr
from cablerobot.core.control import feedback_linearization
from cablerobot.core.give_way import tension_feasible_command
from cablerobot.core.linalg import cholesky_solve_into, lu_factor_into, lu_solve_into, solve_into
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


@given(st.integers(0, 10_000), st.sampled_from([3, 6]))
def test_lu_factors_solve_bit_for_bit_as_the_one_pass_elimination(seed, m):
    # the feedback linearization keeps its factors of S_Jᵀ for the give-way: the solve must
    # stay the one-pass elimination's, bit for bit, with the same singularity verdict
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(m, m)) * 10.0 ** rng.integers(-3, 4, size=(m, m))
    if seed % 5 == 0:
        A[rng.integers(m)] = 0.0  # singular
    if seed % 5 == 1:
        A[:, 0] = A[:, 1]  # singular, found at a later pivot
    b = rng.normal(size=m)
    x1, M1 = np.empty(m), np.empty((m, m))
    ok1 = solve_into(A, b, x1, M1)
    M2, piv, x2 = np.empty((m, m)), np.zeros(m, np.int64), np.empty(m)
    ok2 = lu_factor_into(A, M2, piv)
    assert ok1 == ok2
    if ok1:
        lu_solve_into(M2, piv, b, x2)
        assert np.array_equal(x1, x2)
        np.testing.assert_allclose(A @ x2, b, atol=1e-6 * np.abs(A).max() * np.abs(x2).max())


@given(st.integers(0, 10_000))
def test_cholesky_solve_against_numpy_and_refuses_an_indefinite_matrix(seed):
    rng = np.random.default_rng(seed)
    B = rng.normal(size=(6, 6))
    H = B @ B.T + 1e-3 * np.eye(6)
    b = rng.normal(size=6)
    x, L = np.empty(6), np.empty((6, 6))
    assert cholesky_solve_into(H, b, x, L)
    np.testing.assert_allclose(x, np.linalg.solve(H, b), rtol=1e-6, atol=1e-9)
    H[3, 3] = -1.0
    assert not cholesky_solve_into(H, b, x, L)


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
    from cablerobot.core.give_way import PENALTY_WEIGHT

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


def test_the_regulator_input_achieves_the_riccati_cost_on_the_error_system():
    """Eq. (5) closed on the linearised error system ë = u (Eq. (4)): integrating the running
    cost eᵀQe + uᵀRu along the closed loop gives e₀ᵀ S e₀, with S the Riccati solution.
    Any other feedback (half the rate gain, another sign) costs more."""
    from cablerobot.core.control import regulator_input
    from cablerobot.regulator import error_system, lqr_gain

    A, B = error_system()
    Q = np.diag([4.0, 1.0, 9.0, 1.0, 2.0, 1.0, 1.0, 1.0, 0.5, 1.0, 1.0, 2.0])
    R = np.diag([1.0, 2.0, 0.5, 1.0, 1.0, 1.0])
    K, S, _ = lqr_gain(A, B, Q, R, full=True)
    goal = np.array([0.1, -0.2, 0.3, 0.05, -0.05, 0.1])
    X, Xd = goal + np.array([0.05, -0.03, 0.02, 0.1, -0.1, 0.05]), np.zeros(6)
    e0 = np.concatenate([X - goal, Xd])

    def f(X, Xd):
        u = regulator_input(X, Xd, goal, K)
        e = np.concatenate([X - goal, Xd])
        return Xd, u, e @ Q @ e + u @ R @ u

    dt, cost = 2e-3, 0.0
    for _ in range(int(30.0 / dt)):  # RK4 on (X, Ẋ, cost)
        k1 = f(X, Xd)
        k2 = f(X + 0.5 * dt * k1[0], Xd + 0.5 * dt * k1[1])
        k3 = f(X + 0.5 * dt * k2[0], Xd + 0.5 * dt * k2[1])
        k4 = f(X + dt * k3[0], Xd + dt * k3[1])
        X = X + dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        Xd = Xd + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        cost += dt / 6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2])
    assert cost == pytest.approx(e0 @ S @ e0, rel=1e-6)


def test_feedback_linearization_torques_carry_the_drum_motion_of_the_commanded_acceleration():
    """Eq. (6)'s torques τ = r T + J β̈ + C_v β̇ with the drum motion that Ẍ = v produces,
    taken here from cable lengths alone: β = −q/r along X(t) = X + Ẋ t + v t²/2, differenced
    (central, h = 1e-4 s). The commanded acceleration's S_J-dot part matters: a fast pose rate
    is used."""
    robot = cr.load_robot("icasbot")
    model = robot.model(1.0)
    dist = EXACT
    X = np.array([0.02, -0.03, 0.35, 0.1, -0.05, 0.08])
    Xd = np.array([0.8, -0.6, 0.5, 1.5, -1.2, 1.0])
    v = np.array([0.3, 0.2, -0.4, 0.5, 0.1, -0.3])
    T, tau, ok, _ = feedback_linearization(X, Xd, v, model, dist)
    assert ok
    h = 1e-4
    beta = lambda t: -robot.cable_lengths(X + Xd * t + 0.5 * v * t * t) / robot.drum_radius  # noqa: E731
    betad = (beta(h) - beta(-h)) / (2 * h)
    betadd = (beta(h) - 2 * beta(0.0) + beta(-h)) / (h * h)
    expected = robot.drum_radius * T + robot.drum_inertia * betadd + robot.viscous_friction * betad
    np.testing.assert_allclose(tau, expected, rtol=0, atol=1e-6 * np.abs(tau).max())
