"""Escapes of the barrier filter from a stall (core.escape): the predicted way and the via pose."""

import dataclasses

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import cablerobot as cr
from cablerobot.core import escape, predicted_way, scene
from cablerobot.obstacles import Obstacle


def _base():
    from cablerobot import campaign_hard as ch

    return ch.base_scenario("cbf")


def _way(sc, X, Xd, X_t, obstacles, t=0.0):
    """``way_clear`` for ``sc``'s model with ``obstacles`` at time ``t``."""
    sc = sc.with_changes(obstacles=tuple(obstacles))
    ci = sc.core_inputs(True)
    geo = scene.scene_geometry(np.asarray(X, float), t, ci.model_hat.anchors,
                               ci.model_hat.attachments, ci.obstacles)  # fmt: skip
    ww = predicted_way.way_work(sc.robot.n_cables, len(obstacles))
    return predicted_way.way_clear(np.asarray(X, float), np.asarray(Xd, float),
                                   np.asarray(X_t, float), ci.K, ci.model_hat.anchors,
                                   ci.model_hat.attachments, geo.centers, geo.velocities,
                                   ci.obstacles.radius, ci.avoid.ee_radius,
                                   ci.avoid.refuge_margin, ci.avoid.refuge_horizon,
                                   ww)  # fmt: skip


def _closed_loop(K, X, Xd, X_t, t):
    """The regulator's closed loop ``Ẍ = −K [X − X_t; Ẋ]`` at time ``t`` (scipy's RK45)."""
    f = lambda _, y: np.concatenate([y[6:], -K @ np.concatenate([y[:6] - X_t, y[6:]])])  # noqa: E731
    sol = solve_ivp(f, (0.0, t), np.concatenate([X, Xd]), rtol=1e-10, atol=1e-12)
    return sol.y[:6, -1]


START = np.array([0.1, 0.0, 0.45, 0, 0, 0])
TARGET = np.array([-0.25, 0.0, 0.45, 0, 0, 0])


@pytest.mark.parametrize("t", [1.6, 2.2, 2.8])
def test_an_obstacle_on_the_predicted_way_blocks_it_and_beside_it_not(t):
    # the way is the regulator's own closed loop (an independent integration here): an obstacle
    # where the end-effector will be at time t blocks it; the same obstacle 20 cm below that
    # point (z down: away from the cables, which rise to the anchors) leaves it clear
    sc = _base()
    K = sc.core_inputs(True).K
    on = _closed_loop(K, START, np.zeros(6), TARGET, t)[:3]
    assert np.linalg.norm(on - START[:3]) > 0.05  # the point is on the way, not at its start
    assert not _way(sc, START, np.zeros(6), TARGET, [Obstacle.static(on, 0.015)])
    below = on + np.array([0.0, 0.0, 0.2])
    assert _way(sc, START, np.zeros(6), TARGET, [Obstacle.static(below, 0.015)])


def test_a_moving_obstacle_blocks_the_way_where_it_will_be_not_where_it_is():
    # the obstacle starts 20 cm below the way's midpoint and rises into it at 0.16 m/s: it
    # blocks the way by the time the end-effector passes (the static one there did not)
    sc = _base()
    K = sc.core_inputs(True).K
    mid = _closed_loop(K, START, np.zeros(6), TARGET, 1.2)[:3]
    below = mid + np.array([0.0, 0.0, 0.2])
    assert not _way(sc, START, np.zeros(6), TARGET,
                    [Obstacle.moving(below, [0.0, 0.0, -0.16], 0.015)])  # fmt: skip
    # moving away instead: clear
    assert _way(sc, START, np.zeros(6), TARGET, [Obstacle.moving(below, [0.0, 0.0, 0.1], 0.015)])


def test_a_part_already_near_an_obstacle_may_keep_its_clearance_but_not_come_nearer():
    # a static obstacle 1.5 cm (clearance) beside the end-effector at the start: a way that
    # leaves it is clear, one that heads into it is not
    sc = _base()
    r_ee = sc.robot.ee_radius
    side = START[:3] + np.array([0.0, 0.0, r_ee + 0.015 + 0.015])
    obstacle = [Obstacle.static(side, 0.015)]
    assert _way(sc, START, np.zeros(6), TARGET, obstacle)
    into = START.copy()
    into[2] += 0.2
    assert not _way(sc, START, np.zeros(6), into, obstacle)


def _pinned(escape_on=True):
    """A hard-campaign case (seed 13, case 8): fleeing the wandering obstacle, the robot
    presses cable 4 onto the static obstacle beside its sweep and rests there, 35 cm short of
    its goal, under the barrier filter with refuges alone."""
    sc = _base()
    return sc.with_changes(
        start=[-0.14956, -0.05979, 0.52001, 0, 0, 0], goal=[0.12264, -0.06322, 0.23080, 0, 0, 0],
        obstacles=(Obstacle.moving([-0.12038, -0.12520, 0.32140], [0.16374, 0.12699, 0.15261],
                                   0.02244),
                   Obstacle.static([-0.44664, 0.06587, 0.11010], 0.01708),
                   Obstacle.path([1.63017, 2.35328, 3.37797],
                                 [[0.04911, -0.01571, 0.36135], [0.05826, 0.06624, 0.37144],
                                  [0.05671, -0.02257, 0.55039]], 0.03)),
        avoidance=dataclasses.replace(sc.avoidance, escape=escape_on),
    )  # fmt: skip


def test_a_robot_pinned_by_a_cable_escapes_by_via_poses_and_reaches_its_goal():
    held = cr.simulate(_pinned(escape_on=False), warn=False)
    freed = cr.simulate(_pinned(), warn=False)
    goal = np.asarray(_pinned().goal[:3])
    for r in (held, freed):
        assert r.summary["status"] == "ok"
        assert not r.summary["obstacles"]["collided"]
    # without the escape the robot rests far from its goal with a cable at its barrier
    assert np.linalg.norm(held.X[-1, :3] - goal) > 0.2
    assert np.abs(held.Xd[-1000:, :3]).max() < 0.01
    # with it, it ends as near as the unknown load lets the obstacle-free run end (3.3 cm)
    assert np.linalg.norm(freed.X[-1, :3] - goal) < 0.04
    # after the refuges' part (the wandering obstacle's first 1.7 s) the run without the
    # escape steers to the goal alone; the one with it steered to via poses for a while
    late = held.t > 3.0
    assert np.all(held.avoidance["target"][late] == goal)
    away = np.linalg.norm(freed.avoidance["target"][late] - goal, axis=1) > 1e-9
    assert 0.0 < away.mean() < 0.8


def test_the_escape_setting_round_trips_and_a_bad_one_names_its_field(tmp_path):
    from cablerobot.errors import ConfigError
    from cablerobot.obstacles import AvoidanceSettings
    from cablerobot.regulator import LQRSettings
    from cablerobot.scenario_writer import scenario_toml

    sc = _pinned(escape_on=False).with_changes(name="pinned")
    path = tmp_path / "pinned.toml"
    path.write_text(scenario_toml(sc, "icasbot"))
    assert cr.load_scenario(path).avoidance.escape is False
    sc_on = _pinned().with_changes(name="pinned")
    path.write_text(scenario_toml(sc_on, "icasbot"))
    assert cr.load_scenario(path).avoidance.escape is True
    with pytest.raises(ConfigError, match="escape"):
        AvoidanceSettings(safety_radius=0.25, alpha=1.0, weights=LQRSettings(10.0, 30.0, 1.0),
                          law="cbf", escape="yes")  # fmt: skip


def test_a_choice_is_spread_over_control_steps_one_way_each_and_its_chain_is_clear():
    # from the pinned robot's rest (the run without the escape), a choice begun at the stall
    # predicts one way per control step; the chain it ends with is held statically and every
    # way along it (from the stall, via by via, on to the goal) is clear, each recomputed here
    # from scratch buffers of its own
    from cablerobot.core.control import control_work
    from cablerobot.core.refuge import REFUGE_TENSION, holds_statically, refuge_work

    sc = _pinned()
    held = cr.simulate(_pinned(escape_on=False), warn=False)
    X, Xd = held.X[-1].copy(), held.Xd[-1].copy()
    ci = sc.core_inputs(True)
    geo = scene.scene_geometry(X, held.t[-1], ci.model_hat.anchors, ci.model_hat.attachments,
                               ci.obstacles)  # fmt: skip
    goal = np.asarray(sc.goal, float)
    n, m = sc.robot.n_cables, len(sc.obstacles)
    rw, ew, cw = refuge_work(n, ci.avoid.refuge_step), escape.escape_work(n, m), control_work(n)
    rw.chosen[0] = -1  # no refuge kept
    args = (X, Xd, goal, ci.K, ci.model_hat, ci.dist, ci.avoid, geo, ci.obstacles.radius, rw, ew,
            cw)  # fmt: skip
    for _ in range(escape.STALL_CHECKS - 1):
        escape.escape_into(*args)
        assert ew.phase[0] == escape.SEARCH_IDLE
    escape.escape_into(*args)  # the stall: its way to the goal is blocked, a choice begins
    assert ew.phase[0] == escape.SEARCH_ONE and ew.checks[0] == 0
    steps = 0
    while ew.phase[0] != escape.SEARCH_IDLE:
        before = int(ew.checks[0])
        escape.escape_search_into(goal, ci.K, ci.model_hat, ci.dist, ci.avoid,
                                  ci.obstacles.radius, rw, ew, cw)  # fmt: skip
        assert int(ew.checks[0]) - before <= escape.WAYS_PER_STEP
        steps += 1
        assert steps <= 20000  # the choice ends (600 ways, and a step per 8 failed candidates)
    assert steps > 5  # spread out: the choice takes more than a few ways
    n_via = int(ew.n_via[0])
    assert n_via in (1, 2)
    assert np.array_equal(rw.target, ew.chain[0])
    vias = [ew.chain[k].copy() for k in range(n_via)]
    floor = REFUGE_TENSION * ci.avoid.tension_floor
    for via in vias:
        assert holds_statically(via, ci.model_hat, ci.dist, floor, refuge_work(n, 0.05),
                                control_work(n))  # fmt: skip

    def way(a, ad, b):
        return predicted_way.way_clear(a, ad, b, ci.K, ci.model_hat.anchors,
                                       ci.model_hat.attachments, geo.centers, geo.velocities,
                                       ci.obstacles.radius, ci.avoid.ee_radius,
                                       ci.avoid.refuge_margin, ci.avoid.refuge_horizon,
                                       predicted_way.way_work(n, m))  # fmt: skip

    legs = [(X, Xd), *[(v, np.zeros(6)) for v in vias]]
    for (a, ad), b in zip(legs, [*vias, goal], strict=True):
        assert way(a, ad, b)
    assert not way(X, Xd, goal)  # the goal itself was blocked from the stall


@pytest.mark.parametrize("ceiling", [True, False])
def test_a_via_pose_above_the_ceiling_is_refused_and_below_it_kept(ceiling):
    from cablerobot.core import refuge
    from cablerobot.core.control import control_work

    sc = _base().with_changes(obstacles=(Obstacle.static([0.4, 0.4, 0.9], 0.02),))
    if not ceiling:
        sc = sc.with_changes(avoidance=dataclasses.replace(sc.avoidance, ceiling_gap=None))
    ci = sc.core_inputs(True)
    n = sc.robot.n_cables
    rw, ew, cw = (
        refuge.refuge_work(n, ci.avoid.refuge_step),
        escape.escape_work(n, 1),
        control_work(n),
    )
    ew.centers[0] = [0.4, 0.4, 0.9]  # the obstacle as at the stall: far from every via here
    goal = np.array([0.0, 0.0, 0.3, 0, 0, 0])
    W = np.zeros(6)
    # the campaign's ceiling: 8 cm below the anchors' plane (z down), rest from 1.6 cm below
    # it (Δ_max / k²); a via 5 cm below the anchors' plane is above it, one 15 cm below not
    top = sc.robot.anchors[:, 2].max()
    for depth, under in ((0.05, False), (0.15, True)):
        base = np.array([0.0, 0.0, top + depth, 0, 0, 0])
        got = escape._usable_via(W, base, np.zeros(3), goal, ci.model_hat, ci.dist, ci.avoid,
                                 ci.obstacles.radius, rw, ew, cw)  # fmt: skip
        np.testing.assert_array_equal(W[:3], base[:3])
        # held statically at both depths (the check below the ceiling is the one that differs)
        assert refuge.holds_statically(
            W, ci.model_hat, ci.dist, refuge.REFUGE_TENSION * ci.avoid.tension_floor, rw, cw
        )
        assert got == (under or not ceiling), depth
