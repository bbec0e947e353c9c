"""Fields left unset follow the fields they default to: a scenario's model load and model
mass, and the avoidance settings' standoff and cable α.

Resolved at construction, they kept their first values through ``with_changes`` (and so
through a sweep): a sweep over ``payload`` on a base with a known load became a study of a
model error, and a scenario moved to another robot kept the first robot's end-effector mass
in its controller (CoGiRo, 91 kg, then fell under a model of ICaSbot's 1.09 kg).
"""

import numpy as np
import pytest

import cablerobot as cr
from cablerobot.errors import ConfigError
from cablerobot.scenario_writer import scenario_toml
from cablerobot.sweep_spec import apply


def test_an_unset_model_load_follows_the_payload():
    sc = cr.load_scenario("sec41-baseline")  # plant 0 kg, model load unset
    assert sc.model_payload is None and sc.assumed_payload == 0.0
    heavier = sc.with_changes(payload=1.5)
    assert heavier.model_payload is None
    assert heavier.assumed_payload == 1.5
    assert heavier.core_inputs().model_hat.mass == pytest.approx(sc.robot.mass + 1.5, abs=0)
    # the same through a sweep's run
    assert apply(sc, {"payload": 1.5}).assumed_payload == 1.5


def test_a_set_model_load_is_kept_when_the_payload_changes():
    sc = cr.load_scenario("sec41-baseline").with_changes(model_payload=0.5)
    changed = sc.with_changes(payload=1.5)
    assert changed.model_payload == 0.5 and changed.assumed_payload == 0.5
    assert changed.core_inputs().model_hat.mass == pytest.approx(sc.robot.mass + 0.5, abs=0)


def test_an_unset_model_mass_follows_the_robot():
    icasbot = cr.load_scenario("sec41-baseline")
    cogiro = cr.load_robot("cogiro")
    home = np.asarray(cogiro.home_pose, float)
    up = np.array([0, 0, 0.05, 0, 0, 0])
    moved = icasbot.with_changes(robot=cogiro, start=home, goal=home + up, duration=2.0,
                                 tension_distribution="auto")  # fmt: skip
    assert moved.assumed_mass == cogiro.mass
    r = cr.simulate(moved, warn=False)
    # a model of the right mass holds the 91 kg platform; one of 1.09 kg let it fall
    assert r.ok
    assert np.linalg.norm(r.X[-1, :3] - moved.goal[:3]) < 0.01


def test_a_set_model_mass_is_kept_and_checked():
    sc = cr.load_scenario("sec31-qz50")  # the paper's model mass, 1.0 kg on a 1.09 kg robot
    assert sc.model_mass == 1.0 and sc.assumed_mass == 1.0
    for bad, field in ((-1.0, "model_mass"), (float("nan"), "model_mass")):
        with pytest.raises(ConfigError, match=field):
            sc.with_changes(model_mass=bad)
    with pytest.raises(ConfigError, match="model_payload"):
        sc.with_changes(model_payload=-0.1)


def test_a_written_scenario_keeps_an_unset_model_load_unset(tmp_path):
    sc = cr.load_scenario("sec41-baseline").with_changes(payload=0.7)
    path = tmp_path / "x.toml"
    path.write_text(scenario_toml(sc, sc.robot.name))
    back = cr.load_scenario(path)
    assert back.model_payload is None and back.model_mass is None
    assert back.with_changes(payload=1.2).assumed_payload == 1.2


def test_the_summary_reports_the_load_in_use():
    sc = cr.load_scenario("sec41-baseline").with_changes(payload=0.4, duration=0.05)
    assert cr.simulate(sc, warn=False).summary["model_payload"] == 0.4


def test_unset_avoidance_defaults_follow_the_law_and_alpha():
    import dataclasses

    from cablerobot.obstacles import CBF_NOMINAL_MARGIN, GUARDED_MARGIN

    av = cr.load_scenario("sec33-moving").avoidance
    assert av.margin is None and av.alpha_cable is None
    cbf = dataclasses.replace(av, law="cbf")
    assert cbf.effective_margin == CBF_NOMINAL_MARGIN
    assert cbf.pack(0.1).margin == CBF_NOMINAL_MARGIN
    assert dataclasses.replace(cbf, law="guarded").pack(0.1).margin == GUARDED_MARGIN
    wider = dataclasses.replace(av, alpha=2.0 * av.alpha)
    assert wider.pack(0.1).c_alpha_cable == 2.0 * av.alpha
    # set values are kept whatever the law or alpha
    fixed = dataclasses.replace(av, margin=0.02, alpha_cable=3.0)
    moved = dataclasses.replace(fixed, law="cbf", alpha=7.0)
    assert moved.pack(0.1).margin == 0.02 and moved.pack(0.1).c_alpha_cable == 3.0
    with pytest.raises(ConfigError, match="margin"):
        dataclasses.replace(av, margin=-0.01)
