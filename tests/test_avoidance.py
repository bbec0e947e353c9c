"""Avoidance dispatch, bad input and the paper's avoidance cases (core.avoidance)."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import strategies as st

import cablerobot as cr
from cablerobot.core import avoidance as av
from cablerobot.core import scene
from cablerobot.obstacles import AvoidanceSettings, Obstacle, pack_obstacles
from cablerobot.scenario_writer import scenario_toml

vec = st.tuples(*(st.floats(-1, 1),) * 3).map(np.array)


def test_reused_workspace_gives_the_fresh_answer():
    # the control loop reuses one workspace: nothing from an earlier sample may leak into the next
    sc = cr.load_scenario("sec32-ee-o1")
    r = sc.robot
    obs = pack_obstacles((*sc.obstacles, Obstacle.moving([0.3, 0.0, 0.2], [-0.1, 0.0, 0.0], 0.025)))
    # a small safety sphere, so that random poses fall both inside and outside it
    sc = sc.with_changes(avoidance=dataclasses.replace(sc.avoidance, safety_radius=0.12))
    avoid = sc.packed_avoidance(True)
    K = sc.regulator.gain()
    work = av.avoidance_workspace(2, r.n_cables)
    rng = np.random.default_rng(3)
    active = 0
    for k in range(40):
        X = np.array([*rng.uniform(-0.15, 0.15, 2), rng.uniform(0.05, 0.4), 0, 0, 0])
        Xd = rng.normal(scale=0.3, size=6)
        t = 0.1 * k
        geometry = scene.scene_geometry(X, t, r.anchors, r.attachments, obs)
        av.avoidance_input_into(X, Xd, sc.start, sc.goal, K, r.anchors, obs, avoid, geometry, work)
        fresh, _, _ = av.avoidance_input(X, Xd, sc.start, sc.goal, K, r.anchors, obs, avoid,
                                         geometry)  # fmt: skip
        for key in ("u", "u_main", "ee_active", "cable_active", "setpoints"):
            np.testing.assert_array_equal(getattr(work, key), getattr(fresh, key), err_msg=key)
        active += bool(work.ee_active.any() or work.cable_active.any())
    assert 5 < active < 40  # both paths were exercised, in alternation


# -- bad input -------------------------------------------------------------------------------


def test_obstacle_bad_input():
    with pytest.raises(cr.ConfigError, match=r"radius: must be positive"):
        Obstacle.static([0, 0, 0.3], -0.01)
    with pytest.raises(cr.ConfigError, match="waypoints out of time order"):
        Obstacle.path([0.0, 2.0, 1.0], [[0, 0, 0]] * 3, 0.02)
    with pytest.raises(cr.ConfigError, match=r"velocity: .*non-finite"):
        Obstacle.moving([0, 0, 0], [0, math.nan, 0], 0.02)
    with pytest.raises(cr.ConfigError, match="law"):
        AvoidanceSettings(0.2, 1.0, cr.LQRSettings(10, 1, 1), law="potential-field")


def test_obstacle_overlapping_the_start_is_rejected():
    sc = cr.load_scenario("sec32-ee-o1")
    with pytest.raises(cr.PoseError, match="overlaps the end-effector sphere at the start"):
        sc.with_changes(obstacles=(Obstacle.static(sc.start[:3] + np.array([0.05, 0, 0]), 0.025),))
    with pytest.raises(cr.PoseError, match="overlaps cable"):
        mid = 0.5 * (sc.robot.anchors[0] + sc.start[:3] + sc.robot.attachments[0])
        sc.with_changes(obstacles=(Obstacle.static(mid, 0.02),))


def test_scenario_file_obstacle_errors(tmp_path):
    text = (cr.presets.resolve("sec32-ee-o1", "scenarios")).read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("radius = 0.025", "radius = 0.025\nwaypoints = [[0, 0, 0, 0]]"))
    with pytest.raises(cr.ConfigError, match="either center"):
        cr.load_scenario(bad)
    bad.write_text(text.replace("safety_radius = 0.2 ", "safety_radus = 0.2 "))
    with pytest.raises(cr.ConfigError, match=r"unknown field.*safety_radus"):
        cr.load_scenario(bad)


# -- the paper's cases -----------------------------------------------------------------------


@pytest.fixture(scope="module")
def runs():
    out = {}
    for name in ("sec32-ee-o1", "sec32-cable", "sec33-moving"):
        sc = cr.load_scenario(name)
        out[name] = (
            sc,
            cr.simulate(sc, avoidance=False, warn=False),
            cr.simulate(sc, warn=False),
        )
    return out


def test_o1_collides_without_avoidance_and_is_bypassed_with(runs):
    _, off, on = runs["sec32-ee-o1"]
    assert off.summary["obstacles"]["collided"] and off.summary["obstacles"]["min_clearance"] < 0
    o = on.summary["obstacles"]
    assert not o["collided"] and o["min_clearance"] >= 0.025
    assert on.summary["min_tension"] > 0  # no slack was needed to get round


def test_moving_obstacle_is_bypassed(runs):
    _, _, on = runs["sec33-moving"]
    o = on.summary["obstacles"]
    assert o["min_clearance"] >= 0.025 and not o["collided"]
    assert on.summary["final_position_error_norm"] < 0.03  # the Section 3.1 sag, not avoidance


def test_cable_case_keeps_the_cable_off_the_obstacle(runs):
    sc, off, on = runs["sec32-cable"]
    o = on.summary["obstacles"]
    assert o["min_cable_clearance"] >= 0.025 and not o["collided"]
    assert o["min_cable_clearance"] > off.summary["obstacles"]["min_cable_clearance"] + 0.015
    # the goal pose itself holds cable 1 closer than the margin (and the Section 3.1 load sags
    # it closer still): the run stops short of it, with the cable at the standoff
    goal_clear = scene.clearances(
        sc.goal, on.t[-1], sc.robot.anchors, sc.robot.attachments, sc.packed_obstacles(),
        sc.robot.ee_radius,
    )[1].min()  # fmt: skip
    assert goal_clear < sc.avoidance.effective_margin
    assert o["min_cable_clearance"] > goal_clear + 0.002
    assert 0.01 < on.summary["final_position_error_norm"] < 0.05


def test_paper_law_is_available_and_differs(runs):
    sc, _, guarded = runs["sec32-ee-o1"]
    paper = cr.simulate(
        sc.with_changes(avoidance=dataclasses.replace(sc.avoidance, law="paper", alpha=1.0)),
        warn=False,
    )
    assert paper.summary["obstacles"]["avoidance"] == "on"
    assert not np.allclose(paper.X, guarded.X)


def test_stop_on_collision():
    sc = cr.load_scenario("sec32-ee-o1").with_changes(stop_on_collision=True)
    r = cr.simulate(sc, avoidance=False, warn=False)
    assert r.summary["status"] == "collision"
    assert r.t[-1] == pytest.approx(r.summary["obstacles"]["first_collision_time"])


def test_guarded_rows_hold_at_the_command_so_the_give_way_starts_without_a_jump():
    # the give way penalises the rows its result crosses; a row the guarded command itself broke
    # (a later threat's guard, a fade-in weight) made the command jump the moment a tension
    # first touched the floor (0.3 m/s² in one sample on a campaign case)
    from cablerobot.core.control import feedback_linearization
    from cablerobot.core.give_way import give_way
    from cablerobot.core.kinematics import cable_state

    sc = cr.load_scenario("sec32-ee-o1")
    r = sc.robot
    obs = pack_obstacles((Obstacle.static([0.05, 0.0, 0.3], 0.03),
                          Obstacle.moving([0.3, 0.0, 0.2], [-0.1, 0.0, 0.0], 0.025)))  # fmt: skip
    sc = sc.with_changes(avoidance=dataclasses.replace(sc.avoidance, law="guarded"))
    avoid, K = sc.packed_avoidance(True), sc.regulator.gain()
    model = r.model(sc.assumed_payload)
    rng = np.random.default_rng(11)
    checked = 0
    for k in range(60):
        X = np.array([*rng.uniform(-0.15, 0.15, 2), rng.uniform(0.1, 0.4), 0, 0, 0])
        Xd = rng.normal(scale=0.2, size=6)
        Xd[3:] *= 0.1
        geometry = scene.scene_geometry(X, 0.1 * k, r.anchors, r.attachments, obs)
        work, near, n_bound = av.avoidance_input(X, Xd, sc.start, sc.goal, K, r.anchors, obs,
                                                 avoid, geometry)  # fmt: skip
        if not near or n_bound < 2:
            continue
        E, b = work.limits[:n_bound], work.bounds[:n_bound]
        assert np.all(E @ work.u <= b + 1e-12), k
        T_u, tau_u, ok, res = feedback_linearization(X, Xd, work.u, model, sc.distribution())
        assert ok
        _, S, bias = cable_state(X, Xd, model.anchors, model.attachments)
        # a floor just above the lowest tension: the give way must move the command by little
        v, T, _, changed, ok2, _ = give_way(X, Xd, work.u, T_u, tau_u, res, model,
                                           sc.distribution(), T_u.min() + 1e-6, work.metric, E,
                                           b, work.weights, n_bound, S, bias)  # fmt: skip
        assert changed and ok2
        assert np.abs(v - work.u).max() < 1e-3, k
        assert T.min() >= T_u.min() + 1e-6 - 1e-9
        checked += 1
    assert checked >= 10


# -- the guarded law's command low-pass ------------------------------------------------------


def _guarded_settings(**changes):
    base = AvoidanceSettings(0.2, 1.0, cr.LQRSettings(10.0, 1.0, 1.0), **changes)
    return base.pack(0.02)


def test_command_low_pass_has_the_step_response_of_its_time_constant():
    # oracle: a first-order low-pass of time constant τ answers a unit step with 1 − e^(−t/τ);
    # the zero-order-hold filter approaches it as the period shrinks
    tau_s, h = 0.002, 1e-6
    avoid = _guarded_settings(command_smoothing=tau_s)
    work = av.avoidance_workspace(1, 2)
    T, tau = np.zeros(2), np.zeros(2)
    assert av.smooth_command_into(avoid, True, h, T, tau, work, False)  # starts from 0
    smoothed = True
    for _ in range(round(tau_s / h)):
        T[:], tau[:] = 1.0, -2.0
        smoothed = av.smooth_command_into(avoid, True, h, T, tau, work, smoothed)
    np.testing.assert_allclose(T, 1.0 - math.exp(-1.0), rtol=1e-3)
    np.testing.assert_allclose(tau, -2.0 * (1.0 - math.exp(-1.0)), rtol=1e-3)


def test_command_low_pass_starts_from_the_command_and_keeps_every_limit():
    avoid = _guarded_settings()
    work = av.avoidance_workspace(1, 6)
    rng = np.random.default_rng(5)
    first = rng.uniform(1.0, 40.0, 6)
    T = first.copy()
    assert av.smooth_command_into(avoid, True, 1e-3, T, np.zeros(6), work, False)
    np.testing.assert_array_equal(T, first)  # the first sample where the law acts passes
    smoothed, lo, hi = True, np.inf, -np.inf
    raw_steps, steps, last_raw, last = 0.0, 0.0, first.copy(), first.copy()
    for _ in range(200):
        # commands within [1, 40] N (the floor and a limit): so is every filtered one
        raw = rng.uniform(1.0, 40.0, 6)
        T = raw.copy()
        smoothed = av.smooth_command_into(avoid, True, 1e-3, T, np.zeros(6), work, smoothed)
        lo, hi = min(lo, T.min()), max(hi, T.max())
        raw_steps += np.abs(raw - last_raw).sum()
        steps += np.abs(T - last).sum()
        last_raw, last = raw, T
    assert 1.0 <= lo and hi <= 40.0
    # and it did smooth: with β = 1/3 each step moves a third of the way to the new command,
    # about a third of the raw draws' sample-to-sample variation
    assert steps < 0.5 * raw_steps


@pytest.mark.parametrize(
    "changes, near",
    [({}, False), ({"law": "paper"}, True), ({"law": "cbf"}, True),
     ({"command_smoothing": 0.0}, True)],
)  # fmt: skip
def test_command_low_pass_acts_only_where_the_guarded_law_acts(changes, near):
    avoid = _guarded_settings(**changes)
    work = av.avoidance_workspace(1, 3)
    for before in (False, True):
        T, tau = np.array([1.0, 2.0, 3.0]), np.array([0.1, 0.2, 0.3])
        assert not av.smooth_command_into(avoid, near, 1e-3, T, tau, work, before)
        np.testing.assert_array_equal(T, [1.0, 2.0, 3.0])
        np.testing.assert_array_equal(tau, [0.1, 0.2, 0.3])


def test_command_smoothing_is_checked_and_kept_in_scenario_files(tmp_path):
    with pytest.raises(cr.ConfigError, match="command_smoothing"):
        AvoidanceSettings(0.2, 1.0, cr.LQRSettings(10, 1, 1), command_smoothing=-0.001)
    sc = cr.load_scenario("sec32-cable")
    sc = sc.with_changes(avoidance=dataclasses.replace(sc.avoidance, command_smoothing=0.005))
    path = tmp_path / "s.toml"
    path.write_text(scenario_toml(sc, "icasbot"))
    assert cr.load_scenario(path).avoidance.command_smoothing == 0.005


@pytest.mark.parametrize("where", ["centre", "sphere"])
def test_the_set_point_offset_is_alpha_of_the_chosen_distance(where):
    # Eq. (9) under the paper's law: the temporary set point lies α(d) = c_α·d from the
    # end-effector, d the obstacle's distance from its centre or, "sphere", from its sphere
    sc = cr.load_scenario("sec32-ee-o1")
    r = sc.robot
    av_set = dataclasses.replace(sc.avoidance, law="paper", alpha=0.5, alpha_distance=where)
    avoid = av_set.pack(r.ee_radius)
    obs = pack_obstacles(sc.obstacles)
    c = sc.obstacles[0].points[0]  # a static sphere
    for d in (0.6 * av_set.safety_radius, 0.9 * av_set.safety_radius):
        X = np.array([*(c + d * np.array([0.0, 0.6, 0.8])), 0.0, 0.0, 0.0])
        geometry = scene.scene_geometry(X, 0.0, r.anchors, r.attachments, obs)
        work, _, _ = av.avoidance_input(X, np.zeros(6), sc.start, sc.goal, sc.regulator.gain(),
                                        r.anchors, obs, avoid, geometry)  # fmt: skip
        assert work.ee_active[0] == 1.0
        offset = np.linalg.norm(work.setpoints[0] - X[:3])
        dist = d if where == "centre" else max(d - r.ee_radius, 0.0)
        assert offset == pytest.approx(0.5 * dist, rel=1e-12)


def test_the_alpha_distance_is_the_centre_unless_set(tmp_path):
    av = cr.load_scenario("sec33-moving").avoidance
    assert av.alpha_distance == "centre" and av.pack(0.1).alpha_offset == 0.0  # Eq. (9)
    # the same under every law: measured from the sphere, the hard campaign lost 31 of 2800
    assert dataclasses.replace(av, law="cbf").pack(0.1).alpha_offset == 0.0
    assert dataclasses.replace(av, alpha_distance="sphere").pack(0.07).alpha_offset == 0.07
    with pytest.raises(cr.ConfigError, match="alpha_distance"):
        dataclasses.replace(av, alpha_distance="surface")
    # written only where it is not the default, and read back
    sc = cr.load_scenario("sec33-moving")
    for value in ("centre", "sphere"):
        f = tmp_path / f"{value}.toml"
        changed = sc.with_changes(avoidance=dataclasses.replace(av, alpha_distance=value))
        text = scenario_toml(changed, sc.robot.name)
        assert ("alpha_distance" in text) == (value == "sphere")
        f.write_text(text)
        assert cr.load_scenario(f).avoidance.alpha_distance == value
    f.write_text(f.read_text().replace('alpha_distance = "sphere"', 'alpha_distance = "rim"'))
    with pytest.raises(cr.ConfigError, match=r"avoidance\.alpha_distance"):
        cr.load_scenario(f)


def test_the_slide_keeps_no_hand_unless_set(tmp_path):
    sc = cr.load_scenario("sec33-moving")
    av = sc.avoidance
    assert av.slide_hand is False and av.pack(0.1).slide_hand is False
    with pytest.raises(cr.ConfigError, match="slide_hand: the barrier filter's"):
        dataclasses.replace(av, slide_hand=True)  # sec33-moving runs the guarded law
    av = dataclasses.replace(av, law="cbf")
    assert dataclasses.replace(av, slide_hand=True).pack(0.1).slide_hand is True
    with pytest.raises(cr.ConfigError, match="slide_hand"):
        dataclasses.replace(av, slide_hand="yes")
    # written only where set, and read back
    for value in (False, True):
        f = tmp_path / f"{value}.toml"
        text = scenario_toml(sc.with_changes(avoidance=dataclasses.replace(av, slide_hand=value)),
                             sc.robot.name)  # fmt: skip
        assert ("slide_hand" in text) == value
        f.write_text(text)
        assert cr.load_scenario(f).avoidance.slide_hand is value
    f.write_text(f.read_text().replace("slide_hand = true", "slide_hand = 1"))
    with pytest.raises(cr.ConfigError, match=r"avoidance\.slide_hand"):
        cr.load_scenario(f)
