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
