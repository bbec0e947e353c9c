import numpy as np
import pytest
from conftest import poses, rates
from hypothesis import given, settings
from hypothesis import strategies as st

import cablerobot as cr
from cablerobot.core import plant
from cablerobot.core.rotation import euler_rate_matrix, euler_rate_matrix_dot, rotation_matrix

ROBOT = cr.load_robot("icasbot")
tensions = st.lists(st.floats(0.0, 50.0), min_size=6, max_size=6).map(np.array)


def newton_euler(robot, X, Xd, T, payload=0.0):
    """Independent oracle: Newton's and Euler's equations of the platform, no S_J, D or C."""
    m = robot.mass + payload
    R = rotation_matrix(X[3:])
    force = m * robot.gravity
    moment_world = np.zeros(3)
    for a, b, Ti in zip(robot.anchors, robot.attachments, T, strict=True):
        rb = R @ b
        pull = a - (X[:3] + rb)  # the cable pulls the attachment towards its anchor
        f = Ti * pull / np.linalg.norm(pull)
        force += f
        moment_world += np.cross(rb, f)
    P = euler_rate_matrix(X[3:])
    w = P @ Xd[3:]
    inertia = robot.inertia
    wdot = np.linalg.solve(inertia, R.T @ moment_world - np.cross(w, inertia @ w))
    odd = np.linalg.solve(P, wdot - euler_rate_matrix_dot(X[3:], Xd[3:]) @ Xd[3:])
    return np.concatenate([force / m, odd])


@given(poses(), rates(2.0), tensions, st.floats(0.0, 3.0))
def test_forward_dynamics_matches_newton_euler(X, Xd, T, payload):
    np.testing.assert_allclose(
        ROBOT.forward_dynamics(X, Xd, T, payload), newton_euler(ROBOT, X, Xd, T, payload), atol=1e-8
    )


@given(poses(), rates(), rates(3.0), st.floats(0.0, 3.0))
def test_forward_and_inverse_dynamics_are_inverses(X, Xd, Xdd, payload):
    T = ROBOT.inverse_dynamics(X, Xd, Xdd, payload)
    np.testing.assert_allclose(ROBOT.forward_dynamics(X, Xd, T, payload), Xdd, atol=1e-8)


@pytest.mark.parametrize("z", [0.1, 0.3, 0.45])
def test_static_tensions_hand_computation(z):
    # centre pose, no rotation: by the dihedral symmetry of the 3-3 layout all six tensions are
    # equal, and vertical balance gives 6 T z/q = m g.
    a, b = 0.59, 0.085
    d = np.hypot(-2 * a / np.sqrt(3) + b / np.sqrt(3), b)
    q = np.hypot(d, z)
    m = ROBOT.mass + 2.0
    expected = m * 9.81 * q / (6 * z)
    # the preset stores coordinates to 10 decimals: 1e-8 relative is the data's precision
    np.testing.assert_allclose(
        ROBOT.static_tensions([0, 0, z, 0, 0, 0], payload=2.0), expected, rtol=1e-8
    )


def _rk4(f, y, dt, n):
    for _ in range(n):
        k1 = f(y)
        k2 = f(y + 0.5 * dt * k1)
        k3 = f(y + 0.5 * dt * k2)
        k4 = f(y + dt * k3)
        y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return y


def _kinetic(robot, X, Xd):
    return 0.5 * Xd @ robot.mass_matrix(X) @ Xd


def test_kinetic_energy_conserved_in_torque_free_rotation():
    free = ROBOT.with_changes(gravity=[0.0, 0.0, 0.0], inertia=np.diag([0.0018, 0.0025, 0.0036]))
    X0 = np.array([0.0, 0.0, 0.3, 0.1, -0.2, 0.3])
    V0 = np.array([0.02, -0.01, 0.0, 1.5, -0.7, 2.0])
    zero = np.zeros(6)

    def f(y):
        return np.concatenate([y[6:], free.forward_dynamics(y[:6], y[6:], zero)])

    y = _rk4(f, np.concatenate([X0, V0]), 1e-3, 1000)
    e0, e1 = _kinetic(free, X0, V0), _kinetic(free, y[:6], y[6:])
    assert abs(e1 - e0) / e0 < 1e-8

    # angular momentum in the world frame is conserved too
    def h_world(Y):
        R = rotation_matrix(Y[3:6])
        return R @ free.inertia @ euler_rate_matrix(Y[3:6]) @ Y[9:12]

    np.testing.assert_allclose(h_world(y), h_world(np.concatenate([X0, V0])), atol=1e-10)


@settings(max_examples=30)
@given(poses(), rates(0.5), rates(2.0), st.floats(0.0, 3.0))
def test_motor_plant_reproduces_the_motion_eq2_torques_ask_for(X, Xd, Xdd, payload):
    # Eq. (2) gives the torques for a wanted motion; the motor-driven plant fed with them must
    # produce that motion and the tensions of inverse dynamics.
    T, tau = ROBOT.motor_torques(X, Xd, Xdd, payload)
    a, Tp, ok = plant.plant_acceleration(X, Xd, tau, ROBOT.model(payload))
    assert ok
    np.testing.assert_allclose(a, Xdd, atol=1e-7)
    np.testing.assert_allclose(Tp, T, atol=1e-6)


def test_torque_envelope_is_the_dc_motor_line():
    omega = np.array([0.0, 15.0, -30.0])[:, None] * np.ones(6)
    lo, hi = ROBOT.torque_envelope(omega)
    wn = 286.5 * 2 * np.pi / 60
    np.testing.assert_allclose(hi[:, 0], 0.75 * (1 - omega[:, 0] / wn), atol=1e-9)
    np.testing.assert_allclose(lo[:, 0], -0.75 * (1 + omega[:, 0] / wn), atol=1e-9)
    assert hi[0, 0] == 0.75 and lo[0, 0] == -0.75
