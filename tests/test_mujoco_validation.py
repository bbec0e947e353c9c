"""cablerobot against an independent physics engine (MuJoCo, the optional validation extra)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import cablerobot as cr
from cablerobot.errors import ConfigError

mv = pytest.importorskip("cablerobot.mujoco_validation")
pytest.importorskip("mujoco")

ROBOT = cr.load_robot("icasbot")


def _state(seed):
    rng = np.random.default_rng(seed)
    X = np.array([*rng.uniform(-0.12, 0.12, 2), rng.uniform(0.15, 0.6), *rng.uniform(-0.4, 0.4, 3)])
    return X, rng.normal(scale=0.8, size=6), rng.uniform(0.5, 40.0, 6)


@given(st.integers(0, 10_000))
def test_cable_lengths_match_mujoco_tendons(seed):
    X, _, _ = _state(seed)
    np.testing.assert_allclose(mv.cable_lengths(ROBOT, X), ROBOT.cable_lengths(X), atol=1e-12)


@given(st.integers(0, 10_000))
def test_eq1_accelerations_match_mujoco(seed):
    # MuJoCo: quaternions, body-frame ω, tendon Jacobians of its own; here Eq. (1) in Euler rates
    X, Xd, T = _state(seed)
    a_mj = mv.forward_dynamics(ROBOT, X, Xd, T, payload=1.0)
    a = ROBOT.forward_dynamics(X, Xd, T, payload=1.0)
    np.testing.assert_allclose(a_mj, a, rtol=1e-9, atol=1e-9)


def test_the_comparison_sees_a_wrong_model():
    X, Xd, T = _state(1)
    a_mj = mv.forward_dynamics(ROBOT, X, Xd, T, payload=1.0)
    assert np.abs(a_mj - ROBOT.forward_dynamics(X, Xd, T, payload=0.0)).max() > 1e-2


def test_closed_loop_with_rotation_matches_mujoco():
    sc = cr.load_scenario("sec31-qz50").with_changes(
        start=[0.05, 0.0, 0.45, 0.2, -0.1, 0.3], goal=[-0.05, 0.05, 0.2, -0.1, 0.15, -0.2],
        duration=3.0,
    )  # fmt: skip
    d = mv.compare(sc)
    # the same RK4 at 1 ms on two coordinate systems (Euler angles, quaternions)
    assert d["max_position_diff"] < 1e-9
    assert d["max_angle_diff"] < 1e-8
    assert d["max_tension_diff"] < 1e-6
    moved = np.linalg.norm(np.subtract(d["final_position_mujoco"], sc.start[:3]))
    assert moved > 0.2  # the run went somewhere


def test_motor_plant_is_refused():
    sc = cr.load_scenario("sec31-qz50").with_changes(plant="motor")
    with pytest.raises(ConfigError, match="plant"):
        mv.simulate(sc)


def test_cli_validate(tmp_path, capsys):
    import json

    from cablerobot.cli import main

    out = tmp_path / "v.json"
    assert main(["validate", "sec31-qz5", "--states", "3", "--out", str(out)]) == 0
    assert "MuJoCo against cablerobot, sec31-qz5" in capsys.readouterr().out
    d = json.loads(out.read_text())
    assert d["random_states"] == 3
    assert d["max_length_diff"] < 1e-12 and d["max_rel_acceleration_diff"] < 1e-9
    assert d["max_position_diff"] < 1e-9
