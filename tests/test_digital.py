"""The experiment-like mode (paper Section 5): digital loop, sensors, hardware, bad input."""

import dataclasses

import numpy as np
import pytest

import cablerobot as cr
from cablerobot.core import sensors as sn
from cablerobot.digital import DigitalSettings, HardwareSettings, SensorSettings
from cablerobot.errors import ConfigError


@pytest.fixture(scope="module")
def sec5():
    sc = cr.load_scenario("sec5-regulation")
    return sc, cr.simulate(sc, warn=False)


def test_ideal_digital_loop_is_the_continuous_motor_loop():
    # perfect sensors, ideal motors, rigid cables, both periods = dt: the same run to rounding
    sc = cr.load_scenario("sec31-qz50").with_changes(plant="motor", duration=2.0)
    ref = cr.simulate(sc, warn=False)
    dig = sc.with_changes(
        digital=DigitalSettings(outer_period=sc.dt, inner_period=sc.dt),
        sensors=SensorSettings(ideal=True, pose_period=sc.dt),
        hardware=HardwareSettings(motor="ideal"),
    )
    r = cr.simulate(dig, warn=False)
    for key in ("X", "Xd", "tensions", "torques", "omega"):
        np.testing.assert_allclose(getattr(r, key), getattr(ref, key), rtol=0, atol=1e-12,
                                   err_msg=key)  # fmt: skip


def test_commands_change_only_at_their_period(sec5):
    sc, r = sec5
    outer = round(sc.digital.outer_period / sc.dt)
    inner = round(sc.digital.inner_period / sc.dt)
    k = np.arange(len(r.t))
    changed_T = np.flatnonzero(np.any(np.diff(r.tensions_cmd, axis=0) != 0, axis=1)) + 1
    assert changed_T.size > 50 and np.all(k[changed_T] % outer == 0)
    changed_d = np.flatnonzero(np.any(np.diff(r.digital["command"], axis=0) != 0, axis=1)) + 1
    assert changed_d.size > 500 and np.all(k[changed_d] % inner == 0)
    changed_X = np.flatnonzero(np.any(np.diff(r.digital["X_est"], axis=0) != 0, axis=1)) + 1
    assert np.all(k[changed_X] % outer == 0)


def test_encoder_quantisation_statistics():
    counts = 600
    step = 2 * np.pi / counts
    angles = np.random.default_rng(0).uniform(-20, 20, 100_000)
    err = np.array([sn.encoder_reading(a, counts) for a in angles]) - angles
    # floor quantisation: error uniform on (−step, 0]
    assert err.max() <= 0 and err.min() > -step
    assert err.mean() == pytest.approx(-step / 2, rel=0.02)
    assert err.var() == pytest.approx(step**2 / 12, rel=0.03)


def test_pose_noise_statistics_and_seed():
    settings = SensorSettings(seed=7, camera_noise=0.002, laser_noise=0.001, tilt_noise=0.003,
                              yaw_noise=0.004, pose_bias=(0.001, 0, 0, 0, 0.002, 0))  # fmt: skip
    s = settings.pack(1e-3)
    X = np.array([0.1, -0.2, 0.5, 0.01, 0.02, 0.03])
    out = np.empty(6)

    def draw(n):
        sn.seed(7)
        rows = np.empty((n, 6))
        for i in range(n):
            sn.measure_pose(X, s, out)
            rows[i] = out
        return rows

    a = draw(20_000)
    np.testing.assert_allclose(a.mean(axis=0), X + s.pose_bias, atol=4 * s.pose_noise.max() / 140)
    np.testing.assert_allclose(a.std(axis=0), s.pose_noise, rtol=0.03)
    np.testing.assert_array_equal(draw(50), a[:50])  # reproducible from the seed


def test_inner_loop_settles_within_its_design():
    # one drum (its inertia plus its share of the platform) under the inner PD, sampled and
    # held at the inner period, after a step of the reference
    sc = cr.load_scenario("sec5-regulation")
    d = sc.digital.pack(sc.robot, sc.payload, sc.dt)
    r0 = sc.robot
    j_eff = r0.drum_inertia[0] + r0.drum_radius[0] ** 2 * (r0.mass + sc.payload) / r0.n_cables
    dt, every = sc.dt, d.inner_every
    beta, rate, tau = 0.0, 0.0, 0.0
    ts, bs = [], []
    for k in range(int(1.0 / dt)):
        if k % every == 0:
            tau = d.kp[0] * (0.1 - beta) + d.kd[0] * (0.0 - rate)
        rate += dt * tau / j_eff
        beta += dt * rate
        ts.append(k * dt)
        bs.append(beta)
    bs = np.array(bs)
    outside = np.flatnonzero(np.abs(bs - 0.1) > 0.02 * 0.1)
    settled = ts[outside[-1] + 1]
    assert settled <= sc.digital.settling_time()
    assert abs(bs[-1] - 0.1) < 1e-3


@pytest.mark.parametrize("name", ["sec5-regulation", "sec5-obstacle"])
def test_section5_cases_run_and_converge(name):
    sc = cr.load_scenario(name)
    r = cr.simulate(sc, warn=False)
    assert r.summary["status"] == "ok"
    assert r.summary["final_position_error_norm"] < 0.03
    assert r.digital["T_meas"].shape == r.tensions.shape
    # the PWM saturates during the fast first second (Table VI limits the drum speed)
    assert 0 < r.summary["digital"]["duty_saturated_share"] < 0.2
    assert np.abs(r.omega).max() <= sc.robot.no_load_speed.max() * 1.05
    if sc.obstacles:
        assert not r.summary["obstacles"]["collided"]
        assert cr.simulate(sc, avoidance=False, warn=False).summary["obstacles"]["collided"]


def test_elastic_cables_and_backlash_change_the_run(sec5):
    sc, r = sec5
    stiff = cr.simulate(sc.with_changes(hardware=dataclasses.replace(sc.hardware, cables="rigid",
                                                                       backlash=0.0)),
                        warn=False)  # fmt: skip
    assert np.abs(stiff.tensions - r.tensions).max() > 0.1
    # an elastic cable's tension follows its stretch: at rest at the start it is the static one
    T0 = sc.robot.static_tensions(sc.start, sc.payload)
    np.testing.assert_allclose(r.tensions[0], T0, rtol=1e-6)


def test_simulate_command_runs_section5(tmp_path, capsys):
    from cablerobot.cli import main

    # it completes without collision, but its verdict fails (the Table VI motors are pushed past
    # their line, the goal lies inside the obstacle's 3 cm keep-out): exit 1
    assert main(["simulate", "sec5-obstacle", "--out", str(tmp_path), "--no-figures"]) == 1
    out = capsys.readouterr().out
    assert "no collision" in out and "goal keep-out" in out.strip().splitlines()[-1]


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: DigitalSettings(outer_period=0.1, inner_period=0.2), "inner_period: .* longer"),
        (lambda: DigitalSettings(outer_period=0.1, inner_period=0.03), "whole multiple"),
        (lambda: SensorSettings(camera_noise=-0.001), "camera_noise: must be non-negative"),
        (lambda: SensorSettings(encoder_counts=0), "encoder_counts: must be a whole number"),
        (lambda: SensorSettings(seed=-1), "seed: must lie in"),
        (lambda: HardwareSettings(motor="stepper"), "motor: must be 'dc' or 'ideal'"),
        (lambda: HardwareSettings(backlash=-0.1), "backlash: must be non-negative"),
    ],
)
def test_bad_digital_settings_name_the_field(make, message):
    with pytest.raises(cr.ConfigError, match=message):
        make()


def test_periods_must_fit_the_step(tmp_path):
    text = cr.presets.resolve("sec5-regulation", "scenarios").read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("dt = 0.001", "dt = 0.0007"))
    with pytest.raises(cr.ConfigError, match=r"bad.toml: .*period: .* whole multiple of dt"):
        cr.load_scenario(bad)
    bad.write_text(text.replace("outer_period = 0.1 ", "outer_period = 0.105 "))
    with pytest.raises(cr.ConfigError, match=r"bad.toml: digital.outer_period: 0.105 s must be a "
                       r"whole multiple of inner_period = 0.01 s"):  # fmt: skip
        cr.load_scenario(bad)
    bad.write_text(text.replace("[digital]", "[digital]\nouter_periodd = 0.1"))
    with pytest.raises(cr.ConfigError, match="outer_periodd"):
        cr.load_scenario(bad)


def test_digital_loop_on_an_eight_cable_robot():
    sc = cr.load_scenario("cogiro-regulation").with_changes(
        digital=DigitalSettings(),
        hardware=HardwareSettings(
            cables="elastic", axial_stiffness=2e6, backlash=0.005, gear_stiffness=5e4
        ),
    )
    r = cr.simulate(sc, warn=False)
    assert r.summary["status"] == "ok" and r.tensions.shape[1] == 8
    assert r.summary["final_position_error_norm"] < 0.01
    assert r.summary["digital"]["slack_cable_samples"] == 0


def test_the_digital_inputs_start_at_rest_at_the_start_pose():
    sc = cr.load_scenario("sec5-regulation")
    di = sc.digital_inputs()
    n = sc.robot.n_cables
    assert di.y0.shape == (12 + 4 * n,)
    np.testing.assert_array_equal(di.y0[:6], sc.start)
    np.testing.assert_array_equal(di.y0[6:12], 0.0)
    # elastic cables: free lengths shortened by the static tension's stretch, q0 EA / (EA + T0)
    T0 = sc.robot.static_tensions(sc.start, sc.payload)
    EA = di.hardware.axial_stiffness
    assert sc.hardware.cables == "elastic"
    q0 = sc.robot.cable_lengths(sc.start)
    np.testing.assert_allclose(di.hardware.free_length0, q0 * EA / (EA + T0), rtol=1e-12)
    with pytest.raises(ConfigError, match="sec31-qz50: no digital block"):
        cr.load_scenario("sec31-qz50").digital_inputs()
