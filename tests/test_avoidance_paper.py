"""The paper's avoidance law and its pieces, Eq. (8)–(17) (core.avoidance_paper)."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from cablerobot.core import avoidance_paper as avp
from cablerobot.core import scene

vec = st.tuples(*(st.floats(-1, 1),) * 3).map(np.array)


@given(vec, vec, vec)
def test_tangent_is_unit_and_perpendicular_to_obstacle_direction(V1, V2, V1f):
    n, _ = avp.tangent_direction(V1, V2, V1f)
    assert np.all(np.isfinite(n))
    assert abs(np.linalg.norm(n) - 1) < 1e-12
    if np.linalg.norm(V2) > 1e-9:
        assert abs(n @ V2) < 1e-9 * max(1.0, np.linalg.norm(V2))


@pytest.mark.parametrize(
    "V1, V2, V1f, case",
    [
        ([0, 0, 0], [0.1, 0.0, 0.0], [0.0, 0.2, 0.0], 1),  # at the start: V1 = 0, fallback
        ([0, 0, -0.3], [0, 0, 0.2], [0, 0, -0.5], 3),  # all collinear and vertical: V2 × x̂
        ([0.3, 0, 0], [-0.2, 0, 0], [0.5, 0, 0], 2),  # collinear horizontal: V2 × ẑ
        ([0.3, 0, 0], [0, 0, 0], [0.5, 0, 0], 4),  # obstacle at the end-effector: V2 = 0
    ],
)
def test_degenerate_tangents_are_finite(V1, V2, V1f, case):
    n, got = avp.tangent_direction(np.array(V1, float), np.array(V2, float), np.array(V1f, float))
    assert got == case
    assert np.all(np.isfinite(n)) and abs(np.linalg.norm(n) - 1) < 1e-12


@pytest.mark.parametrize("rho", [0.0, 0.15])
def test_adaptive_gains_continuous_at_RR_and_bounded(rho):
    RR, d_ie, floor = 0.2, 0.3, 0.01
    ko_in, ke_in = avp.adaptive_gains(d_ie, RR - 1e-9, RR, floor, rho)
    ko_out, ke_out = avp.adaptive_gains(d_ie, RR, RR, floor, rho)
    assert (ko_out, ke_out) == (0.0, 1.0)
    assert abs(ko_in) < 1e-6 and abs(ke_in - 1) < 1e-6
    # Eq. (17) with rho = 0: k_o = √(d_ie/4d)(RR−d)/RR, k_e = d/RR
    if rho == 0.0:
        ko, ke = avp.adaptive_gains(d_ie, 0.1, RR, floor, 0.0)
        assert ko == pytest.approx(math.sqrt(0.3 / 0.4) * 0.5) and ke == pytest.approx(0.5)
    ko_0, _ = avp.adaptive_gains(d_ie, 0.0, RR, floor, rho)
    assert np.isfinite(ko_0) and ko_0 <= math.sqrt(d_ie / (4 * floor)) * (1 + rho / (RR - rho))


def test_projection_and_lever_rule_hand_case():
    X1, X2 = np.zeros(3), np.array([0.0, 0.0, 1.0])
    Xo = np.array([0.1, 0.0, 0.5])
    t, Xm, dist = scene.segment_projection(X1, X2, Xo)
    assert t == pytest.approx(0.5) and np.allclose(Xm, [0, 0, 0.5]) and dist == pytest.approx(0.1)
    # V1c = (0.1, 0, 0), V2c = (0, 0, −0.5): V3c ∝ +ŷ; δ = α_c d = 2 × 0.1; lever 1/t = 2
    shift, ok = avp.cable_setpoint_shift(X1, X2, Xo, 2.0, 0.05)
    assert ok and np.allclose(shift, [0.0, 0.4, 0.0])
    # beyond the attachment (t > 1) or at the anchor (t < t_min): not applicable, zero shift
    assert not avp.cable_setpoint_shift(X1, X2, np.array([0.1, 0, 1.5]), 2.0, 0.05)[1]
    assert not avp.cable_setpoint_shift(X1, X2, np.array([0.1, 0, 0.01]), 2.0, 0.05)[1]
    # distance to the segment is to its nearest end beyond it
    assert scene.segment_projection(X1, X2, np.array([0.0, 0.3, 1.4]))[2] == pytest.approx(0.5)
