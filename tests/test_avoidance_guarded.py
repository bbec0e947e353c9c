"""The guarded avoidance law's pieces (core.avoidance_guarded)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from cablerobot.core import avoidance_guarded as avg

vec = st.tuples(*(st.floats(-1, 1),) * 3).map(np.array)


@given(vec, vec, vec, vec)
def test_guarded_slide_direction_is_perpendicular(V2, to_anchors, to_goal, V1):
    n = avg.slide_direction(V2, to_anchors, to_goal, V1, -to_goal)
    assert np.all(np.isfinite(n)) and abs(np.linalg.norm(n) - 1) < 1e-9
    if np.linalg.norm(V2) > 1e-6:
        assert abs(n @ V2) / np.linalg.norm(V2) < 1e-9


def test_guard_wall_pushes_a_threat_back_out_of_the_standoff():
    e = np.array([1.0, 0.0, 0.0])  # towards the obstacle
    u = np.zeros(6)
    bound = avg.guard_threat(u, 0.0, e, 1.0, 0.0, 0.01, 10.0, 0.002, 300.0)
    assert u[0] == pytest.approx(-300.0 * 0.002) and bound == pytest.approx(u[0])
    u = np.array([5.0, 1.0, 0.0, 0, 0, 0])  # outside the standoff, not closing: k_e fades it
    avg.guard_threat(u, 0.0, e, 1.0, 0.5, 0.05, 10.0, -0.01, 300.0)
    assert u[0] == pytest.approx(2.5) and u[1] == 1.0
    u = np.zeros(6)  # deep inside and closing: capped at a_max
    avg.guard_threat(u, 1.0, e, 0.5, 0.0, 0.01, 10.0, 0.05, 300.0)
    assert u[0] == pytest.approx(-10.0)


def test_guard_braking_curve():
    e = np.array([1.0, 0.0, 0.0])
    a_b = avg.BRAKE_SHARE * 10.0
    # far and slowly closing: the approach may go on, up to the speed the braking curve allows
    u = np.array([0.5, 0.0, 0.0, 0, 0, 0])
    avg.guard_threat(u, 0.01, e, 1.0, 1.0, 0.1, 10.0)
    assert u[0] == pytest.approx(0.5)
    u = np.array([50.0, 0.0, 0.0, 0, 0, 0])
    avg.guard_threat(u, 0.01, e, 1.0, 1.0, 0.1, 10.0)
    assert u[0] == pytest.approx(avg.SPEED_GAIN * (np.sqrt(2 * a_b * 0.1) - 0.01))
    # closing faster than the curve: the deceleration that stops it at the standoff
    u = np.array([0.5, 0.0, 0.0, 0, 0, 0])
    v = 1.2 * np.sqrt(2 * a_b * 0.1)
    avg.guard_threat(u, v, e, 1.0, 1.0, 0.1, 10.0)
    assert u[0] == pytest.approx(-(v**2) / 0.2)
    # the lever: a cable point at t = 0.5 moves half as fast as the end-effector
    u = np.array([0.5, 0.0, 0.0, 0, 0, 0])
    avg.guard_threat(u, v, e, 0.5, 1.0, 0.1, 10.0)
    assert u[0] == pytest.approx(-(v**2) / 0.2 / 0.5)


def test_dodge_fades_out_as_the_closest_approach_arrives():
    def dodge(tau):
        w = np.array([0.0, -1.0, 0.0])  # relative velocity of the threat point
        r = np.array([0.02, tau, 0.0])  # so that the closest approach is τ* = tau away
        u = np.zeros(6)
        avg.dodge_threat(u, r, w, 1.0, 0.1, 1.0, 10.0, np.array([0.0, 0.0, -1.0]))
        return u[:3]

    taus = np.linspace(0.001, 0.5, 200)
    a = np.array([dodge(t) for t in taus])
    assert np.all(a[:, 1:] == 0) and np.all(a[:, 0] > 0)  # along the miss vector, widening it
    assert np.max(np.abs(np.diff(a[:, 0]))) < 0.5  # no jump anywhere, in particular near τ* = 0
    assert dodge(1e-6)[0] < 1e-3
    assert dodge(0.3)[0] == pytest.approx(2 * (0.1 - 0.02) / 0.3**2)
