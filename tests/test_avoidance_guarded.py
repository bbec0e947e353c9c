"""The guarded avoidance law's pieces (core.avoidance_guarded, core.avoidance_threat)."""

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

from cablerobot.core import avoidance_guarded as avg
from cablerobot.core import avoidance_threat as avt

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
    bound = avt.guard_threat(u, 0.0, e, 1.0, 0.0, 0.01, 10.0, 0.002, 300.0)
    assert u[0] == pytest.approx(-300.0 * 0.002) and bound == pytest.approx(u[0])
    u = np.array([5.0, 1.0, 0.0, 0, 0, 0])  # outside the standoff, not closing: k_e fades it
    avt.guard_threat(u, 0.0, e, 1.0, 0.5, 0.05, 10.0, -0.01, 300.0)
    assert u[0] == pytest.approx(2.5) and u[1] == 1.0
    u = np.zeros(6)  # deep inside and closing: capped at a_max
    avt.guard_threat(u, 1.0, e, 0.5, 0.0, 0.01, 10.0, 0.05, 300.0)
    assert u[0] == pytest.approx(-10.0)


def _bound(v_c, gap, lam=1.0, a_max=10.0, u0=50.0):
    """The approach acceleration guard_threat leaves of a large wanted approach u0."""
    u = np.array([u0, 0.0, 0.0, 0, 0, 0])
    avt.guard_threat(u, v_c, np.array([1.0, 0.0, 0.0]), lam, 1.0, gap, a_max)
    return u[0]


def test_guard_braking_curve():
    a_max = 10.0
    a_b = avt.BRAKE_SHARE * a_max
    gap = 0.1
    v_b = np.sqrt(2 * a_b * gap)
    # a small approach far from the curve goes on unchanged
    u = np.array([0.5, 0.0, 0.0, 0, 0, 0])
    avt.guard_threat(u, 0.01, np.array([1.0, 0.0, 0.0]), 1.0, 1.0, gap, a_max)
    assert u[0] == pytest.approx(0.5)
    # on the curve, v = √(2 a_b gap): following it needs exactly the deceleration a_b
    assert _bound(v_b, gap) == pytest.approx(-a_b)
    # the lever: a cable point at t = 0.5 moves half as fast as the end-effector and is
    # allotted half the braking; on its curve the end-effector decelerates by a_b(0.5) / 0.5
    a_b_half = 0.5 * a_b
    on_curve = np.sqrt(2 * a_b_half * gap)
    assert _bound(on_curve, gap, lam=0.5) == pytest.approx(-a_b_half / 0.5)
    # above the curve it brakes harder, never beyond a_max
    assert -a_max <= _bound(1.5 * v_b, gap) < -a_b
    assert _bound(100 * v_b, gap) == pytest.approx(-a_max)


def test_guard_bound_has_no_jump_in_the_closing_speed():
    v = np.linspace(-0.5, 1.5, 4001)
    b = np.array([_bound(x, 0.1) for x in v])
    # the bound's slope is at most SPEED_GAIN + a_b / v_b per m/s: no switch between samples
    assert np.max(np.abs(np.diff(b))) < 2 * (avt.SPEED_GAIN + 10.0) * (v[1] - v[0])


def test_guard_brings_a_closing_threat_to_the_standoff_slowly_and_the_wall_holds_it():
    """A point closing at 1 m/s, 0.2 m from its standoff, whose command wants 5 m/s² more
    approach, integrated at 1 kHz with the guard and the wall (k_w = a_max / 3 cm): it reaches
    the standoff no faster than the braking curve at the gap floor, √(2 a_b d_floor), and the
    critically damped wall stops it within v_in / (e √k_w), its largest excursion."""
    a_max, d_floor, k_w = 10.0, 0.01, 10.0 / 0.03
    e = np.array([1.0, 0.0, 0.0])
    gap, v, dt = 0.2, 1.0, 1e-3
    v_in, deepest = None, 0.0
    for _ in range(5000):
        u = np.array([5.0, 0.0, 0.0, 0, 0, 0])
        avt.guard_threat(u, v, e, 1.0, 1.0, max(gap, d_floor), a_max, -gap, k_w)
        v += u[0] * dt
        gap -= v * dt
        if gap < 0 and v_in is None:
            v_in = v
        deepest = max(deepest, -gap)
    a_b = avt.BRAKE_SHARE * a_max
    assert v_in is not None and v_in <= 1.05 * np.sqrt(2 * a_b * d_floor)
    assert deepest <= 1.1 * v_in / (np.e * np.sqrt(k_w))
    assert abs(v) < 1e-3


def test_guard_wall_starts_at_zero_force_on_the_standoff():
    e = np.array([1.0, 0.0, 0.0])
    pushes = []
    for depth in (-1e-9, 1e-7, 2e-3):
        u = np.zeros(6)
        avt.guard_threat(u, 0.2, e, 1.0, 0.0, 0.01, 10.0, depth, 300.0)
        pushes.append(u[0])
    k = 300.0
    assert pushes[1] == pytest.approx(pushes[0], abs=1e-3)  # no jump as the threat crosses in
    # two millimetres in (beyond v / (WALL_ONSET √k)), the full critically damped wall
    assert pushes[2] == pytest.approx(-(k * 2e-3 + 2 * np.sqrt(k) * 0.2))


def test_dodge_fades_out_as_the_closest_approach_arrives():
    def dodge(tau):
        w = np.array([0.0, -1.0, 0.0])  # relative velocity of the threat point
        r = np.array([0.02, tau, 0.0])  # so that the closest approach is τ* = tau away
        u = np.zeros(6)
        avt.dodge_threat(u, r, w, 1.0, 0.1, 1.0, 10.0, np.array([0.0, 0.0, -1.0]))
        return u[:3]

    taus = np.linspace(0.001, 0.5, 200)
    a = np.array([dodge(t) for t in taus])
    assert np.all(a[:, 1:] == 0) and np.all(a[:, 0] > 0)  # along the miss vector, widening it
    assert np.max(np.abs(np.diff(a[:, 0]))) < 0.5  # no jump anywhere, in particular near τ* = 0
    assert dodge(1e-6)[0] < 1e-3
    assert dodge(0.3)[0] == pytest.approx(2 * (0.1 - 0.02) / 0.3**2)


@given(vec, vec, st.floats(0.01, 1.0))
# an offset whose squares are subnormal: its plain norm is 0.13 % off
@example(np.zeros(3), np.array([0.0, 0.0, 1.738248433144444e-161]), 1.0)
# and one whose squares vanish: still inside, still moved
@example(np.zeros(3), np.array([3e-170, 0.0, -4e-170]), 0.5)
def test_keep_outside_moves_an_inner_point_radially_onto_the_sphere(c, p, radius):
    out = np.array(avg.keep_outside(tuple(c), tuple(p), radius))
    s = np.abs(p - c).max()
    d = s * np.linalg.norm((p - c) / s) if s > 0 else 0.0  # the offset's length, scaled
    if d >= radius or d == 0.0:
        np.testing.assert_array_equal(out, p)  # outside (or at the centre): unchanged
    else:
        assert np.linalg.norm(out - c) == pytest.approx(radius, rel=1e-12)
        np.testing.assert_allclose((out - c) / radius, (p - c) / d, atol=1e-12)  # same ray


def test_the_slide_keeps_its_hand_through_a_flip():
    hand = np.zeros((2, 3))
    assert avg.keep_hand((0.0, 1.0, 0.0), hand, 1) == (0.0, 1.0, 0.0)  # none yet: as it is
    np.testing.assert_array_equal(hand, [[0, 0, 0], [0, 1, 0]])
    assert avg.keep_hand((0.6, 0.8, 0.0), hand, 1) == (0.6, 0.8, 0.0)  # a turn is followed
    # more than a right angle in one step: taken on the side it was on
    assert avg.keep_hand((-0.8, -0.6, 0.0), hand, 1) == (0.8, 0.6, 0.0)
    np.testing.assert_array_equal(hand[1], [0.8, 0.6, 0.0])
    assert avg.keep_hand((0.0, 0.0, 1.0), hand, 1) == (0.0, 0.0, 1.0)  # a right angle is not
    np.testing.assert_array_equal(hand[0], 0.0)  # each obstacle has its own
