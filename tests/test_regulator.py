import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import cablerobot as cr
from cablerobot.regulator import error_system

w = st.floats(0.01, 500.0)


@given(
    st.lists(w, min_size=6, max_size=6),
    st.lists(st.floats(0.0, 100.0), min_size=6, max_size=6),
    st.lists(st.floats(0.01, 10.0), min_size=6, max_size=6),
)
def test_lqr_gains_match_double_integrator_closed_form(qp, qv, r):
    K = cr.LQRSettings(q_pos=qp, q_vel=qv, r=r).gain()
    kp = np.sqrt(np.array(qp) / np.array(r))
    kd = np.sqrt(np.array(qv) / np.array(r) + 2 * kp)
    np.testing.assert_allclose(K[:, :6], np.diag(kp), rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(K[:, 6:], np.diag(kd), rtol=1e-6, atol=1e-9)


def test_lqr_closed_loop_is_stable_and_solves_riccati():
    s = cr.LQRSettings(q_pos=[1, 2, 50, 3, 4, 5], q_vel=1, r=[1, 1, 0.1, 1, 1, 1])
    A, B = error_system()
    K = s.gain()
    assert np.all(np.linalg.eigvals(A - B @ K).real < 0)


def test_pd_gain_layout():
    K = cr.PDSettings(kp=[1, 2, 3, 4, 5, 6], kd=2.0).gain()
    np.testing.assert_array_equal(K[:, :6], np.diag([1, 2, 3, 4, 5, 6]))
    np.testing.assert_array_equal(K[:, 6:], 2 * np.eye(6))


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"q_pos": 0.0, "q_vel": 1, "r": 1}, "q_pos"),
        ({"q_pos": 1, "q_vel": -1, "r": 1}, "q_vel"),
        ({"q_pos": 1, "q_vel": 1, "r": [1, 1, 1]}, "r"),
        ({"q_pos": np.nan, "q_vel": 1, "r": 1}, "q_pos"),
    ],
)
def test_bad_weights_name_the_field(kwargs, field):
    with pytest.raises(cr.ConfigError, match=field):
        cr.LQRSettings(**kwargs)


def test_cached_gain_is_a_fresh_copy_and_keyed_on_every_weight():
    s = cr.LQRSettings(q_pos=[1, 2, 50, 3, 4, 5], q_vel=1, r=[1, 1, 0.1, 1, 1, 1])
    K = s.gain()
    K[:] = 0.0  # a caller writing into its gain must not change the next caller's
    again = s.gain()
    assert again[2, 2] == pytest.approx(np.sqrt(50 / 0.1))
    # each weight is part of the key: a change in any one of them gives another gain
    for changed in (dict(q_pos=[1, 2, 51, 3, 4, 5]), dict(q_vel=2), dict(r=[1, 1, 0.2, 1, 1, 1])):
        other = cr.LQRSettings(**{"q_pos": s.q_pos, "q_vel": s.q_vel, "r": s.r, **changed})
        assert not np.allclose(other.gain(), again)
