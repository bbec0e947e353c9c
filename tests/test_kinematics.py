import numpy as np
import pytest
from conftest import poses, rates
from hypothesis import given, settings

import cablerobot as cr
from cablerobot.core import kinematics

ROBOT = cr.load_robot("icasbot")


@given(poses())
def test_jacobian_matches_finite_differences(X):
    h = 1e-6
    S = ROBOT.jacobian(X)
    fd = np.empty((6, 6))
    for j in range(6):
        e = np.zeros(6)
        e[j] = h
        fd[:, j] = (ROBOT.cable_lengths(X + e) - ROBOT.cable_lengths(X - e)) / (2 * h)
    np.testing.assert_allclose(S, fd, atol=1e-8)


@given(poses(), rates())
def test_jacobian_dot_matches_finite_differences(X, Xd):
    h = 1e-6
    fd = (ROBOT.jacobian(X + h * Xd) - ROBOT.jacobian(X - h * Xd)) / (2 * h)
    np.testing.assert_allclose(ROBOT.jacobian_dot(X, Xd), fd, atol=1e-7)


@given(poses(), rates(), rates())
def test_cable_acceleration_is_S_Xdd_plus_Sdot_Xd(X, Xd, Xdd):
    # oracle: second derivative of q along X(t) = X + Xd t + Xdd t²/2 by central differences
    h = 1e-4
    q = lambda s: ROBOT.cable_lengths(X + Xd * s + 0.5 * Xdd * s * s)  # noqa: E731
    fd = (q(h) - 2 * q(0.0) + q(-h)) / h**2
    _, S, bias = kinematics.cable_state(X, Xd, ROBOT.anchors, ROBOT.attachments)
    np.testing.assert_allclose(S @ Xdd + bias, fd, atol=2e-5)
    np.testing.assert_allclose(bias, ROBOT.jacobian_dot(X, Xd) @ Xd, atol=1e-10)


def test_cable_lengths_hand_computed():
    # centre pose: every cable has the same length by the robot's symmetry
    a, b, z = 0.59, 0.085, 0.3
    d = np.hypot(-2 * a / np.sqrt(3) + b / np.sqrt(3), b)  # anchor 1 to its attachment, plan view
    q = ROBOT.cable_lengths([0, 0, z, 0, 0, 0])
    np.testing.assert_allclose(q, np.hypot(d, z), rtol=1e-9)  # preset has 10 decimals


@settings(max_examples=40)
@given(poses(ang=0.2))
def test_forward_kinematics_recovers_pose(X):
    q = ROBOT.cable_lengths(X)
    np.testing.assert_allclose(ROBOT.forward_kinematics(q), X, atol=1e-9)


def test_forward_kinematics_reports_unreachable_lengths():
    with pytest.raises(cr.PoseError, match="did not converge"):
        ROBOT.forward_kinematics(np.full(6, 0.01))


def test_forward_kinematics_returns_canonical_angles():
    import warnings

    import cablerobot as cr

    robot = cr.load_robot("icasbot")
    X = np.array([0.02, -0.01, 0.3, 0.1, -0.2, 0.3])
    q = robot.cable_lengths(X)
    wound = X + np.array([0, 0, 0, 2 * np.pi, 0, -2 * np.pi])  # the same pose, turned round
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = robot.forward_kinematics(q, X_guess=wound)
    np.testing.assert_allclose(got, X, atol=1e-9)


def test_forward_kinematics_warns_when_far_from_its_guess():
    import cablerobot as cr

    robot = cr.load_robot("icasbot")
    X = np.array([0.0, 0.0, 0.55, 0, 0, 0])
    q = robot.cable_lengths(X)
    with pytest.warns(cr.KinematicsWarning, match="from the guess"):
        robot.forward_kinematics(q, X_guess=[0.0, 0.0, 0.1, 0, 0, 0], max_jump=0.1)


def test_lqr_gain_can_return_the_riccati_solution_and_poles():
    from cablerobot.regulator import lqr_gain

    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([[0.0], [1.0]])
    K, S, E = lqr_gain(A, B, np.diag([4.0, 1.0]), np.eye(1), full=True)
    # closed form for the double integrator: k_p = √(q_p/r), k_d = √(q_v/r + 2 k_p)
    np.testing.assert_allclose(K, [[2.0, np.sqrt(5.0)]], rtol=1e-12)
    np.testing.assert_allclose(A.T @ S + S @ A - S @ B @ B.T @ S + np.diag([4.0, 1.0]), 0,
                               atol=1e-12)  # fmt: skip
    assert np.all(E.real < 0)
