"""Tension distribution (core.tension_distribution) against scipy as an independent oracle."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.optimize import linprog, minimize

import cablerobot as cr
from cablerobot.core import tension_distribution as td

REDUNDANT = ("cogiro", "ipanema1")


@pytest.fixture(scope="module")
def robots():
    return {name: cr.load_robot(name) for name in (*REDUNDANT, "robocrane", "icasbot")}


def _random_case(robot, rng, wrench_scale):
    """A pose near home and a wrench: gravity plus a random disturbance."""
    X = robot.home_pose + np.r_[rng.uniform(-0.2, 0.2, 3), rng.uniform(-0.1, 0.1, 3)]
    S = robot.jacobian(X)
    w = robot.gravity_force(0.0) + wrench_scale * rng.normal(size=6) * robot.mass
    return np.ascontiguousarray(S.T), -w


def _lp_feasible(A, b, lb, ub):
    """scipy's linear programme: does any lb ≤ T ≤ ub give A T = b?"""
    res = linprog(np.zeros(A.shape[1]), A_eq=A, b_eq=b, bounds=list(zip(lb, ub, strict=True)),
                  method="highs")  # fmt: skip
    return res.status == 0


def _slsqp(A, b, lb, ub, ref, x0):
    """scipy's SLSQP on min ½‖T − T_ref‖² with A T = b and the bounds."""
    return minimize(
        lambda x: 0.5 * np.sum((x - ref) ** 2),
        x0,
        jac=lambda x: x - ref,
        constraints=[{"type": "eq", "fun": lambda x: A @ x - b, "jac": lambda x: A}],
        bounds=list(zip(lb, ub, strict=True)),
        method="SLSQP",
        options={"ftol": 1e-14, "maxiter": 500},
    )


@given(seed=st.integers(0, 10**6), scale=st.sampled_from([0.0, 2.0, 20.0]))
def test_qp_matches_scipy_wherever_scipy_finds_tensions(robots, seed, scale):
    rng = np.random.default_rng(seed)
    for name in REDUNDANT:
        robot = robots[name]
        A, b = _random_case(robot, rng, scale)
        lb, ub, ref = robot.t_min, robot.t_max, robot.reference_tension()
        T, status = td.qp_tensions(A, b, lb, ub, ref)
        if _lp_feasible(A, b, lb, ub):
            assert status == td.QP_OPTIMAL, name
            assert np.linalg.norm(A @ T - b) <= 1e-9 * max(1.0, np.linalg.norm(b))
            assert np.all(T >= lb) and np.all(T <= ub)
            # the optimum of the same QP by SLSQP, started from the project's answer
            ref_res = _slsqp(A, b, lb, ub, ref, T)
            assert 0.5 * np.sum((T - ref) ** 2) <= ref_res.fun * (1 + 1e-7) + 1e-7
        else:
            assert status == td.QP_INFEASIBLE, name


def test_qp_kkt_conditions_hold(robots):
    # an independent optimality check: T − T_ref = Aᵀ μ + ν with ν ≥ 0 at lower bounds,
    # ν ≤ 0 at upper bounds and 0 on free cables
    rng = np.random.default_rng(5)
    checked_active = 0
    for _ in range(200):
        robot = robots["ipanema1"]
        A, b = _random_case(robot, rng, 0.5)
        ref = robot.reference_tension()
        T, status = td.qp_tensions(A, b, robot.t_min, robot.t_max, ref)
        if status != td.QP_OPTIMAL:
            continue
        at_lo = np.isclose(T, robot.t_min, atol=1e-9)
        at_hi = np.isclose(T, robot.t_max, atol=1e-9)
        free = ~(at_lo | at_hi)
        mu = np.linalg.lstsq(A[:, free].T, (T - ref)[free], rcond=None)[0]
        assert np.allclose(A[:, free].T @ mu, (T - ref)[free], atol=1e-7)
        nu = (T - ref) - A.T @ mu
        assert np.all(nu[at_lo] >= -1e-7) and np.all(nu[at_hi] <= 1e-7)
        checked_active += int(at_lo.any() or at_hi.any())
    assert checked_active > 10  # the bounds were active in many of the draws


def test_infeasible_wrench_gets_the_nearest_feasible_one(robots):
    robot = robots["ipanema1"]
    A, b = _random_case(robot, np.random.default_rng(1), 0.0)
    b = b * 40.0  # far more than 720 N per cable can hold
    assert not _lp_feasible(A, b, robot.t_min, robot.t_max)
    dist = td.Distribution(td.METHOD_QP, robot.reference_tension())
    T, residual, ok = td.distribute(A, b, robot.t_min, robot.t_max, dist)
    assert ok and residual > 0
    assert np.all(T >= robot.t_min) and np.all(T <= robot.t_max)
    # nearest: scipy's bounded least squares reaches the same wrench error
    from scipy.optimize import lsq_linear

    ref = lsq_linear(A, b, bounds=(robot.t_min, robot.t_max), tol=1e-12)
    assert residual == pytest.approx(np.linalg.norm(A @ ref.x - b), rel=1e-6)


def test_closed_form_balances_the_wrench_within_the_limits(robots):
    rng = np.random.default_rng(11)
    feasible = found = 0
    for name, scale in (("ipanema1", 0.5), ("cogiro", 2.0)):
        robot = robots[name]
        for _ in range(100):
            A, b = _random_case(robot, rng, scale)
            T, ok = td.closed_form_tensions(A, b, robot.t_min, robot.t_max,
                                            robot.reference_tension())  # fmt: skip
            lp = _lp_feasible(A, b, robot.t_min, robot.t_max)
            assert lp or not ok  # it never claims tensions where none exist
            feasible += lp
            if ok:
                found += 1
                assert np.linalg.norm(A @ T - b) <= 1e-9 * np.linalg.norm(b)
                assert np.all(T >= robot.t_min - 1e-9) and np.all(T <= robot.t_max + 1e-9)
    # the improved closed form is not exact: it may give up where a solution exists; here it
    # found one in every draw scipy's LP found feasible (166 of 200); allow a few misses
    assert feasible > 100 and found >= 0.9 * feasible


def test_closed_form_without_active_limits_is_the_least_norm_correction():
    rng = np.random.default_rng(0)
    A = rng.normal(size=(6, 8))
    ref = np.full(8, 50.0)
    b = A @ (ref + rng.normal(size=8))
    T, ok = td.closed_form_tensions(A, b, np.zeros(8), np.full(8, 100.0), ref)
    assert ok
    np.testing.assert_allclose(T, ref + np.linalg.pinv(A) @ (b - A @ ref), atol=1e-10)


def test_closed_form_is_continuous_along_a_run():
    # along a regulated run the commanded tensions change smoothly: no sample-to-sample change
    # is much larger than its neighbours' (a jump of the distribution, or chatter, would be)
    sc = cr.load_scenario("cogiro-regulation").with_changes(
        tension_distribution="closed-form", duration=3.0
    )
    r = cr.simulate(sc)
    assert r.summary["wrench_infeasible"]["samples"] == 0
    d = np.abs(np.diff(r.tensions_cmd, axis=0)).max(axis=1)
    neighbours = np.maximum(d[:-2], d[2:])
    floor = 1e-9 * np.abs(r.tensions_cmd).max()
    assert np.all(d[1:-1] <= 3.0 * neighbours + floor)
    # and the same check fails on a signal with one jump of the size of one sample's change
    jumped = r.tensions_cmd.copy()
    jumped[1500:] += 10 * d.max()
    dj = np.abs(np.diff(jumped, axis=0)).max(axis=1)
    assert not np.all(dj[1:-1] <= 3.0 * np.maximum(dj[:-2], dj[2:]) + floor)
