import dataclasses
import json
import math

import numpy as np
import pytest

import cablerobot as cr
from cablerobot.dlcc import (
    check_constraints,
    dlcc,
    evaluate,
    optimize_gains,
    static_goal_bound,
    static_goal_limit,
)


def test_dlcc_matches_the_static_torque_bound_on_a_quasi_static_motion():
    # Oracle: a slow, long motion that settles at the goal, where the static torque r T binds;
    # tensions scale with the total mass, so the bound is τ_s / (r T / m) − m_ee.
    sc = cr.load_scenario("sec41-table4").with_changes(
        goal=[0, 0, 0.15, 0, 0, 0], duration=30.0,
        regulator=cr.LQRSettings(q_pos=1.0, q_vel=4.0, r=1.0),
    )  # fmt: skip
    T = sc.robot.static_tensions(sc.goal)
    hand = min(0.75 / (0.015 * T / sc.robot.mass)) - sc.robot.mass
    assert static_goal_bound(sc) == pytest.approx(hand, rel=1e-12)
    res = dlcc(sc, resolution=0.01, max_payload=hand + 1.0, step=0.5)
    assert abs(res.dlcc - hand) <= 0.01
    # the answer is the feasible end of the final bracket: never above the bound, and a
    # payload the robot carries
    assert res.dlcc <= hand
    assert evaluate(sc, res.dlcc).feasible
    assert res.binding.constraint == "torque"
    assert res.binding.time > 5.0  # at the goal, not during the motion


def _holds(sc, payload):
    """Whether the robot at rest at the goal holds ``payload`` within its tension limits and
    stall torques (the oracle of the static bounds)."""
    robot = sc.robot
    try:
        T = robot.inverse_dynamics(sc.goal, np.zeros(6), np.zeros(6), payload,
                                   sc.distribution_method())  # fmt: skip
    except cr.WrenchInfeasibleError:  # no tensions within the limits hold it (a singular
        return False  # goal raises its own PoseError, which this oracle must not hide)
    inside = np.all(T <= robot.t_max) and np.all(T >= robot.t_min)
    return bool(inside and np.all(robot.drum_radius * np.abs(T) <= robot.stall_torque))


@pytest.mark.parametrize(("name", "stall", "cause"), [
    ("robocrane-regulation", None, "tension"),  # six cables: the closed form
    ("ipanema1-regulation", None, "tension"),  # eight: the distribution, by bisection
    ("ipanema1-regulation", 16.0, "torque"),
])  # fmt: skip
def test_the_static_goal_limit_is_where_the_goal_stops_being_held(name, stall, cause):
    sc = cr.load_scenario(name)
    if stall is not None:
        sc = sc.with_changes(robot=sc.robot.with_changes(stall_torque=np.full(8, stall)))
    limit = static_goal_limit(sc)
    assert limit.cause == cause and limit.payload > 1.0
    assert _holds(sc, limit.payload * (1 - 1e-5)) and not _holds(sc, limit.payload * (1 + 1e-5))
    if sc.robot.n_cables > 6:
        # the tensions are not proportional to the mass there: scaling the empty robot's, as
        # for six cables, misses (by +50 % at the tension limit, by −75 % at 16 N·m)
        robot = sc.robot
        T = robot.static_tensions(sc.goal)
        scaled = min(robot.stall_torque / (robot.drum_radius * T / robot.mass)) - robot.mass
        assert abs(scaled - limit.payload) > 0.2 * limit.payload


def test_a_static_limit_that_nothing_reaches_is_inf_with_no_cause():
    sc = cr.load_scenario("ipanema1-regulation")
    free = sc.robot.with_changes(t_max=np.inf, stall_torque=np.full(8, 1e12))
    # no tension limit, motors that would hold 1e12 N m: nothing binds below STATIC_SEARCH_LIMIT
    assert static_goal_limit(sc.with_changes(robot=free)) == (np.inf, "none")


def test_printed_table4_gains_violate_the_torque_line_at_once():
    res = dlcc(cr.load_scenario("sec41-table4"), resolution=0.05, max_payload=1.0)
    assert res.dlcc == 0.0
    assert res.binding.constraint == "torque" and res.binding.time < 0.1
    assert "DLCC = 0" in res.describe()


def test_optimised_gains_beat_the_baseline_and_the_obstacle_cannot_raise_the_dlcc():
    opt = dlcc(cr.load_scenario("sec41-optimized"), resolution=0.02)
    base = dlcc(cr.load_scenario("sec41-baseline"), resolution=0.02, max_payload=2.0)
    assert opt.dlcc >= 1.5 * base.dlcc and opt.dlcc > 3.0
    obst = cr.load_scenario("sec42-midpath")
    with_obstacle = dlcc(obst, resolution=0.02)
    # an obstacle adds a constraint: within the bisection's resolution the DLCC cannot rise
    # (the paper's drop to 2.5 kg is not reproduced: here the static torque near the goal binds
    # with and without it, see the reproduce report)
    assert with_obstacle.dlcc <= opt.dlcc + 0.02
    assert with_obstacle.binding.constraint == "torque"
    at = cr.simulate(obst, payload=with_obstacle.dlcc, warn=False)
    assert not at.summary["obstacles"]["collided"]  # bypassed
    assert cr.simulate(obst, payload=with_obstacle.dlcc, avoidance=False, warn=False).summary[
        "obstacles"
    ]["collided"]  # and it was in the way


def test_constraints_are_each_detected():
    sc = cr.load_scenario("sec41-optimized")
    ok = evaluate(sc, 1.0)
    assert ok.feasible and all(v > 0 for k, v in ok.margins.items() if v is not None)
    heavy = evaluate(sc, 6.0)
    assert not heavy.feasible and heavy.violations[0].constraint == "torque"
    short = evaluate(sc.with_changes(duration=1.0), 1.0)
    assert [v.constraint for v in short.violations] == ["accuracy"]
    r = cr.simulate(cr.load_scenario("sec32-ee-o1"), avoidance=False, warn=False)
    names = [v.constraint for v in check_constraints(cr.load_scenario("sec32-ee-o1"), r)[0]]
    assert "clearance" in names


def test_a_torque_beyond_the_no_load_speed_is_named_and_its_summary_is_strict_json():
    # drums that may not turn faster than 0.02 rad/s: the move drives them past it at once,
    # where the envelope gives no torque in the wanted direction (no finite share)
    sc = cr.load_scenario("sec41-optimized")
    sc = sc.with_changes(robot=dataclasses.replace(sc.robot, no_load_speed=np.full(6, 0.02)))
    r = cr.simulate(sc, warn=False)
    violations, margins = check_constraints(sc, r)
    torque = violations[0]
    assert torque.constraint == "torque" and torque.value is None
    assert "beyond the no-load speed" in torque.detail
    assert margins["torque"] is None and margins["accuracy"] > 0
    text = json.dumps(r.summary, allow_nan=False)  # summary.json is strict JSON
    assert '"constraint": "torque"' in text


def test_gain_search_on_a_small_grid():
    sc = cr.load_scenario("sec41-table4")
    g = optimize_gains(sc, qz=(5.0, 100.0), qo=(5.0,), qv=(10.0,), resolution=0.1)
    assert len(g.table) == 2
    assert g.best_dlcc == max(row["dlcc"] for row in g.table)
    assert g.best.q_pos[2] == 5.0  # the soft vertical weight carries more


def test_a_gain_search_starts_one_pool_and_closes_it(monkeypatch):
    # every candidate's DLCC runs on the one engine the search opened (a pool per candidate
    # paid 36 worker starts on the default grid), and the search closes it
    import cablerobot.engine as eng

    made, closed = [], []

    class Counting(eng.LocalEngine):
        def __init__(self, n_workers=None):
            super().__init__(n_workers)
            made.append(self)

        def close(self):
            closed.append(self)
            super().close()

    monkeypatch.setattr(eng, "LocalEngine", Counting)
    sc = cr.load_scenario("sec31-qz50").with_changes(duration=0.5)
    g = optimize_gains(sc, qz=(1.0, 5.0), qo=(1.0,), qv=(1.0, 10.0), resolution=0.5,
                       max_payload=1.0, step=0.5, n_workers=2)  # fmt: skip
    assert len(g.table) == 4
    assert len(made) == 1 and closed == made


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"resolution": -0.01}, "resolution"),
        ({"resolution": math.nan}, "resolution"),
        ({"resolution": 0.0}, "resolution"),
        ({"max_payload": 0.2, "step": 0.5}, "holds no grid step"),
        ({"step": 0.001, "resolution": 0.01}, "finer than the resolution"),
    ],
)
def test_bad_search_arguments(kwargs, match):
    with pytest.raises(cr.ConfigError, match=match):
        dlcc(cr.load_scenario("sec41-optimized"), **kwargs)


def test_scan_reports_margins_for_every_grid_point():
    res = dlcc(cr.load_scenario("sec41-optimized"), resolution=0.25, step=1.0, max_payload=5.0)
    assert [e.payload for e in res.scan] == list(np.arange(0.0, 5.01, 1.0))
    assert all(set(e.margins) == {"torque", "tension", "accuracy", "clearance"} for e in res.scan)
