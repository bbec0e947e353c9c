"""The robot's field checks (robot_checks) against oracles: inertias that rigid bodies have
(point-mass clouds, flat ones on the triangle bound) pass, and ones that none has are refused."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import cablerobot as cr
from cablerobot.robot_checks import checked_inertia, rcond
from cablerobot.validation import per_item

finite = st.floats(-1.0, 1.0, allow_nan=False)


def cloud_inertia(masses, points):
    """Inertia about the centre of mass of point masses: Σ m (|r|² I − r rᵀ)."""
    m = np.asarray(masses)
    r = np.asarray(points) - np.average(points, axis=0, weights=m)
    return sum(mi * (ri @ ri * np.eye(3) - np.outer(ri, ri)) for mi, ri in zip(m, r, strict=True))


@given(st.lists(st.tuples(st.floats(0.1, 10.0), st.tuples(finite, finite, finite)),
                min_size=4, max_size=12),
       st.booleans(), st.integers(0, 2**32 - 1))  # fmt: skip
def test_every_point_mass_cloud_has_an_inertia_that_passes(bodies, flat, seed):
    masses = [m for m, _ in bodies]
    points = np.array([p for _, p in bodies])
    if flat:  # a plate: every moment on the triangle bound I_zz = I_xx + I_yy
        points[:, 2] = 0.0
    points = Rotation.random(random_state=seed).apply(points)
    inertia = cloud_inertia(masses, points)
    eig = np.linalg.eigvalsh(inertia)
    if eig.min() <= 1e-6 * eig.max():
        return  # collinear points: a rod, not positive definite (refused for that reason)
    np.testing.assert_array_equal(checked_inertia(inertia), inertia)


@given(st.floats(0.01, 10.0), st.floats(0.01, 10.0), st.floats(1e-6, 1.0),
       st.integers(0, 2**32 - 1))  # fmt: skip
def test_moments_past_the_triangle_bound_are_refused_in_any_frame(a, b, excess, seed):
    R = Rotation.random(random_state=seed).as_matrix()
    c = (a + b) * (1.0 + excess)
    inertia = R @ np.diag([a, b, c]) @ R.T
    inertia = 0.5 * (inertia + inertia.T)
    with pytest.raises(cr.ConfigError, match="triangle inequality"):
        checked_inertia(inertia)


def test_rcond_is_the_ratio_of_the_extreme_singular_values():
    U, _ = np.linalg.qr(np.random.default_rng(1).normal(size=(8, 6)))
    V, _ = np.linalg.qr(np.random.default_rng(2).normal(size=(6, 6)))
    S = U @ np.diag([4.0, 3.0, 2.0, 1.0, 0.5, 0.25]) @ V.T
    assert rcond(S) == pytest.approx(0.25 / 4.0, rel=1e-12)
    assert rcond(np.zeros((6, 6))) == 0.0


def test_per_item_broadcasts_one_number_and_checks_the_rest():
    np.testing.assert_array_equal(per_item(2, "x", 3, positive=True), [2.0, 2.0, 2.0])
    np.testing.assert_array_equal(per_item([1, 2, 3], "x", 3), [1.0, 2.0, 3.0])
    with pytest.raises(cr.ConfigError, match=r"^x: expected shape \(3,\)"):
        per_item([1, 2], "x", 3)
    with pytest.raises(cr.ConfigError, match=r"^x: must be non-negative"):
        per_item(-1.0, "x", 3, nonnegative=True)
