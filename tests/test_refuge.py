"""Refuges of the barrier filter (core.refuge): the sweep geometry and the choice of target."""

import dataclasses
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import cablerobot as cr
from cablerobot.core import avoidance_cbf, refuge, scene
from cablerobot.core.control import control_work
from cablerobot.obstacles import Obstacle

coord = st.floats(-1, 1)
point = st.tuples(coord, coord, coord)


def _oracle(p0, p1, q0, q1):
    """Segment–segment distance from its two kinds of minimiser: the lines' common
    perpendicular where both its feet lie inside, else an end of one segment against the
    other (point–segment distances, ``core.scene``). The common perpendicular is solved in
    exact rational arithmetic on the given floats: solved in floating point and skipped where
    ill-conditioned, it missed the minimiser of a segment 8e-8 long (the code was right)."""
    a0, a1, b0, b1 = map(np.asarray, (p0, p1, q0, q1))
    ends = [scene.segment_distance(b0, b1, a0), scene.segment_distance(b0, b1, a1),
            scene.segment_distance(a0, a1, b0), scene.segment_distance(a0, a1, b1)]  # fmt: skip
    P0, P1, Q0, Q1 = ([Fraction(x) for x in v] for v in (p0, p1, q0, q1))
    d1 = [b - a for a, b in zip(P0, P1, strict=True)]
    d2 = [b - a for a, b in zip(Q0, Q1, strict=True)]
    r = [a - b for a, b in zip(P0, Q0, strict=True)]

    def dot(u, v):
        return sum(x * y for x, y in zip(u, v, strict=True))

    a, b, c, d, e = dot(d1, d1), dot(d1, d2), dot(d2, d2), dot(d1, r), dot(d2, r)
    den = a * c - b * b  # zero only for parallel (or point) segments: then an end is a minimiser
    if den != 0:
        s, t = (b * e - c * d) / den, (a * e - b * d) / den
        if 0 <= s <= 1 and 0 <= t <= 1:
            gap = [r[k] + s * d1[k] - t * d2[k] for k in range(3)]
            ends.append(float(dot(gap, gap)) ** 0.5)
    return min(ends)


@settings(max_examples=300, deadline=None)
@given(point, point, point, point)
# nearly parallel, sharing an end: a point picked along the overlap was 6e-8 off
@example((0.0, 0.0, 0.0), (0.0, 2.0**-24, 1.0), (0.0, 2.0**-24, 0.0), (0.0, 2.0**-24, 1.0))
# a segment 8e-8 long by the end of another: the minimiser lies inside both (3.44e-8)
@example((0.0, 0.0, -1.0), (1.0, 0.0, 0.0), (1.0, 0.0, -(2.0**-24)), (1.0, 2.0**-24, 0.0))
def test_the_segment_distance_is_the_least_of_its_candidates(p0, p1, q0, q1):
    d = refuge.segment_segment_distance(p0, p1, q0, q1)
    assert abs(d - _oracle(p0, p1, q0, q1)) <= 1e-9


@given(point, point, point)
def test_a_zero_length_segment_is_a_point(p0, p1, q):
    point_segment = scene.segment_distance(np.array(p0), np.array(p1), np.array(q))
    assert abs(refuge.segment_segment_distance(p0, p1, q, q) - point_segment) <= 1e-12
    assert refuge.segment_segment_distance(q, q, q, q) == 0.0


def test_crossing_segments_are_at_distance_zero_and_parallel_ones_at_their_gap():
    assert refuge.segment_segment_distance((-1, 0, 0), (1, 0, 0), (0, -1, 0), (0, 1, 0)) == 0.0
    d = refuge.segment_segment_distance((0, 0, 0), (1, 0, 0), (0.5, 0.3, 0), (3, 0.3, 0))
    assert abs(d - 0.3) < 1e-15


def _scene(obstacles, X):
    robot = cr.load_robot("icasbot")
    packed = cr.obstacles.pack_obstacles(obstacles)
    geo = scene.scene_geometry(np.asarray(X, float), 0.0, robot.anchors, robot.attachments,
                               packed)  # fmt: skip
    return robot, packed, geo


@pytest.mark.parametrize(
    ("center", "velocity", "nearest"),
    [([0.25, -0.2, 0.3], [-0.2, 0.15, -0.05], "cable"),  # across the cables
     ([0.3, -0.03, 0.45], [-0.3, 0.0, 0.0], "end-effector")],  # under the platform
)  # fmt: skip
def test_the_sweep_clearance_is_the_least_clearance_along_the_straight_sweep(center, velocity,
                                                                             nearest):  # fmt: skip
    # dense samples of the obstacle's straight motion, each through core.scene's clearances
    X = np.array([0.02, -0.03, 0.35, 0.0, 0.0, 0.0])
    ob = Obstacle.moving(center, velocity, 0.02)
    robot, packed, geo = _scene((ob,), X)
    H = 2.0
    got = refuge.sweep_clearance(X, geo.tips, robot.anchors, geo.centers, geo.velocities,
                                 packed.radius, robot.ee_radius, H)  # fmt: skip
    ee_least = cab_least = np.inf
    for t in np.linspace(0.0, H, 20001):
        ee, cab = scene.clearances(X, t, robot.anchors, robot.attachments, packed,
                                   robot.ee_radius)  # fmt: skip
        ee_least, cab_least = min(ee_least, ee.min()), min(cab_least, cab.min())
    least = min(ee_least, cab_least)
    # the samples are 0.1 mm of obstacle travel apart: the sampled least lies above the exact
    assert least - 1e-4 <= got <= least + 1e-12
    # the sweep passes near this pose, nearest to the part named: the comparison is not vacuous
    assert got < 0.1
    assert (ee_least < cab_least) == (nearest == "end-effector")


def _plan(sc, t=0.0):
    """``plan_target`` at the start of ``sc`` (its first control step), as the loop calls it."""
    ci = sc.core_inputs(True)
    geo = scene.scene_geometry(sc.start, t, ci.model_hat.anchors, ci.model_hat.attachments,
                               ci.obstacles)  # fmt: skip
    rw = refuge.refuge_work(sc.robot.n_cables, ci.avoid.refuge_step)
    refuge.plan_target(sc.start, sc.goal, sc.start, ci.model_hat, ci.dist, ci.avoid, geo,
                       ci.obstacles.radius, rw, control_work(sc.robot.n_cables))  # fmt: skip
    return rw, ci, geo


def _crossing(refuge_horizon=None):
    """A hard-campaign case (tuning seed 9, case 130): an obstacle rising across the robot's
    cables at 0.32 m/s and a static one beside a cable's sweep."""
    from cablerobot import campaign_hard as ch

    sc = ch.base_scenario("cbf")
    if refuge_horizon is None:
        refuge_horizon = ch.REFUGE_HORIZON
    return sc.with_changes(
        start=[-0.12124, -0.03901, 0.54501, 0, 0, 0], goal=[0.06531, 0.11497, 0.36311, 0, 0, 0],
        obstacles=(Obstacle.moving([0.24221, -0.01529, 0.71849], [-0.23519, 0.02995, -0.21585],
                                   0.03418),
                   Obstacle.static([0.16403, -0.09997, 0.32176], 0.02381)),
        avoidance=dataclasses.replace(sc.avoidance, refuge_horizon=refuge_horizon),
    )  # fmt: skip


def _rest_height(sc):
    """Least depth below the anchors' plane (z down) where ``sc``'s ceiling row admits rest,
    the ceiling's gap plus Δ_max / k² (the row at v = 0, ż = 0), by hand; −inf without one."""
    av = sc.avoidance
    if av.ceiling_gap is None:
        return -np.inf
    top = sc.robot.anchors[:, 2].max()
    return top + av.ceiling_gap + av.barrier_accel_error / av.barrier_rate**2


@pytest.mark.parametrize("ceiling", [True, False])
def test_the_lattice_is_usable_where_the_model_holds_it_with_twice_the_floor(ceiling):
    sc = _crossing()
    if not ceiling:
        sc = sc.with_changes(avoidance=dataclasses.replace(sc.avoidance, ceiling_gap=None))
    rw, _, _ = _plan(sc)
    floor = sc.avoidance.tension_floor
    model = sc.robot
    below = 0
    for c in range(rw.poses.shape[0]):
        P = rw.poses[c]
        centre = sc.goal if c < rw.offsets.shape[0] else sc.start
        np.testing.assert_allclose(P[:3] - centre[:3], rw.offsets[c % rw.offsets.shape[0]])
        np.testing.assert_array_equal(P[3:], sc.goal[3:])
        # the choice's cost term kept with the lattice: the pose's distance to the goal
        assert rw.goal_dist[c] == pytest.approx(np.linalg.norm(P[:3] - sc.goal[:3]), abs=1e-15)
        try:
            T = model.static_tensions(P, sc.assumed_payload)
        except cr.errors.PoseError:
            assert not rw.usable[c]
            continue
        held = T.min() >= refuge.REFUGE_TENSION * floor
        rests = P[2] >= _rest_height(sc) - 1e-12
        below += held and not rests
        assert rw.usable[c] == (held and rests), c
    assert 0 < rw.usable.sum() < rw.poses.shape[0]  # the check cuts somewhere here
    # the goal lies 0.36 m down and the lattice reaches 0.3 m up from it: held poses above the
    # campaign's ceiling exist, so the ceiling's part of the check is met here, not vacuous
    assert (below > 0) == ceiling


def test_the_ceiling_admits_rest_from_its_rows_rest_height_down():
    sc = _crossing()
    av = sc.core_inputs(True).avoid
    z = _rest_height(sc)
    for dz, rests in ((-1e-6, False), (1e-6, True), (-0.05, False), (0.2, True)):
        assert avoidance_cbf.rests_below_ceiling(np.array([0.0, 0.0, z + dz]), av) == rests, dz
    # and where no ceiling is set, everywhere
    off = sc.with_changes(avoidance=dataclasses.replace(sc.avoidance, ceiling_gap=None))
    av_off = off.core_inputs(True).avoid
    assert avoidance_cbf.rests_below_ceiling(np.array([0.0, 0.0, -1.0]), av_off)


def test_a_clear_goal_is_kept_and_a_swept_one_gives_way_to_the_nearest_clear_refuge():
    quiet = _crossing().with_changes(obstacles=(Obstacle.static([0.3, 0.3, 0.7], 0.02),))
    rw, _, _ = _plan(quiet)
    assert rw.chosen[0] == -1
    np.testing.assert_array_equal(rw.target, quiet.goal)
    sc = _crossing()
    rw, ci, geo = _plan(sc, t=0.5)
    A, av = ci.model_hat.anchors, ci.avoid

    def clear(P, tips):
        return refuge.sweep_clearance(P, tips, A, geo.centers, geo.velocities, ci.obstacles.radius,
                                      av.ee_radius, av.refuge_horizon)  # fmt: skip

    assert clear(sc.goal, rw.goal_tips) < av.refuge_margin  # the case's point: the goal is swept
    c = rw.chosen[0]
    assert c >= 0 and rw.usable[c] and clear(rw.poses[c], rw.tips[c]) >= av.refuge_margin
    np.testing.assert_array_equal(rw.target, rw.poses[c])

    def cost(P):
        return np.linalg.norm(P[:3] - sc.goal[:3]) + np.linalg.norm(P[:3] - sc.start[:3])

    others = [cost(rw.poses[k]) for k in range(rw.poses.shape[0])
              if rw.usable[k] and clear(rw.poses[k], rw.tips[k]) >= av.refuge_margin]  # fmt: skip
    assert cost(rw.poses[c]) == min(others)


def test_a_refuge_keeps_the_cables_clear_of_an_obstacle_the_filter_alone_lets_strike():
    # the filter alone flees the rising obstacle and it strikes a cable; steering to a refuge
    # above its path, the robot lets it pass and returns to the goal
    sc = _crossing()
    alone = cr.simulate(_crossing(0.0), warn=False)
    steered = cr.simulate(sc, warn=False)
    assert alone.summary["obstacles"]["collided"]
    assert not steered.summary["obstacles"]["collided"] and steered.summary["status"] == "ok"
    assert steered.summary["final_position_error_norm"] < 0.01
    # the log shows where it steered: the goal without refuges, a lattice pose for a while
    # with them, the goal again at the end
    np.testing.assert_array_equal(
        alone.avoidance["target"], np.tile(sc.goal[:3], (len(alone.t), 1))
    )
    assert alone.summary["obstacles"]["refuge_time"] == 0.0
    away = np.any(steered.avoidance["target"] != sc.goal[:3], axis=1)
    assert steered.summary["obstacles"]["refuge_time"] == away.sum() * sc.dt > 0.1
    np.testing.assert_array_equal(steered.avoidance["target"][-1], sc.goal[:3])
    step = sc.avoidance.refuge_step

    def on_lattice(p):
        # 3 × 3 × 5 points round the goal or the start, spacing step
        for centre in (sc.goal[:3], sc.start[:3]):
            n = (p - centre) / step
            if np.allclose(n, np.round(n), atol=1e-9) and np.all(np.abs(np.round(n)) <= [1, 1, 2]):
                return True
        return False

    assert all(on_lattice(p) for p in np.unique(steered.avoidance["target"][away], axis=0))


def test_the_refuge_settings_round_trip_through_a_scenario_file(tmp_path):
    from cablerobot.scenario_writer import scenario_toml

    sc = _crossing().with_changes(name="crossing")
    av = dataclasses.replace(sc.avoidance, refuge_horizon=2.5, refuge_margin=0.02,
                             refuge_step=0.1)  # fmt: skip
    path = tmp_path / "refuge.toml"
    path.write_text(scenario_toml(sc.with_changes(avoidance=av), "icasbot"))
    again = cr.load_scenario(path).avoidance
    assert (again.refuge_horizon, again.refuge_margin, again.refuge_step) == (2.5, 0.02, 0.1)


@pytest.mark.parametrize(("key", "value"), [("refuge_horizon", -1.0), ("refuge_margin", -0.01),
                                          ("refuge_step", 0.0),
                                          ("refuge_horizon", float("nan"))])  # fmt: skip
def test_bad_refuge_settings_name_their_field(key, value):
    from cablerobot.errors import ConfigError
    from cablerobot.obstacles import AvoidanceSettings
    from cablerobot.regulator import LQRSettings

    with pytest.raises(ConfigError, match=key):
        AvoidanceSettings(safety_radius=0.25, alpha=1.0, weights=LQRSettings(10.0, 30.0, 1.0),
                          law="cbf", **{key: value})  # fmt: skip


def test_a_redundant_robot_gets_its_lattice_from_its_own_tension_distribution():
    # eight cables: the static check goes through the controller's distribution (a QP here),
    # whose tensions stay within the robot's limits; every usable pose is held by them
    from cablerobot.obstacles import AvoidanceSettings
    from cablerobot.regulator import LQRSettings

    sc = cr.load_scenario("ipanema1-regulation")
    av = AvoidanceSettings(safety_radius=0.3, alpha=1.0, weights=LQRSettings(10.0, 30.0, 1.0),
                           law="cbf", refuge_horizon=2.0)  # fmt: skip
    far = Obstacle.static([*(sc.goal[:2] + 2.0), sc.goal[2]], 0.05)
    sc = sc.with_changes(avoidance=av, obstacles=(far,))
    rw, _, _ = _plan(sc)
    assert rw.chosen[0] == -1  # the goal is clear
    assert rw.usable.sum() > 0
    for c in np.flatnonzero(rw.usable):
        T = sc.robot.static_tensions(rw.poses[c], sc.assumed_payload)
        assert T.min() >= refuge.REFUGE_TENSION * av.tension_floor - 1e-9
