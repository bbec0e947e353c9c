import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from cablerobot.core.rotation import euler_rate_matrix, euler_rate_matrix_dot, rotation_matrix

angles = st.tuples(*(st.floats(-1.2, 1.2),) * 3).map(np.array)


def _rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


@given(angles)
def test_rotation_is_zyx_composition(o):
    expected = _rz(o[2]) @ _ry(o[1]) @ _rx(o[0])
    np.testing.assert_allclose(rotation_matrix(o), expected, atol=1e-14)


@given(angles, angles)
def test_P_maps_euler_rates_to_body_angular_velocity(o, od):
    # oracle: [ω_b]× = Rᵀ Ṙ, Ṙ by central differences
    h = 1e-6
    Rd = (rotation_matrix(o + h * od) - rotation_matrix(o - h * od)) / (2 * h)
    W = rotation_matrix(o).T @ Rd
    w = np.array([W[2, 1], W[0, 2], W[1, 0]])
    np.testing.assert_allclose(euler_rate_matrix(o) @ od, w, atol=1e-7)


@given(angles, angles)
def test_Pdot_matches_finite_difference(o, od):
    h = 1e-6
    fd = (euler_rate_matrix(o + h * od) - euler_rate_matrix(o - h * od)) / (2 * h)
    np.testing.assert_allclose(euler_rate_matrix_dot(o, od), fd, atol=1e-7)
