"""Scenario files written from Scenario objects reload to the same scenario (the same run)."""

import numpy as np
import pytest

import cablerobot as cr
from cablerobot.errors import ConfigError
from cablerobot.scenario_writer import scenario_toml


@pytest.mark.parametrize("name", ["sec31-qz50", "sec33-moving", "sec42-midpath",
                                  "cogiro-regulation"])  # fmt: skip
def test_a_written_scenario_reloads_to_the_same_run(name, tmp_path):
    sc = cr.load_scenario(name).with_changes(duration=0.5)
    path = tmp_path / "x.toml"
    path.write_text(scenario_toml(sc, sc.robot.name, description="round trip"))
    back = cr.load_scenario(path)
    a, b = cr.simulate(sc, warn=False), cr.simulate(back, warn=False)
    np.testing.assert_array_equal(a.X, b.X)
    np.testing.assert_array_equal(a.tensions, b.tensions)
    assert back.description == "round trip"


def test_waypoints_and_strange_names_survive(tmp_path):
    ob = cr.load_scenario("sec33-moving").obstacles[0]
    from cablerobot.obstacles import Obstacle

    path_ob = Obstacle.path([0.0, 1.0, 2.5], [[0.1, 0, 0.3], [0.1, 0.1, 0.3], [0, 0.1, 0.35]],
                            0.02, name='odd "name"\\')  # fmt: skip
    sc = cr.load_scenario("sec33-moving").with_changes(obstacles=(ob, path_ob), duration=0.2)
    path = tmp_path / "w.toml"
    path.write_text(scenario_toml(sc, "icasbot"))
    back = cr.load_scenario(path).obstacles[1]
    np.testing.assert_array_equal(back.times, path_ob.times)
    np.testing.assert_array_equal(back.points, path_ob.points)
    assert back.name == path_ob.name


def test_what_a_file_cannot_say_is_refused():
    from cablerobot.obstacles import Obstacle

    sc = cr.load_scenario("sec31-qz50")
    odd = Obstacle(0.02, [0.0, 1.0], [[0, 0, 0.3], [0, 0.1, 0.3]], [0.1, 0, 0])
    with pytest.raises(ConfigError, match="moves on after its waypoints"):
        scenario_toml(sc.with_changes(obstacles=(odd,)), "icasbot")
    with pytest.raises(ConfigError, match="digital"):
        scenario_toml(cr.load_scenario("sec5-regulation"), "icasbot-table6")
