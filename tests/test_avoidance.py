import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import cablerobot as cr
from cablerobot.core import avoidance as av
from cablerobot.core.control import feedback_linearization, tension_feasible_command
from cablerobot.core.linalg import lower_bounded_lsq
from cablerobot.obstacles import AvoidanceSettings, Obstacle, pack_obstacles

vec = st.tuples(*(st.floats(-1, 1),) * 3).map(np.array)


@given(vec, vec, vec)
def test_tangent_is_unit_and_perpendicular_to_obstacle_direction(V1, V2, V1f):
    n, _ = av.tangent_direction(V1, V2, V1f)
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
    n, got = av.tangent_direction(np.array(V1, float), np.array(V2, float), np.array(V1f, float))
    assert got == case
    assert np.all(np.isfinite(n)) and abs(np.linalg.norm(n) - 1) < 1e-12


@given(vec, vec, vec, vec)
def test_guarded_slide_direction_is_perpendicular(V2, to_anchors, to_goal, V1):
    n = av.slide_direction(V2, to_anchors, to_goal, V1, -to_goal)
    assert np.all(np.isfinite(n)) and abs(np.linalg.norm(n) - 1) < 1e-9
    if np.linalg.norm(V2) > 1e-6:
        assert abs(n @ V2) / np.linalg.norm(V2) < 1e-9


@pytest.mark.parametrize("rho", [0.0, 0.15])
def test_adaptive_gains_continuous_at_RR_and_bounded(rho):
    RR, d_ie, floor = 0.2, 0.3, 0.01
    ko_in, ke_in = av.adaptive_gains(d_ie, RR - 1e-9, RR, floor, rho)
    ko_out, ke_out = av.adaptive_gains(d_ie, RR, RR, floor, rho)
    assert (ko_out, ke_out) == (0.0, 1.0)
    assert abs(ko_in) < 1e-6 and abs(ke_in - 1) < 1e-6
    # Eq. (17) with rho = 0: k_o = √(d_ie/4d)(RR−d)/RR, k_e = d/RR
    if rho == 0.0:
        ko, ke = av.adaptive_gains(d_ie, 0.1, RR, floor, 0.0)
        assert ko == pytest.approx(math.sqrt(0.3 / 0.4) * 0.5) and ke == pytest.approx(0.5)
    ko_0, _ = av.adaptive_gains(d_ie, 0.0, RR, floor, rho)
    assert np.isfinite(ko_0) and ko_0 <= math.sqrt(d_ie / (4 * floor)) * (1 + rho / (RR - rho))


def test_projection_and_lever_rule_hand_case():
    X1, X2 = np.zeros(3), np.array([0.0, 0.0, 1.0])
    Xo = np.array([0.1, 0.0, 0.5])
    t, Xm, dist = av.segment_projection(X1, X2, Xo)
    assert t == pytest.approx(0.5) and np.allclose(Xm, [0, 0, 0.5]) and dist == pytest.approx(0.1)
    # V1c = (0.1, 0, 0), V2c = (0, 0, −0.5): V3c ∝ +ŷ; δ = α_c d = 2 × 0.1; lever 1/t = 2
    shift, ok = av.cable_setpoint_shift(X1, X2, Xo, 2.0, 0.05)
    assert ok and np.allclose(shift, [0.0, 0.4, 0.0])
    # beyond the attachment (t > 1) or at the anchor (t < t_min): not applicable, zero shift
    assert not av.cable_setpoint_shift(X1, X2, np.array([0.1, 0, 1.5]), 2.0, 0.05)[1]
    assert not av.cable_setpoint_shift(X1, X2, np.array([0.1, 0, 0.01]), 2.0, 0.05)[1]
    # distance to the segment is to its nearest end beyond it
    assert av.segment_projection(X1, X2, np.array([0.0, 0.3, 1.4]))[2] == pytest.approx(0.5)


def test_obstacle_motion_static_moving_and_waypoints():
    obs = (
        Obstacle.static([1, 2, 3], 0.1),
        Obstacle.moving([0, 0, 0], [-0.064, -0.22, 0.44], 0.025),  # Eq. (22)
        Obstacle.path([1.0, 3.0], [[0, 0, 0], [2, 0, 0]], 0.05),
    )
    packed = pack_obstacles(obs)
    for j, ob in enumerate(obs):
        for t in (0.0, 0.5, 2.0, 4.0):
            c, _ = av.obstacle_center(packed, j, t)
            np.testing.assert_allclose(c, ob.center(t), atol=1e-14)
    np.testing.assert_allclose(obs[1].center(0.5), [-0.032, -0.11, 0.22])
    np.testing.assert_allclose(av.obstacle_center(packed, 2, 2.0)[0], [1, 0, 0])
    np.testing.assert_allclose(av.obstacle_center(packed, 2, 2.0)[1], [1, 0, 0])


def test_clearances_hand_case():
    robot = cr.load_robot("icasbot")
    X = np.array([0.0, 0.0, 0.3, 0, 0, 0])
    packed = pack_obstacles((Obstacle.static([0.3, 0.0, 0.3], 0.025),))
    ee, cab = av.clearances(X, 0.0, robot.anchors, robot.attachments, packed, robot.ee_radius)
    assert ee[0] == pytest.approx(0.3 - robot.ee_radius - 0.025)
    # cable 3 runs from (a/√3, a, 0) to (2b/√3, 0, 0.3): distance by the line formula
    a1, a2 = robot.anchors[2], X[:3] + robot.attachments[2]
    c = np.array([0.3, 0.0, 0.3])
    t = np.clip((c - a1) @ (a2 - a1) / np.sum((a2 - a1) ** 2), 0, 1)
    assert cab[0, 2] == pytest.approx(np.linalg.norm(c - (a1 + t * (a2 - a1))) - 0.025)


@given(st.integers(0, 10_000))
def test_lower_bounded_lsq_matches_scipy(seed):
    from scipy.optimize import lsq_linear

    rng = np.random.default_rng(seed)
    A = rng.normal(size=(6, 6)) + 3 * np.eye(6)
    x0 = rng.normal(size=6)
    lb = rng.normal(size=6) * 0.5
    x, ok = lower_bounded_lsq(A.T @ A, x0, lb)
    ref = lsq_linear(A, A @ x0, bounds=(lb, np.inf), tol=1e-12).x
    assert ok and np.all(x >= lb)
    np.testing.assert_allclose(x, ref, atol=1e-7)


def _qp_reference(X, Xd, u, model, floor, W, E, b, weight=0.0):
    """SLSQP on ``(v − u)ᵀ W (v − u) + weight Σ max(0, E v − b)²`` with ``T(v) ≥ floor``."""
    from scipy.optimize import minimize

    T = lambda v: feedback_linearization(X, Xd, v, model)[0]  # noqa: E731
    cost = lambda v: (v - u) @ W @ (v - u) + weight * np.sum(np.maximum(E @ v - b, 0) ** 2)  # noqa: E731
    cons = [{"type": "ineq", "fun": lambda v: T(v) - floor}]
    res = minimize(cost, np.zeros(6), constraints=cons, method="SLSQP",
                   options={"ftol": 1e-10, "maxiter": 500})  # fmt: skip
    assert res.success
    return res.x


def test_tension_feasible_command_keeps_the_floor_and_is_the_nearest():
    robot = cr.load_robot("icasbot")
    model = robot.model(1.0)
    X, Xd = np.array([0.05, 0.0, 0.3, 0, 0, 0]), np.zeros(6)
    W = np.diag([1.0, 1, 1, 9, 9, 9])
    # 30 m/s² downward: the cables would have to push
    u = np.array([2.0, 0.0, 30.0, 0, 0, 0])
    assert feedback_linearization(X, Xd, u, model)[0].min() < 0
    E, b = np.zeros((1, 6)), np.zeros(1)
    v, T, tau, changed, ok = tension_feasible_command(X, Xd, u, model, 1.0, W, E, b, 0)
    assert ok and changed and T.min() == pytest.approx(1.0, abs=1e-9) and T.min() >= 1.0 - 1e-9
    np.testing.assert_allclose(v, _qp_reference(X, Xd, u, model, 1.0, W, E, b), atol=1e-4)
    # the tensions and torques returned are those of the command returned (Eq. (6))
    T2, tau2, _ = feedback_linearization(X, Xd, v, model)
    np.testing.assert_allclose(T, T2, atol=1e-9)
    np.testing.assert_allclose(tau, tau2, atol=1e-12)
    # a feasible command passes unchanged
    u_ok = np.array([0.0, 0.0, -1.0, 0, 0, 0])
    v, _, _, changed, _ = tension_feasible_command(X, Xd, u_ok, model, 1.0, W, E, b, 0)
    assert not changed and np.array_equal(v, u_ok)


@given(st.integers(0, 100_000))
def test_tension_feasible_command_always_keeps_the_floor(seed):
    # random poses, rates, wanted accelerations and limits: the command returned never needs a
    # tension below the floor, and is the command whose tensions are returned
    rng = np.random.default_rng(seed)
    model = cr.load_robot("icasbot").model(1.0)
    X = np.array([*rng.uniform(-0.12, 0.12, 2), rng.uniform(0.15, 0.6), *rng.uniform(-0.3, 0.3, 3)])
    Xd = rng.normal(scale=0.5, size=6)
    u = rng.normal(scale=15.0, size=6)
    k = int(rng.integers(0, 4))
    E = np.zeros((4, 6))
    E[:k, :3] = rng.normal(size=(k, 3))
    b = rng.normal(scale=3.0, size=4)
    W = np.diag([1.0, 1, 1, 9, 9, 9])
    v, T, tau, changed, ok = tension_feasible_command(X, Xd, u, model, 1.0, W, E, b, k)
    assert ok and np.all(np.isfinite(v))
    assert T.min() >= 1.0 - 1e-7
    T2, tau2, _ = feedback_linearization(X, Xd, v, model)
    np.testing.assert_allclose(T, T2, atol=1e-9)
    np.testing.assert_allclose(tau, tau2, atol=1e-12)
    if not changed:
        assert np.array_equal(v, u)


def test_tension_feasible_command_keeps_the_approach_limits():
    # the limit forbids giving way along +x (towards an obstacle): it is a penalty, so the
    # answer is the minimiser of the penalised problem, which gives way less than without it
    from cablerobot.core.control import PENALTY_WEIGHT

    robot = cr.load_robot("icasbot")
    model = robot.model(1.0)
    X, Xd = np.array([0.05, 0.0, 0.3, 0, 0, 0]), np.zeros(6)
    W = np.diag([1.0, 1, 1, 9, 9, 9])
    u = np.array([-3.0, 1.0, 25.0, 0, 0, 0])
    E = np.array([[1.0, 0, 0, 0, 0, 0]])
    b = np.array([-3.0])
    free, *_ = tension_feasible_command(X, Xd, u, model, 1.0, W, E, b, 0)
    assert free[0] > -3.0 + 0.05  # unlimited, the nearest command gives way along +x
    v, T, _, _, ok = tension_feasible_command(X, Xd, u, model, 1.0, W, E, b, 1)
    assert ok and T.min() >= 1.0 - 1e-9
    assert v[0] < free[0] - 0.1
    ref = _qp_reference(X, Xd, u, model, 1.0, W, E, b, PENALTY_WEIGHT)
    np.testing.assert_allclose(v, ref, atol=1e-4)


def test_guard_wall_pushes_a_threat_back_out_of_the_standoff():
    e = np.array([1.0, 0.0, 0.0])  # towards the obstacle
    u = np.zeros(6)
    bound = av.guard_threat(u, 0.0, e, 1.0, 0.0, 0.01, 10.0, 0.002, 300.0)
    assert u[0] == pytest.approx(-300.0 * 0.002) and bound == pytest.approx(u[0])
    u = np.array([5.0, 1.0, 0.0, 0, 0, 0])  # outside the standoff, not closing: k_e fades it
    av.guard_threat(u, 0.0, e, 1.0, 0.5, 0.05, 10.0, -0.01, 300.0)
    assert u[0] == pytest.approx(2.5) and u[1] == 1.0
    u = np.zeros(6)  # deep inside and closing: capped at a_max
    av.guard_threat(u, 1.0, e, 0.5, 0.0, 0.01, 10.0, 0.05, 300.0)
    assert u[0] == pytest.approx(-10.0)


def test_guard_braking_curve():
    e = np.array([1.0, 0.0, 0.0])
    a_b = av.BRAKE_SHARE * 10.0
    # far and slowly closing: the approach may go on, up to the speed the braking curve allows
    u = np.array([0.5, 0.0, 0.0, 0, 0, 0])
    av.guard_threat(u, 0.01, e, 1.0, 1.0, 0.1, 10.0)
    assert u[0] == pytest.approx(0.5)
    u = np.array([50.0, 0.0, 0.0, 0, 0, 0])
    av.guard_threat(u, 0.01, e, 1.0, 1.0, 0.1, 10.0)
    assert u[0] == pytest.approx(av.SPEED_GAIN * (np.sqrt(2 * a_b * 0.1) - 0.01))
    # closing faster than the curve: the deceleration that stops it at the standoff
    u = np.array([0.5, 0.0, 0.0, 0, 0, 0])
    v = 1.2 * np.sqrt(2 * a_b * 0.1)
    av.guard_threat(u, v, e, 1.0, 1.0, 0.1, 10.0)
    assert u[0] == pytest.approx(-(v**2) / 0.2)
    # the lever: a cable point at t = 0.5 moves half as fast as the end-effector
    u = np.array([0.5, 0.0, 0.0, 0, 0, 0])
    av.guard_threat(u, v, e, 0.5, 1.0, 0.1, 10.0)
    assert u[0] == pytest.approx(-(v**2) / 0.2 / 0.5)


def test_dodge_fades_out_as_the_closest_approach_arrives():
    def dodge(tau):
        w = np.array([0.0, -1.0, 0.0])  # relative velocity of the threat point
        r = np.array([0.02, tau, 0.0])  # so that the closest approach is τ* = tau away
        u = np.zeros(6)
        av.dodge_threat(u, r, w, 1.0, 0.1, 1.0, 10.0, np.array([0.0, 0.0, -1.0]))
        return u[:3]

    taus = np.linspace(0.001, 0.5, 200)
    a = np.array([dodge(t) for t in taus])
    assert np.all(a[:, 1:] == 0) and np.all(a[:, 0] > 0)  # along the miss vector, widening it
    assert np.max(np.abs(np.diff(a[:, 0]))) < 0.5  # no jump anywhere, in particular near τ* = 0
    assert dodge(1e-6)[0] < 1e-3
    assert dodge(0.3)[0] == pytest.approx(2 * (0.1 - 0.02) / 0.3**2)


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
        geometry = av.scene_geometry(X, t, r.anchors, r.attachments, obs)
        av.avoidance_input_into(X, Xd, sc.start, sc.goal, K, r.anchors, obs, avoid, geometry, work)
        fresh = av.avoidance_input_from(
            X, Xd, sc.start, sc.goal, K, r.anchors, obs, avoid, geometry
        )
        for a, b in zip(work[:5], fresh, strict=True):
            np.testing.assert_array_equal(a, b)
        active += bool(work[2].any() or work[3].any())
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
    goal_clear = av.clearances(
        sc.goal, on.t[-1], sc.robot.anchors, sc.robot.attachments, sc.packed_obstacles(),
        sc.robot.ee_radius,
    )[1].min()  # fmt: skip
    assert goal_clear < sc.avoidance.margin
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
