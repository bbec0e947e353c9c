"""Obstacle motion, projections and clearances (core.scene)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import cablerobot as cr
from cablerobot.core import scene
from cablerobot.obstacles import Obstacle, pack_obstacles

vec = st.tuples(*(st.floats(-1, 1),) * 3).map(np.array)


def test_obstacle_motion_static_moving_and_waypoints():
    obs = (
        Obstacle.static([1, 2, 3], 0.1),
        Obstacle.moving([0, 0, 0], [-0.064, -0.22, 0.44], 0.025),  # Eq. (22)
        Obstacle.path([1.0, 3.0], [[0, 0, 0], [2, 0, 0]], 0.05),
    )
    packed = pack_obstacles(obs)
    for j, ob in enumerate(obs):
        for t in (0.0, 0.5, 2.0, 4.0):
            c, _ = scene.obstacle_center(packed, j, t)
            np.testing.assert_allclose(c, ob.center(t), atol=1e-14)
    np.testing.assert_allclose(obs[1].center(0.5), [-0.032, -0.11, 0.22])
    np.testing.assert_allclose(scene.obstacle_center(packed, 2, 2.0)[0], [1, 0, 0])
    np.testing.assert_allclose(scene.obstacle_center(packed, 2, 2.0)[1], [1, 0, 0])


def test_clearances_hand_case():
    robot = cr.load_robot("icasbot")
    X = np.array([0.0, 0.0, 0.3, 0, 0, 0])
    packed = pack_obstacles((Obstacle.static([0.3, 0.0, 0.3], 0.025),))
    ee, cab = scene.clearances(X, 0.0, robot.anchors, robot.attachments, packed, robot.ee_radius)
    assert ee[0] == pytest.approx(0.3 - robot.ee_radius - 0.025)
    # cable 3 runs from (a/√3, a, 0) to (2b/√3, 0, 0.3): distance by the line formula
    a1, a2 = robot.anchors[2], X[:3] + robot.attachments[2]
    c = np.array([0.3, 0.0, 0.3])
    t = np.clip((c - a1) @ (a2 - a1) / np.sum((a2 - a1) ** 2), 0, 1)
    assert cab[0, 2] == pytest.approx(np.linalg.norm(c - (a1 + t * (a2 - a1))) - 0.025)


@given(
    st.tuples(*(st.floats(-1, 1),) * 9).map(lambda v: np.array(v).reshape(3, 3)),
)
def test_segment_distance_is_the_nearest_point_of_the_segment(P):
    """Against a bounded scalar minimisation over the segment's parameter (scipy)."""
    from scipy.optimize import minimize_scalar

    from cablerobot.core.scene import segment_distance

    X1, X2, Xo = P
    res = minimize_scalar(lambda t: np.linalg.norm(X1 + t * (X2 - X1) - Xo), bounds=(0.0, 1.0),
                          method="bounded", options={"xatol": 1e-10})  # fmt: skip
    ends = min(np.linalg.norm(X1 - Xo), np.linalg.norm(X2 - Xo))
    assert segment_distance(X1, X2, Xo) == pytest.approx(min(res.fun, ends), abs=1e-7)
