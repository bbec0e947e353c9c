import numpy as np
import pytest
import scipy.linalg

import cablerobot as cr
from cablerobot.verdict import torque_share


@pytest.fixture(scope="module")
def sec31():
    return {name: cr.simulate(cr.load_scenario(name)) for name in ("sec31-qz50", "sec31-qz5")}


@pytest.mark.parametrize("name, qz", [("sec31-qz50", 50.0), ("sec31-qz5", 5.0)])
def test_section_31_final_points(sec31, name, qz):
    r = sec31[name]
    sc = cr.load_scenario(name)
    assert r.ok and r.t[-1] == pytest.approx(10.0)
    # oracle: steady-state sag of a known-load mismatch, Δm g / (m̂ k_pz), k_pz = √(q_z / r_z)
    m_true = sc.robot.mass + sc.payload
    m_hat = sc.assumed_mass + sc.assumed_payload
    sag = (m_true - m_hat) * 9.81 / (m_hat * np.sqrt(qz / 0.1))
    assert r.X[-1, 2] - sc.goal[2] == pytest.approx(sag, abs=2e-4)
    # the paper's Eq. (19) within 1 mm in every coordinate
    np.testing.assert_allclose(r.X[-1, :3], sc.paper["final_pose"][:3], atol=1e-3)


def test_section_31_velocity_and_acceleration_start_and_end(sec31):
    sc = cr.load_scenario("sec31-qz50")
    r = sec31["sec31-qz50"]
    assert np.all(r.Xd[0] == 0.0)
    assert np.linalg.norm(r.Xd[-1, :3]) < 1e-4
    assert np.linalg.norm(r.Xdd[-1, :3]) < 1e-4
    # the first sample's acceleration is the step response of Eq. (5): the plant obeys
    # D Ẍ = D̂ u + ĝ̂ − ĝ with u = −K e(0), ĝ = −m g and g = +9.81 ẑ (z down)
    u0 = -sc.regulator.gain() @ np.concatenate([sc.start - sc.goal, np.zeros(6)])
    m_true, m_hat = sc.robot.mass + sc.payload, sc.assumed_mass + sc.assumed_payload
    a0 = (m_hat * u0[:3] + (m_true - m_hat) * np.array([0, 0, 9.81])) / m_true
    np.testing.assert_allclose(r.Xdd[0, :3], a0, rtol=1e-9, atol=1e-12)


def test_higher_gain_is_faster_and_needs_more_torque(sec31):
    hi, lo = sec31["sec31-qz50"], sec31["sec31-qz5"]
    assert np.abs(hi.Xd[:, 2]).max() > np.abs(lo.Xd[:, 2]).max()
    assert hi.summary["peak_torque"] > lo.summary["peak_torque"]
    assert hi.summary["final_position_error_norm"] < lo.summary["final_position_error_norm"]


@pytest.mark.parametrize("plant", ["tension", "motor"])
def test_perfect_model_gives_exact_linear_error_dynamics(plant):
    # Oracle: with the controller's model equal to the plant, feedback linearization leaves
    # ë = u = −K e per DOF; the run must follow the linear closed loop exp((A − BK) t) up to
    # the zero-order hold of the command, whose error is first order in the hold time.
    sc = cr.load_scenario("sec31-qz50")
    sc = sc.with_changes(model_mass=sc.robot.mass, duration=2.0, plant=plant)
    A, B = cr.regulator.error_system()
    Acl = A - B @ sc.regulator.gain()
    e0 = np.concatenate([sc.start - sc.goal, np.zeros(6)])
    worst = []
    for dt in (1e-3, 1e-4):
        r = cr.simulate(sc.with_changes(dt=dt))
        ks = np.linspace(0, len(r.t) - 1, 41).astype(int)
        err = [scipy.linalg.expm(Acl * r.t[k]) @ e0 - np.r_[r.X[k] - sc.goal, r.Xd[k]] for k in ks]
        worst.append(np.abs(err).max())
    # measured: 1.6e-4 at 0.1 ms (in ż, against a 0.7 m/s peak), ten times less per decade
    assert worst[1] < 2.5e-4
    assert worst[0] / worst[1] > 8  # first-order convergence in the hold time


def test_controller_period_hold_is_applied():
    sc = cr.load_scenario("sec31-qz5").with_changes(duration=1.0, control_period=0.01)
    r = cr.simulate(sc)
    # the commanded tension is constant within each 10-step hold and changes between holds
    held = r.tensions_cmd[:10]
    assert np.all(held == held[0])
    assert np.any(r.tensions_cmd[10] != r.tensions_cmd[9])


def test_slack_is_reported_not_clamped():
    # a very stiff, fast regulator from a low start commands negative tensions
    sc = cr.load_scenario("sec31-qz50").with_changes(
        regulator=cr.LQRSettings(q_pos=[1, 1, 5e5, 1, 1, 1], q_vel=1, r=[1, 1, 0.1, 1, 1, 1]),
        start=[0.0, 0.0, 0.2, 0, 0, 0],
        goal=[0.0, 0.0, 0.5, 0, 0, 0],
        duration=1.0,
    )
    with pytest.warns(cr.SlackCableWarning, match="not clamped"):
        r = cr.simulate(sc)
    assert r.summary["slack"]["commanded"]["samples"] > 0
    assert r.tensions_cmd.min() < 0  # recorded as commanded, not clamped
    assert r.summary["min_tension"] == pytest.approx(r.tensions.min())
    stopped = cr.simulate(sc.with_changes(stop_on_slack=True), warn=False)
    assert stopped.summary["status"] == "slack"
    assert stopped.t[-1] < 1.0


def test_divergence_ends_the_run_without_nan():
    # a controller period far too long for its gains (k_d T_s ≫ 2) destabilises the loop
    sc = cr.load_scenario("sec31-qz50").with_changes(control_period=0.2, duration=30.0)
    r = cr.simulate(sc, warn=False)
    for arr in (r.X, r.Xd, r.tensions, r.torques):
        assert np.all(np.isfinite(arr))
    assert r.summary["status"] in {"diverged", "singular"}
    assert "at t =" in r.summary["message"]
    assert r.t[-1] < 30.0


def test_the_verdict_names_every_violated_limit():
    import warnings

    warnings.simplefilter("ignore")
    ok = cr.simulate(cr.load_scenario("cogiro-regulation"))
    assert ok.verdict["ok"] and ok.verdict["text"] == "ok"
    # the paper's O1: a torque beyond the motor line, the goal inside the obstacle's keep-out
    r = cr.simulate(cr.load_scenario("sec32-ee-o1"))
    kinds = [v["constraint"] for v in r.verdict["violations"]]
    assert r.ok and not r.verdict["ok"]
    assert kinds[0] == "torque" and "accuracy" in kinds and kinds[-1] == "goal keep-out"
    # the torque entry's motor, time and share agree with the logs
    v = r.verdict["violations"][0]
    k = round(v["time"] / 1e-3)
    share = torque_share(cr.load_robot("icasbot"), r.torques[k : k + 1], r.omega[k : k + 1])
    assert share[0, v["index"] - 1] == pytest.approx(v["value"]) and v["value"] > 1.0
    assert np.all(torque_share(cr.load_robot("icasbot"), r.torques[:k], r.omega[:k]) <= 1.0)


def test_the_stop_rules_hand_checked():
    """The integrator's stop rules on hand-made samples: any negative tension is slack, a
    cable's clearance counts as much as the end-effector's, and the pitch stop is two-sided."""
    from cablerobot.core import integrator as it

    loop = it.Loop(10, 1e-3, 1, it.PLANT_TENSION, True, True)
    ok_T = np.full(6, 5.0)
    ce, cc = np.array([0.1]), np.full((1, 6), 0.1)
    assert it.sample_stop(loop, 1, ce, cc, ok_T) == it.STATUS_OK
    assert it.sample_stop(loop, 1, ce, cc, np.array([5, 5, 5, 5, 5, -1e-3])) == it.STATUS_SLACK_STOP
    cc_hit = cc.copy()
    cc_hit[0, 3] = -1e-4
    assert it.sample_stop(loop, 1, ce, cc_hit, ok_T) == it.STATUS_COLLISION
    assert it.sample_stop(loop, 1, np.array([-1e-4]), cc, ok_T) == it.STATUS_COLLISION
    off = it.Loop(10, 1e-3, 1, it.PLANT_TENSION, False, False)
    assert it.sample_stop(off, 1, ce, cc_hit, -ok_T) == it.STATUS_OK
    edge = np.pi / 2 - 1e-4
    assert it.step_stop(True, True, 0.3, 0.29) == it.STATUS_OK
    assert it.step_stop(True, True, edge, edge - 1e-3) == it.STATUS_PITCH_SINGULAR
    assert it.step_stop(True, True, -edge, -edge + 1e-3) == it.STATUS_PITCH_SINGULAR
    assert it.step_stop(True, True, 0.9, 0.2) == it.STATUS_DIVERGED


def test_a_slightly_negative_tension_is_slack_in_the_summary():
    """A plant tension of −0.1 N (not only below −1 N) is reported slack, with its cable."""
    from cablerobot.simulation import _first_negative

    t = np.array([0.0, 0.1, 0.2])
    T = np.array([[5.0] * 6, [5, 5, -0.1, 5, 5, 5], [5.0] * 6])
    out = _first_negative(t, T)
    assert out == {"samples": 1, "first_time": 0.1, "cables": [3]}


def test_the_summary_names_the_cable_and_time_of_the_least_tension():
    """Hand-made tensions (everything else from a short real run): the least, 0.7 N, is
    cable 4's at the second sample."""
    from cablerobot.core.integrator import STATUS_OK
    from cablerobot.simulation import summarize

    sc = cr.load_scenario("sec31-qz50").with_changes(duration=0.002)
    r = cr.simulate(sc, warn=False)
    T = np.full_like(r.tensions, 9.0)
    T[1, 3] = 0.7
    T[2, 0] = 0.8
    s = summarize(sc, r.t, r.X, r.Xd, r.Xdd, T, r.tensions_cmd, r.torques, r.omega, STATUS_OK)
    assert (s["min_tension"], s["min_tension_cable"], s["min_tension_time"]) == (0.7, 4, r.t[1])


def test_the_logged_torque_carries_the_drum_motion_of_the_run():
    """Eq. (2) along a logged run: τ = r T + J β̈ + C_v β̇ with β̈ differenced from the logged
    drum speeds (central differences). Within 1 % of the drum-inertia term's peak: leaving
    that term out would miss by all of it."""
    sc = cr.load_scenario("sec31-qz50").with_changes(duration=1.0)
    r = cr.simulate(sc, warn=False)
    robot, dt = sc.robot, sc.dt
    betadd = (r.omega[2:] - r.omega[:-2]) / (2 * dt)
    inertia_term = robot.drum_inertia * betadd
    expected = (robot.drum_radius * r.tensions[1:-1] + inertia_term
                + robot.viscous_friction * r.omega[1:-1])  # fmt: skip
    assert np.abs(r.torques[1:-1] - expected).max() <= 0.01 * np.abs(inertia_term).max()


def test_a_duration_not_a_whole_number_of_steps_runs_the_nearest_whole_number():
    # 0.2 s at 0.7 ms is 285.7 steps: the run makes 286, and its time says so
    sc = cr.load_scenario("sec31-qz50").with_changes(duration=0.2, dt=0.0007)
    assert sc.n_steps == 286
    res = cr.simulate(sc)
    assert len(res.t) == 287
    assert res.t[-1] == pytest.approx(286 * 0.0007, rel=1e-12)
    assert res.summary["duration"] == pytest.approx(0.2002, rel=1e-9)
