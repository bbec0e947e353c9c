"""The barrier-function safety filter (core.avoidance_cbf): its rows, its QP, its runs."""

import dataclasses
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import cablerobot as cr
from cablerobot.core import avoidance as av
from cablerobot.core.avoidance_cbf import (
    BARRIER_WEIGHT,
    CEILING_BAND,
    CEILING_WEIGHT,
    barrier_rows_into,
    ceiling_row_into,
    speed_row_into,
)
from cablerobot.core.control import feedback_linearization
from cablerobot.core.give_way import PENALTY_WEIGHT, give_way
from cablerobot.core.kinematics import cable_state
from cablerobot.core.rotation import euler_rate_matrix, euler_rate_matrix_dot, rotation_matrix
from cablerobot.core.scene import scene_geometry
from cablerobot.core.tension_distribution import METHOD_CLOSED_FORM, METHOD_EXACT, Distribution
from cablerobot.obstacles import AvoidanceSettings, Obstacle, pack_obstacles
from cablerobot.regulator import LQRSettings

EXACT = Distribution(METHOD_EXACT, np.zeros(6))
ROBOT = cr.load_robot("icasbot")
RATE, MARGIN, ACCEL_ERROR, R_EE = 4.0, 0.005, 0.8, 0.05


def _avoid(speed_limit=None, ceiling_gap=None, gravity=(0.0, 0.0, 9.81)):
    a = AvoidanceSettings(safety_radius=0.25, alpha=1.0, weights=LQRSettings(10.0, 30.0, 1.0),
                          law="cbf", barrier_rate=RATE, barrier_margin=MARGIN,
                          barrier_accel_error=ACCEL_ERROR, speed_limit=speed_limit,
                          ceiling_gap=ceiling_gap)  # fmt: skip
    return a.pack(R_EE, True, ROBOT.anchors, np.asarray(gravity))


def _rows(X, Xd, obstacle, robot=ROBOT):
    """Barrier rows at ``(X, Ẋ)`` for one obstacle; returns E, bound and the geometry."""
    anchors, attach = robot.anchors, robot.attachments
    obs = pack_obstacles((obstacle,))
    geo = scene_geometry(X, 0.0, anchors, attach, obs)
    k = 1 + anchors.shape[0]
    E, b, w = np.zeros((k, 6)), np.zeros(k), np.zeros(k)
    o, od = X[3:6], Xd[3:6]
    R, P, Pd = rotation_matrix(o), euler_rate_matrix(o), euler_rate_matrix_dot(o, od)
    n = barrier_rows_into(X, Xd, R, P, Pd, anchors, obs.radius, geo, _avoid(), E, b, w, 0)
    return E[:n], b[:n], w[:n], geo


def _cable_distance(X, c, i):
    """Distance from ``c`` to cable ``i``'s segment, its nearest point found afresh (an
    independent rebuild of the attachment point: x + R(Θ) b_B)."""
    a = ROBOT.anchors[i]
    ax = X[:3] + rotation_matrix(X[3:6]) @ ROBOT.attachments[i] - a
    s = min(max((c - a) @ ax / (ax @ ax), 0.0), 1.0)
    return np.linalg.norm(a + s * ax - c)


def _central(f, dt=1e-4):
    """Value, first and second derivative of ``f(t)`` at 0, by central differences."""
    f0, fp, fm = f(0.0), f(dt), f(-dt)
    return f0, (fp - fm) / (2 * dt), (fp - 2 * f0 + fm) / dt**2


@given(st.integers(0, 10_000))
@settings(max_examples=30, deadline=None)
def test_barrier_rows_are_the_second_order_condition_by_finite_differences(seed):
    # along X(t) = X + Ẋ t + ½ v t², with the obstacle moving at constant velocity, the row's
    # left side −E·v plus its bound, less 2kḣ + k²h and the robustness share −s Δ_max, is ḧ:
    # ḣ and ḧ of the clearance from central differences of an independent distance whose
    # nearest point is found afresh at every instant (it slides along the cable)
    rng = np.random.default_rng(seed)
    X = np.array([*rng.uniform(-0.1, 0.1, 2), rng.uniform(0.25, 0.5), *rng.uniform(-0.2, 0.2, 3)])
    Xd = rng.normal(scale=0.3, size=6)
    v = rng.normal(scale=2.0, size=6)
    vo = rng.normal(scale=0.3, size=3)
    i = int(rng.integers(6))
    tip = X[:3] + rotation_matrix(X[3:6]) @ ROBOT.attachments[i]
    s0 = rng.uniform(0.5, 0.9)
    side = np.cross(tip - ROBOT.anchors[i], rng.normal(size=3))
    c = ROBOT.anchors[i] + s0 * (tip - ROBOT.anchors[i]) + 0.06 * side / np.linalg.norm(side)
    radius = 0.01
    E, b, w, geo = _rows(X, Xd, Obstacle.moving(c, vo, radius))
    assert np.all(w == BARRIER_WEIGHT)
    s = min(max(geo.tpar[0, i], 0.0), 1.0)
    assert 0.0 < geo.tpar[0, i] < 1.0  # the nearest point inside the segment: it slides
    # the rows come end-effector first (if within RR), then the cables in order
    d_ee = np.linalg.norm(X[:3] - c)
    order = ([("ee", None)] if d_ee < 0.25 else []) + [
        ("cable", j) for j in range(6)
        if geo.dist[0, j] < 0.25 and min(max(geo.tpar[0, j], 0), 1) >= 0.05
    ]  # fmt: skip
    q = order.index(("cable", i))
    path = lambda t: X + Xd * t + 0.5 * v * t * t  # noqa: E731
    h0, hd, hdd = _central(lambda t: _cable_distance(path(t), c + vo * t, i) - radius - MARGIN)
    assert h0 == pytest.approx(geo.dist[0, i] - radius - MARGIN, abs=1e-12)
    implied = -E[q] @ v + b[q] - 2 * RATE * hd - RATE**2 * h0 + s * ACCEL_ERROR
    assert implied == pytest.approx(hdd, rel=1e-4, abs=1e-4)
    # the end-effector's row, where present, is that of ‖x − c‖ − (radius + r_ee + δ)
    if order[0][0] == "ee":
        g0, gd, gdd = _central(
            lambda t: np.linalg.norm(path(t)[:3] - c - vo * t) - radius - R_EE - MARGIN
        )
        implied = -E[0] @ v + b[0] - 2 * RATE * gd - RATE**2 * g0 + ACCEL_ERROR
        assert implied == pytest.approx(gdd, rel=1e-4, abs=1e-4)


def test_an_obstacle_sliding_along_a_resting_cable_gets_no_opening():
    # the clearance of an obstacle moving parallel to a cable at rest stays what it is (ḣ = ḧ =
    # 0): the row must not count the sliding of the nearest point as the distance opening
    # (held at its parameter, the point would recede at ‖w‖²/d: 2.5 m/s² here)
    X = np.array([0.02, -0.01, 0.4, 0.0, 0.0, 0.0])
    i = 2
    a = ROBOT.anchors[i]
    ax = X[:3] + ROBOT.attachments[i] - a
    side = np.cross(ax, [0.0, 0.0, 1.0])
    c = a + 0.6 * ax + 0.04 * side / np.linalg.norm(side)
    vo = 0.3 * ax / np.linalg.norm(ax)
    radius = 0.01
    E, b, _, geo = _rows(X, np.zeros(6), Obstacle.moving(c, vo, radius))
    h = geo.dist[0, i] - radius - MARGIN
    rows = [q for q in range(len(b)) if np.allclose(E[q, :3], -0.6 * (a + 0.6 * ax - c) / 0.04)]
    assert len(rows) == 1
    assert b[rows[0]] == pytest.approx(RATE**2 * h - 0.6 * ACCEL_ERROR, abs=1e-9)


def _penalised_cost(v, u, W, E, b):
    return (v - u) @ W @ (v - u) + BARRIER_WEIGHT * np.sum(np.maximum(E @ v - b, 0) ** 2)


def _qp_oracle(X, Xd, u, model, floor, W, E, b, hard):
    """SLSQP on the filter's penalised QP with ``T(v) ≥ floor``, or (``hard``) with the rows
    as hard constraints instead; None where SLSQP fails."""
    from scipy.optimize import minimize

    T = lambda v: feedback_linearization(X, Xd, v, model, EXACT)[0]  # noqa: E731
    cons = [{"type": "ineq", "fun": lambda v: T(v) - floor}]
    if hard:
        cost = lambda v: (v - u) @ W @ (v - u)  # noqa: E731
        cons.append({"type": "ineq", "fun": lambda v: b - E @ v})
    else:
        cost = lambda v: _penalised_cost(v, u, W, E, b)  # noqa: E731
    res = minimize(cost, u.copy(), constraints=cons, method="SLSQP",
                   options={"ftol": 1e-14, "maxiter": 1000})  # fmt: skip
    return res.x if res.success else None


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_the_filters_qp_against_scipy(seed):
    # a command driving the end-effector into an obstacle, beside a cable: the filter's answer
    # is the minimiser of its penalised QP (scipy's answer is no better and lies within
    # 1e-4 of it) and, its barrier weight being large, close to the hard-constrained QP's
    rng = np.random.default_rng(seed)
    model = ROBOT.model(1.0)
    X = np.array([*rng.uniform(-0.08, 0.08, 2), rng.uniform(0.3, 0.45), 0.0, 0.0, 0.0])
    Xd = np.array([*rng.normal(scale=0.1, size=3), 0.0, 0.0, 0.0])
    direction = rng.normal(size=3)
    direction /= np.linalg.norm(direction)
    c = X[:3] + 0.1 * direction
    E, b, w, _ = _rows(X, Xd, Obstacle.moving(c, [0, 0, 0], 0.02))
    u = np.zeros(6)
    u[:3] = 8.0 * direction  # straight at it
    assert np.any(E @ u > b)
    W = np.diag([1.0, 1, 1, 9, 9, 9])
    _, S, bias = cable_state(X, Xd, model.anchors, model.attachments)
    T_u, tau_u, ok, res_u = feedback_linearization(X, Xd, u, model, EXACT)
    v, T, _, changed, ok, _ = give_way(X, Xd, u, T_u, tau_u, res_u, model, EXACT, 1.0, W, E, b,
                                         w, len(b), S, bias)  # fmt: skip
    assert ok and changed and T.min() >= 1.0 - 1e-9
    ref = _qp_oracle(X, Xd, u, model, 1.0, W, E, b, hard=False)
    assert ref is not None
    cost, cost_ref = _penalised_cost(v, u, W, E, b), _penalised_cost(ref, u, W, E, b)
    assert cost <= cost_ref + 1e-9 * cost_ref
    np.testing.assert_allclose(v, ref, atol=1e-4)
    assert np.max(E @ v - b) < 1e-2  # each barrier kept to within 1 cm/s²
    hard = _qp_oracle(X, Xd, u, model, 1.0, W, E, b, hard=True)
    if hard is not None:
        np.testing.assert_allclose(v, hard, atol=1e-2)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_filters_qp_on_a_redundant_robot_against_scipy(seed):
    # eight cables: the give-way solves in the tensions, where its pull to the command's own
    # tensions (which makes the problem strictly convex) was 1e-9 of the normal matrix's
    # trace before the rows: a broken barrier row (weight 1e4) drowned it, the pass failed its
    # pivot test and the run stopped as if S_J were singular. The oracle: SLSQP over the
    # tensions T ≥ floor, the command v(T) = u − D̂⁻¹ S_Jᵀ (T − T_u) of Eq. (1) built here
    sc = cr.load_scenario("ipanema1-regulation")
    ci = sc.core_inputs(True)
    model, dist, robot = ci.model_hat, ci.dist, sc.robot
    rng = np.random.default_rng(seed)
    X = np.array([*rng.uniform(-0.1, 0.1, 2), 1.0 + rng.uniform(-0.1, 0.1), 0.0, 0.0, 0.0])
    Xd = np.array([*rng.normal(scale=0.1, size=3), 0.0, 0.0, 0.0])
    direction = rng.normal(size=3)
    direction /= np.linalg.norm(direction)
    E, b, w, _ = _rows(X, Xd, Obstacle.moving(X[:3] + 0.1 * direction, [0, 0, 0], 0.02), robot)
    u = np.zeros(6)
    u[:3] = 8.0 * direction  # straight at it
    assert np.any(E @ u > b)
    W = np.diag([1.0, 1, 1, 9, 9, 9])
    floor = 5.0
    _, S, bias = cable_state(X, Xd, model.anchors, model.attachments)
    T_u, tau_u, ok, res_u = feedback_linearization(X, Xd, u, model, dist)
    assert ok and T_u.min() >= floor
    v, T, _, changed, ok, residual = give_way(X, Xd, u, T_u, tau_u, res_u, model, dist, floor,
                                                W, E, b, w, len(b), S, bias)  # fmt: skip
    assert ok and changed and residual == 0.0 and T.min() >= floor
    P = euler_rate_matrix(X[3:6])
    D = np.zeros((6, 6))
    D[:3, :3] = model.mass * np.eye(3)
    D[3:, 3:] = P.T @ model.inertia @ P
    N = -np.linalg.solve(D, S.T)
    np.testing.assert_allclose(u + N @ (T - T_u), v, atol=1e-9)  # its tensions give v
    from scipy.optimize import minimize

    res = minimize(lambda t: _penalised_cost(u + N @ (t - T_u), u, W, E, b), T_u.copy(),
                   bounds=[(floor, None)] * len(T_u), method="SLSQP",
                   options={"ftol": 1e-15, "maxiter": 1000})  # fmt: skip
    assert res.success
    ref = u + N @ (res.x - T_u)
    cost, cost_ref = _penalised_cost(v, u, W, E, b), _penalised_cost(ref, u, W, E, b)
    assert cost <= cost_ref + 1e-6 * cost_ref
    np.testing.assert_allclose(v, ref, atol=1e-4)
    assert np.max(E @ v - b) < 1e-2  # each barrier kept to within 1 cm/s²


class _Push(NamedTuple):
    """A command ``u`` driving the end-effector at an obstacle 10 cm away (a random pose and
    rate of ICaSbot's workspace), with the obstacle's barrier rows and ``u``'s linearization."""

    X: np.ndarray
    Xd: np.ndarray
    E: np.ndarray
    b: np.ndarray
    w: np.ndarray
    u: np.ndarray
    S: np.ndarray
    bias: np.ndarray
    T_u: np.ndarray
    tau_u: np.ndarray
    ok: bool
    res_u: float


def _push(rng, model):
    X = np.array([*rng.uniform(-0.08, 0.08, 2), rng.uniform(0.3, 0.45), 0.0, 0.0, 0.0])
    Xd = np.array([*rng.normal(scale=0.1, size=3), 0.0, 0.0, 0.0])
    direction = rng.normal(size=3)
    direction /= np.linalg.norm(direction)
    E, b, w, _ = _rows(X, Xd, Obstacle.moving(X[:3] + 0.1 * direction, [0, 0, 0], 0.02))
    u = np.zeros(6)
    u[:3] = rng.uniform(2.0, 8.0) * direction
    _, S, bias = cable_state(X, Xd, model.anchors, model.attachments)
    T_u, tau_u, ok, res_u = feedback_linearization(X, Xd, u, model, EXACT)
    return _Push(X, Xd, E, b, w, u, S, bias, T_u, tau_u, ok, res_u)


def _give_way(c, model, dist, floor, W):
    """:func:`give_way` of the push ``c`` under ``model`` and ``dist``."""
    return give_way(c.X, c.Xd, c.u, c.T_u, c.tau_u, c.res_u, model, dist, floor, W, c.E, c.b,
                    c.w, len(c.b), c.S, c.bias)  # fmt: skip


def test_the_exact_shortcut_gives_the_tension_space_answer():
    # with the exact distribution (six cables) the give-way solves the penalised problem in the
    # command and reads the tensions off u's factors of S_Jᵀ, falling back to the tension-space
    # passes only where the floor binds; the closed-form distribution with limits far away
    # gives the same tensions by another solve and takes the tension-space passes throughout.
    # Both answers must agree, in both regimes (floor free, floor binding)
    model = ROBOT.model(1.0)
    wide = model._replace(t_min=np.full(6, -1e6), t_max=np.full(6, 1e6))
    closed = Distribution(METHOD_CLOSED_FORM, np.zeros(6))
    W = np.diag([1.0, 1, 1, 9, 9, 9])
    regimes = set()
    for seed in range(24):
        rng = np.random.default_rng(seed)
        c = _push(rng, model)
        if not (c.ok and c.T_u.min() > 0.0 and np.any(c.E @ c.u > c.b)):
            continue
        # u keeps the floor (the shortcut is tried); a floor just under u's tensions often
        # binds once u gives way
        floor = c.T_u.min() * rng.uniform(0.3, 1.0) ** 2
        fast = _give_way(c, model, EXACT, floor, W)
        slow = _give_way(c, wide, closed, floor, W)
        assert fast[3] and fast[4] and slow[3] and slow[4]
        for a, b in zip(fast[:3], slow[:3], strict=True):
            np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9)
        regimes.add(bool(fast[1].min() <= floor + 1e-9))
    assert regimes == {False, True}


def test_the_shortcut_never_keeps_an_answer_under_the_floor():
    # floors a little above the floor-free answer's least tension (by 0.01–0.5 N) and at or
    # under u's own: the shortcut's answer breaks them by less than 1 N, must not be kept, and
    # the give-way's answer keeps the floor and is the tension-space one
    model = ROBOT.model(1.0)
    wide = model._replace(t_min=np.full(6, -1e6), t_max=np.full(6, 1e6))
    closed = Distribution(METHOD_CLOSED_FORM, np.zeros(6))
    W = np.diag([1.0, 1, 1, 9, 9, 9])
    tried = 0
    for seed in range(40):
        rng = np.random.default_rng(100 + seed)
        c = _push(rng, model)
        if not (c.ok and np.any(c.E @ c.u > c.b)):
            continue
        floor = _give_way(c, model, EXACT, -1e6, W)[1].min() + rng.uniform(0.01, 0.5)
        if floor > c.T_u.min():
            continue  # u itself breaks this floor: the shortcut is not tried
        tried += 1
        fast = _give_way(c, model, EXACT, floor, W)
        slow = _give_way(c, wide, closed, floor, W)
        assert fast[4] and fast[1].min() >= floor - 1e-9
        for a, b in zip(fast[:3], slow[:3], strict=True):
            np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9)
    assert tried >= 10


def _closing_run(seed, speeds=None):
    """Clearances of a run past one known obstacle near the straight way from start to goal
    (static, or crossing it at a speed drawn from ``speeds`` [m/s]), under the barrier filter
    alone: the nominal law's standoff at zero, an exact model (the scenario's model platform
    mass, 1 kg against the plant's 1.09, set to the plant's: that 0.29 m/s² of model error
    would push the barriers in by Δ/k², 4.5 mm) and no robustness share. Only runs that start
    with every barrier satisfied and close in by more than 2 cm are kept (hypothesis'
    ``assume``). Returns the end-effector's clearances (T,) and the cables' (T, n) [m]."""
    rng = np.random.default_rng(seed)
    start = np.array([*rng.uniform(-0.12, 0.12, 2), rng.uniform(0.5, 0.58)])
    goal = np.array([*rng.uniform(-0.12, 0.12, 2), rng.uniform(0.22, 0.28)])
    mid = start + rng.uniform(0.4, 0.6) * (goal - start) + rng.normal(scale=0.01, size=3)
    vel = np.zeros(3)
    if speeds is not None:
        vel = rng.normal(size=3)
        vel *= rng.uniform(*speeds) / np.linalg.norm(vel)
    obstacle = Obstacle.moving(mid - 1.5 * vel, vel, rng.uniform(0.015, 0.03))
    sc = cr.load_scenario("sec32-ee-o1")
    av = AvoidanceSettings(safety_radius=0.25, alpha=1.0, weights=LQRSettings(10.0, 30.0, 1.0),
                           law="cbf", margin=0.0, barrier_margin=MARGIN,
                           barrier_accel_error=0.0)  # fmt: skip
    try:
        sc = sc.with_changes(start=[*start, 0, 0, 0], goal=[*goal, 0, 0, 0],
                             payload=sc.model_payload, model_mass=None, obstacles=(obstacle,),
                             avoidance=av, duration=6.0)  # fmt: skip
    except cr.CableRobotError:
        assume(False)  # the obstacle overlaps the start: no run to test
    r = cr.simulate(sc, warn=False)
    ee = r.avoidance["ee_clearance"][:, 0]
    cab = r.avoidance["cable_clearance"][:, 0, :]
    assume(ee[0] > MARGIN and cab[0].min() > MARGIN)  # it starts satisfied
    # only runs that close in by more than 2 cm test the barrier
    assume(min(ee.min() - ee[0], (cab.min(axis=1) - cab[0].min()).min()) < -0.02)
    return ee, cab


@given(st.integers(0, 10_000))
@settings(max_examples=8, deadline=None)
def test_a_satisfied_barrier_stays_satisfied_along_a_run(seed):
    # a static obstacle (see _closing_run): no part touches. (The barrier h = clearance − δ
    # itself may dip below zero by less than δ = 5 mm: where keeping it needs a tension below
    # the floor, the floor, hard, wins over the barrier, a heavy penalty, and the command is
    # held for 1 ms.) The guarded law alone, standoff zero, touches in such runs.
    ee, cab = _closing_run(seed)
    assert ee.min() > 0.0
    assert cab.min() > 0.0


@given(st.integers(0, 10_000))
@settings(max_examples=30, deadline=None)
def test_a_satisfied_barrier_stays_satisfied_as_an_obstacle_moves_across(seed):
    # the obstacle crossing the way at 2–10 cm/s (its velocity known): the barriers of the
    # end-effector and of the cables, whose nearest points slide as both move, keep at least
    # half the margin δ (h ≥ −δ/2); the held rows of a cable's nearest point let such
    # obstacles strike cables
    ee, cab = _closing_run(seed, speeds=(0.02, 0.1))
    assert ee.min() > 0.5 * MARGIN
    assert cab.min() > 0.5 * MARGIN


def test_the_barrier_law_round_trips_through_a_scenario_file(tmp_path):
    from cablerobot.scenario_writer import scenario_toml

    sc = cr.load_scenario("sec32-ee-o1")
    av = AvoidanceSettings(safety_radius=0.25, alpha=1.0, weights=LQRSettings(10.0, 30.0, 1.0),
                           law="cbf", barrier_rate=2.5, barrier_margin=0.01, observer_time=0.2,
                           observer_band=0.03, speed_limit=1.2)  # fmt: skip
    path = tmp_path / "cbf.toml"
    path.write_text(scenario_toml(sc.with_changes(avoidance=av), "icasbot"))
    again = cr.load_scenario(path)
    assert again.avoidance.law == "cbf"
    assert (again.avoidance.barrier_rate, again.avoidance.barrier_margin) == (2.5, 0.01)
    assert (again.avoidance.observer_time, again.avoidance.observer_band) == (0.2, 0.03)
    assert again.avoidance.speed_limit == 1.2


@pytest.mark.parametrize(("key", "value"), [("barrier_rate", 0.0), ("barrier_margin", -0.01),
                                          ("observer_time", -0.1), ("observer_band", 0.0),
                                          ("observer_time", float("nan")),
                                          ("speed_limit", 0.0),
                                          ("speed_limit", float("nan"))])  # fmt: skip
def test_bad_barrier_settings_name_their_field(key, value):
    from cablerobot.errors import ConfigError

    with pytest.raises(ConfigError, match=key):
        AvoidanceSettings(safety_radius=0.25, alpha=1.0, weights=LQRSettings(10.0, 30.0, 1.0),
                          law="cbf", **{key: value})  # fmt: skip


def test_the_filters_nominal_command_has_no_guard():
    # the end-effector inside the guarded law's standoff of a static obstacle, moving towards
    # it: the guarded law's wall and braking push it back out; under the barrier filter the
    # nominal command keeps the main signal's approach (the barriers keep the clearance) and
    # each approach row sits at that command's own approach
    sc = cr.load_scenario("sec32-ee-o1")
    r = sc.robot
    obs = pack_obstacles((Obstacle.static([0.0, 0.0, 0.33], 0.02),))
    X = np.array([0.0, 0.0, 0.4, 0.0, 0.0, 0.0])  # 5 cm below the centre: 3 cm from the sphere
    Xd = np.array([0.0, 0.0, -0.2, 0.0, 0.0, 0.0])
    goal = np.array([0.0, 0.0, 0.25, 0.0, 0.0, 0.0])  # straight through the obstacle
    geo = scene_geometry(X, 0.0, r.anchors, r.attachments, obs)
    u = {}
    for law in ("guarded", "cbf"):
        s = sc.with_changes(avoidance=dataclasses.replace(sc.avoidance, law=law, margin=0.03))
        work, near, n_bound = av.avoidance_input(X, Xd, sc.start, goal, s.regulator.gain(),
                                                 r.anchors, obs, s.packed_avoidance(True),
                                                 geo)  # fmt: skip
        assert near
        u[law] = work.u.copy()
        if law == "cbf":
            guard_rows = work.weights[:n_bound] < BARRIER_WEIGHT
            E, b = work.limits[:n_bound][guard_rows][:-1], work.bounds[:n_bound][guard_rows][:-1]
            assert len(b) >= 1
            np.testing.assert_allclose(E @ work.u, b, atol=1e-12)
    up = np.array([0.0, 0.0, -1.0])  # towards the obstacle (z down)
    assert u["cbf"][:3] @ up > u["guarded"][:3] @ up + 1.0  # the guard brakes by over 1 m/s²


def test_the_acceleration_error_estimate_converges_to_a_constant_error():
    # rates integrated from random commands plus a constant error: the estimate converges to
    # that error at the low-pass's rate; τ_o = 0 leaves it alone; observed = 0 restarts it
    from cablerobot.core.accel_observer import observe_into

    rng = np.random.default_rng(3)
    h, tau_o = 1e-3, 0.1
    delta = np.array([0.1, -0.2, 0.9, 0.05, 0.0, -0.03])
    est, last_rate, last_cmd, observed = np.zeros(6), np.zeros(6), np.zeros(6), np.zeros(1)
    Xd = np.zeros(6)
    errors = []
    for _ in range(1500):
        observe_into(tau_o, Xd, h, est, last_rate, last_cmd, observed)
        errors.append(np.abs(est - delta).max())
        last_cmd[:] = rng.normal(scale=3.0, size=6)
        Xd = Xd + h * (last_cmd + delta)
    assert errors[100] > 0.3 * np.abs(delta).max()  # one time constant: far from it yet
    assert errors[-1] < 1e-5
    frozen = est.copy()
    observe_into(0.0, Xd + 1.0, h, est, last_rate, last_cmd, observed)
    assert np.array_equal(est, frozen) and observed[0] == 1500
    observed[0] = 0.0
    observe_into(tau_o, Xd, h, est, last_rate, last_cmd, observed)
    assert np.all(est == 0.0) and np.array_equal(last_rate, Xd)


def test_the_estimate_frees_a_cable_held_against_an_obstacle():
    # a hard-campaign case (seed 2, case 193; the plant carries 0.1 kg the model does not
    # know): without the estimate the barrier holds a cable against an obstacle and the
    # unknown load's share along the barrier balances the weak horizontal pull, 26 cm short
    # of the goal; with it the robot reaches the goal, every barrier kept
    sc = cr.load_scenario(Path(__file__).parent / "data" / "hard-seed2-case193.toml")
    goal = np.asarray(sc.goal[:3])
    free = cr.simulate(sc.with_changes(obstacles=()), warn=False)
    free_error = np.linalg.norm(free.X[-1, :3] - goal)
    errors = {}
    for tau_o in (0.0, sc.avoidance.observer_time):
        run = sc.with_changes(avoidance=dataclasses.replace(sc.avoidance, observer_time=tau_o))
        r = cr.simulate(run, warn=False)
        errors[tau_o] = np.linalg.norm(r.X[-1, :3] - goal)
        clearance = min(r.avoidance["ee_clearance"].min(), r.avoidance["cable_clearance"].min())
        assert clearance > sc.avoidance.barrier_margin
    assert sc.avoidance.observer_time > 0.0
    assert errors[0.0] > free_error + 0.1
    assert errors[sc.avoidance.observer_time] < free_error + 0.01


@given(st.integers(0, 10_000))
@settings(max_examples=30, deadline=None)
def test_the_speed_row_is_the_first_order_condition_by_finite_differences(seed):
    # oracle: the speed's own rate of change, by a finite difference of ‖ẋ‖, for the
    # acceleration v + Δ with the worst Δ of norm Δ_max: a command the row admits keeps
    # ḣ + k h ≥ 0 for h = v̄ − ‖ẋ‖
    rng = np.random.default_rng(seed)
    limit = 1.5
    Xd = np.zeros(6)
    Xd[:3] = rng.normal(size=3)
    Xd[:3] *= rng.uniform(0.55, 1.2) * limit / np.linalg.norm(Xd[:3])
    Xd[3:] = rng.normal(scale=0.3, size=3)
    limits, bounds, weights = np.zeros((3, 6)), np.zeros(3), np.zeros(3)
    assert speed_row_into(Xd, _avoid(limit), limits, bounds, weights, 1) == 2
    assert weights[1] == BARRIER_WEIGHT
    E, b = limits[1], bounds[1]
    v = rng.normal(scale=3.0, size=6)
    v += (b - E @ v - rng.uniform(0.0, 2.0)) * E / (E @ E)  # on the admitted side
    dirn = Xd[:3] / np.linalg.norm(Xd[:3])
    eps = 1e-7
    speed = np.linalg.norm(Xd[:3])
    h_dot = -(np.linalg.norm(Xd[:3] + eps * (v[:3] + ACCEL_ERROR * dirn)) - speed) / eps
    assert h_dot + RATE * (limit - speed) >= -1e-5


def test_the_speed_row_is_left_out_below_half_the_limit_and_without_one():
    limits, bounds, weights = np.zeros((2, 6)), np.zeros(2), np.zeros(2)
    slow = np.array([0.3, 0.4, 0.0, 0.0, 0.0, 0.0])  # 0.5 m/s
    assert speed_row_into(slow, _avoid(1.2), limits, bounds, weights, 0) == 0
    assert speed_row_into(slow, _avoid(0.9), limits, bounds, weights, 0) == 1
    np.testing.assert_allclose(limits[0, :3], [0.6, 0.8, 0.0])
    assert bounds[0] == pytest.approx(RATE * (0.9 - 0.5) - ACCEL_ERROR)
    assert speed_row_into(10.0 * slow, _avoid(None), limits, bounds, weights, 0) == 0


def test_an_ill_conditioned_give_way_does_not_stop_the_run():
    # a saved hard-campaign case (ICaSbot, six cables): at 3.675 s a broken barrier row of
    # weight 1e4 and the ill-conditioned tension map (S_J's condition 3e4) failed the tension
    # pass's pivot test, and the run stopped as if S_J were singular; with the retry it goes on
    sc = cr.load_scenario(Path(__file__).parent / "data" / "hard-seed23-case25.toml")
    r = cr.simulate(sc.with_changes(duration=3.7), warn=False)
    assert r.summary["status"] == "ok" and r.summary["completed"]


def test_the_speed_limit_stops_the_fall_that_keeps_a_cable_barrier():
    # a saved hard-campaign case: a crossing obstacle follows a cable towards its anchor and
    # the filter, keeping the cable's barrier with the tension floor hard, lets the
    # end-effector fall; without a limit the fall reaches several m/s
    sc = cr.load_scenario(Path(__file__).parent / "data" / "hard-seed3-case42.toml")
    assert sc.avoidance.speed_limit is None
    top = {}
    for limit in (None, 1.5):
        run = sc.with_changes(avoidance=dataclasses.replace(sc.avoidance, speed_limit=limit))
        r = cr.simulate(run, warn=False)
        top[limit] = np.linalg.norm(r.Xd[:, :3], axis=1).max()
    assert top[None] > 3.0
    assert top[1.5] <= 1.5


def _ceiling(gap, gravity=(0.0, 0.0, 9.81)):
    return _avoid(ceiling_gap=gap, gravity=gravity)


def test_the_ceiling_lies_the_gap_below_the_lowest_anchor_along_gravity():
    # ICaSbot's anchors all lie in z = 0 and gravity points along +z (the paper's frame)
    packed = _ceiling(0.08)
    np.testing.assert_array_equal(packed.down, [0.0, 0.0, 1.0])
    assert packed.ceiling == pytest.approx(0.08)
    # a tilted gravity: the lowest anchor along it sets the plane
    g = np.array([3.0, 0.0, 4.0])
    tilted = _ceiling(0.1, g)
    assert tilted.ceiling == pytest.approx(max(ROBOT.anchors @ (g / 5.0)) + 0.1)
    assert _avoid().ceiling == np.inf  # none by default


#: the bound the ceiling's row has at rest at the band's edge, below which it is written [m/s²]
CEILING_EDGE = RATE**2 * CEILING_BAND - ACCEL_ERROR


@settings(max_examples=50, deadline=None)
@given(st.floats(0.0, 4 * CEILING_BAND), st.floats(-1.0, 1.0), st.integers(0, 2**32 - 1))
def test_the_ceiling_row_keeps_its_second_order_condition(h, h_dot, seed):
    # the row E·v ≤ b admits only commands under which ḧ + 2k ḣ + k² h ≥ 0 for every
    # acceleration error ‖Δ‖ ≤ Δ_max, ḧ taken by central differences of the height itself;
    # where it is left out, the bound it would have (by hand) admits every command of up to
    # CEILING_EDGE towards the ceiling
    rng = np.random.default_rng(seed)
    avoid = _ceiling(0.08)
    X = np.array([*rng.uniform(-0.1, 0.1, 2), 0.08 + h, 0.0, 0.0, 0.0])
    Xd = np.array([*rng.uniform(-0.3, 0.3, 2), h_dot, 0.0, 0.0, 0.0])
    E, b, w = np.zeros((1, 6)), np.zeros(1), np.zeros(1)
    if ceiling_row_into(X, Xd, avoid, E, b, w, 0) == 0:
        assert 2 * RATE * h_dot + RATE**2 * h - ACCEL_ERROR >= CEILING_EDGE
        return
    assert w[0] == CEILING_WEIGHT
    v = rng.normal(scale=3.0, size=6)
    v += (b[0] - E[0] @ v - rng.uniform(0.0, 2.0)) * E[0] / (E[0] @ E[0])  # admitted
    delta = rng.normal(size=3)
    delta *= ACCEL_ERROR / np.linalg.norm(delta)

    def height(t):
        x = X[:3] + Xd[:3] * t + 0.5 * (v[:3] + delta) * t * t
        return x[2] - 0.08

    dt = 1e-3
    h0, h_dot = height(0.0), (height(dt) - height(-dt)) / (2 * dt)
    h_ddot = (height(dt) - 2 * h0 + height(-dt)) / (dt * dt)
    assert h_ddot + 2 * RATE * h_dot + RATE**2 * h0 >= -1e-6


def test_the_ceiling_row_is_left_out_far_below_it_and_without_one():
    E, b, w = np.zeros((1, 6)), np.zeros(1), np.zeros(1)
    rest = np.zeros(6)
    deep = np.array([0.0, 0.0, 0.08 + CEILING_BAND + 1e-3, 0.0, 0.0, 0.0])
    assert ceiling_row_into(deep, rest, _ceiling(0.08), E, b, w, 0) == 0
    assert ceiling_row_into(deep, rest, _ceiling(0.2), E, b, w, 0) == 1
    assert ceiling_row_into(deep, rest, _avoid(), E, b, w, 0) == 0
    # climbing at 0.5 m/s the row is written there already, its bound below half the edge's
    # (here negative: the climb must brake)
    climb = np.array([0.0, 0.0, -0.5, 0.0, 0.0, 0.0])
    assert ceiling_row_into(deep, climb, _ceiling(0.08), E, b, w, 0) == 1
    assert b[0] < 0.5 * CEILING_EDGE
    assert ceiling_row_into(deep, climb, _avoid(), E, b, w, 0) == 0


@pytest.mark.parametrize("speed", [0.0, 0.1, 0.3, 0.6, 1.0, 1.5])
def test_the_ceiling_row_switches_on_without_a_step(speed):
    # a climb at constant speed towards the ceiling, sampled every 0.1 mm of height: at the
    # first sample where the row is written its bound is the edge's (to the sample's spacing),
    # whatever the speed, so that as it appears it admits every command of up to that much
    # towards the ceiling; by hand it appears 2 v / k further below than at rest. Written
    # instead within a fixed band below the ceiling (CEILING_BAND), it met a climb faster
    # than (k² band − Δ_max) / 2k, 0.2 m/s here, with a bound already negative
    avoid = _ceiling(0.08)
    Xd = np.array([0.0, 0.0, -speed, 0.0, 0.0, 0.0])
    E, b, w = np.zeros((1, 6)), np.zeros(1), np.zeros(1)
    step = 1e-4
    for h in np.arange(1.0, 0.0, -step):
        if ceiling_row_into(np.array([0.0, 0.0, 0.08 + h, 0, 0, 0]), Xd, avoid, E, b, w, 0):
            break
    else:
        pytest.fail("the row was never written")
    assert CEILING_EDGE - RATE**2 * step <= b[0] < CEILING_EDGE
    assert h == pytest.approx(CEILING_BAND + 2 * speed / RATE, abs=2 * step)


@pytest.mark.parametrize("gap", [-0.01, float("nan"), "high"])
def test_a_bad_ceiling_gap_is_named(gap):
    with pytest.raises(cr.ConfigError, match="ceiling_gap"):
        AvoidanceSettings(safety_radius=0.25, alpha=1.0, weights=LQRSettings(10.0, 30.0, 1.0),
                          law="cbf", ceiling_gap=gap)  # fmt: skip


def test_a_ceiling_needs_an_up():
    with pytest.raises(cr.ConfigError, match="gravity is zero"):
        _ceiling(0.08, gravity=(0.0, 0.0, 0.0))


def test_a_ceiling_over_an_end_is_refused_by_name():
    av = AvoidanceSettings(safety_radius=0.25, alpha=1.0, weights=LQRSettings(10.0, 30.0, 1.0),
                           law="cbf", ceiling_gap=0.08)  # fmt: skip
    # IPAnema 1 has anchors at z = 0 and z = 2 (gravity −z): its lowest anchor lies under the
    # workspace, so a ceiling 8 cm below it (z = −0.08) has the home pose, z = 1, 1.08 m above
    sc = cr.load_scenario("ipanema1-regulation")
    with pytest.raises(cr.ConfigError, match=r"ceiling_gap: the start lies 1\.08 m above"):
        sc.with_changes(avoidance=av)
    # ICaSbot (z down, anchors at z = 0): a goal 5 cm below the anchors is 3 cm above it
    ic = cr.load_scenario("sec32-ee-o1")
    with pytest.raises(cr.ConfigError, match=r"ceiling_gap: the goal lies 0\.03 m above"):
        ic.with_changes(avoidance=av, goal=[0.0, 0.0, 0.05, 0, 0, 0])
    assert ic.with_changes(avoidance=av).avoidance.ceiling_gap == 0.08  # its ends lie below


def test_the_ceiling_keeps_a_robot_chased_from_below_off_the_anchors_plane(tmp_path):
    # a saved hard-campaign case: a crossing obstacle rises under the end-effector at 0.3 m/s;
    # its barrier pushes the robot up to the anchors' plane (z = 0), where cable 6 is struck
    sc = cr.load_scenario(Path(__file__).parent / "data" / "hard-seed32-case123.toml")
    sc = sc.with_changes(duration=3.0)
    assert sc.avoidance.ceiling_gap is None
    free = cr.simulate(sc, warn=False)
    assert free.X[:, 2].min() < 0.03 and free.summary["obstacles"]["collided"]
    capped = sc.with_changes(avoidance=dataclasses.replace(sc.avoidance, ceiling_gap=0.08))
    from cablerobot.scenario_writer import scenario_toml

    path = tmp_path / "capped.toml"
    path.write_text(scenario_toml(capped, "icasbot"))
    again = cr.load_scenario(path)
    assert again.avoidance.ceiling_gap == 0.08
    r = cr.simulate(again, warn=False)
    assert not r.summary["obstacles"]["collided"]
    assert r.X[:, 2].min() > 0.08 - 0.01  # kept within the barrier's give of the ceiling


def _pressed_rows(ceiling_weight):
    """The end-effector 5 mm under the ceiling at rest, an obstacle 1 cm under its sphere
    rising at 0.3 m/s: the ceiling's row and the clearance's, which no command keeps both."""
    avoid = _ceiling(0.08)
    X = np.array([0.0, 0.0, 0.085, 0.0, 0.0, 0.0])
    Xd = np.zeros(6)
    E, b, w = np.zeros((2, 6)), np.zeros(2), np.zeros(2)
    assert ceiling_row_into(X, Xd, avoid, E, b, w, 0) == 1
    w[0] = ceiling_weight
    c = X[:3] + np.array([0.0, 0.0, R_EE + 0.02 + MARGIN + 0.01])
    Eo, bo, wo, _ = _rows(X, Xd, Obstacle.moving(c, [0.0, 0.0, -0.3], 0.02))
    E[1], b[1], w[1] = Eo[0], bo[0], wo[0]  # the end-effector's row (the cables' are far)
    return X, Xd, E, b, w


@pytest.mark.parametrize("ceiling_weight", [CEILING_WEIGHT, BARRIER_WEIGHT])
def test_the_ceiling_gives_way_before_a_clearance(ceiling_weight):
    # in z (down) the rows read: up-acceleration ≤ b_c (ceiling), ≥ −b_o (clearance), and
    # −b_o > b_c. The penalised QP splits the conflict as the weights stand: with the
    # ceiling's own weight the clearance's row breaks by about w_c / (w_c + w_o) of it (1 %),
    # with the clearances' weight by half (how the ceiling weighed before)
    X, Xd, E, b, w = _pressed_rows(ceiling_weight)
    np.testing.assert_allclose(E[:, :3], [[0, 0, -1], [0, 0, 1]], atol=1e-12)
    conflict = -b[1] - b[0]
    assert conflict > 1.0  # m/s², a real conflict
    model = ROBOT.model(1.0)
    u = np.zeros(6)
    T_u, tau_u, ok, res_u = feedback_linearization(X, Xd, u, model, EXACT)
    _, S, bias = cable_state(X, Xd, model.anchors, model.attachments)
    W = np.diag([1.0, 1, 1, 9, 9, 9])
    v, T, _, changed, ok, _ = give_way(X, Xd, u, T_u, tau_u, res_u, model, EXACT, 1.0, W, E, b,
                                        w, 2, S, bias)  # fmt: skip
    assert ok and changed and T.min() >= 1.0 - 1e-9
    broken = E @ v - b  # > 0: by how much each row is broken [m/s²]
    share = w[0] / (w[0] + w[1])
    assert broken[1] == pytest.approx(share * conflict, rel=0.05)
    assert broken[0] == pytest.approx((1 - share) * conflict, rel=0.05)


def test_a_command_breaking_only_the_ceiling_gives_way():
    # the give-way is called where a kept row is broken: the ceiling's weighs less than a
    # clearance's, more than the nominal command's approach rows, which never call it
    avoid = _ceiling(0.08)
    work = av.avoidance_workspace(1, 6)
    X = np.array([0.0, 0.0, 0.085, 0.0, 0.0, 0.0])
    assert ceiling_row_into(X, np.zeros(6), avoid, work.limits, work.bounds, work.weights, 0) == 1
    T_u = np.full(6, 20.0)  # well above the floor
    work.u[:] = 0.0
    work.u[2] = -5.0  # straight up, into the ceiling
    assert work.limits[0] @ work.u > work.bounds[0]
    assert av.must_give_way(avoid, True, T_u, work, 1)
    work.weights[0] = PENALTY_WEIGHT  # an approach row's: never a reason to give way
    assert not av.must_give_way(avoid, True, T_u, work, 1)
