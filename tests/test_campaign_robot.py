"""The robot campaign: tasks scaled to any robot, its rule, its CLI and its saved failures."""

import json
from pathlib import Path

import numpy as np
import pytest

import cablerobot as cr
from cablerobot import campaign_hard as ch
from cablerobot import campaign_robot as crb
from cablerobot.cli import main
from cablerobot.core.scene import clearances, segment_distance


@pytest.fixture(scope="module")
def robocrane():
    return cr.load_robot("robocrane")


def test_draws_fit_the_robot_and_are_reproducible(robocrane):
    settings = crb.RobotCampaign(robocrane)
    cases = crb.draw_cases(8, settings, seed=0)
    assert [c.index for c in cases] == list(range(8))
    assert crb.draw_cases(8, settings, seed=0) == cases
    assert crb.draw_cases(8, settings, seed=1) != cases
    home = np.asarray(robocrane.home_pose, float)
    for case in cases:
        sc = crb.case_scenario(case, settings)
        assert abs(np.linalg.norm(sc.goal[:3] - home[:3]) - crb.MOVE) < 1e-12
        np.testing.assert_array_equal(sc.start, home)
        np.testing.assert_array_equal(sc.goal[3:], home[3:])
        (radius, _, (point,), _, role), = case.obstacles  # fmt: skip
        assert role == "beside" and crb.RADII[0] <= radius <= crb.RADII[1]
        # beside the midpoint, 0-5 cm outside the end-effector sphere's sweep
        mid = 0.5 * (home[:3] + sc.goal[:3])
        reach = robocrane.ee_radius + radius
        off = segment_distance(home[:3], sc.goal[:3], np.array(point)) - reach
        assert crb.BESIDE[0] - 1e-12 <= off <= crb.BESIDE[1] + 1e-12
        assert np.linalg.norm(np.array(point) - mid) == pytest.approx(off + reach)
        for X, t in ((sc.start, 0.0), (sc.goal, sc.duration)):
            ee, cab = clearances(X, t, robocrane.anchors, robocrane.attachments,
                                 sc.packed_obstacles(), robocrane.ee_radius)  # fmt: skip
            assert min(ee.min(), cab.min()) >= crb.END_CLEARANCE


def test_a_crossing_sphere_runs_through_the_midpoint_and_rests_at_the_mirror(robocrane):
    settings = crb.RobotCampaign(robocrane, crossing=0.35)
    for case in crb.draw_cases(8, settings, seed=0):
        sc = crb.case_scenario(case, settings)
        ob = sc.obstacles[0]
        assert ob.name == "crossing"
        mid = 0.5 * (sc.start[:3] + sc.goal[:3])
        assert segment_distance(ob.points[0], ob.points[-1], mid) < 1e-9
        off = np.linalg.norm(ob.points[-1] - mid) - robocrane.ee_radius - ob.radius
        assert -1e-12 <= off <= crb.BESIDE[1] + 1e-12
        np.testing.assert_array_equal(ob.center(ob.times[-1] + 5.0), ob.points[-1])
        speed = np.linalg.norm(ob.points[-1] - ob.points[0]) / ob.times[-1]
        assert 0.2 * 0.35 - 1e-12 <= speed <= 0.35 + 1e-12


def test_the_settings_reach_the_controller(robocrane):
    base = crb.base_scenario(crb.RobotCampaign(robocrane), "cbf")
    sphere = crb.base_scenario(crb.RobotCampaign(robocrane, alpha=0.3, alpha_distance="sphere"))
    assert sphere.packed_avoidance().alpha_offset == robocrane.ee_radius
    assert base.packed_avoidance().alpha_offset == 0.0
    assert (sphere.avoidance.alpha, base.avoidance.alpha) == (0.3, 1.0)
    assert base.avoidance.safety_radius == pytest.approx(robocrane.ee_radius + crb.SENSING)
    assert base.avoidance.ceiling_gap is None  # no ceiling on a robot of any shape
    hard = ch.base_scenario("cbf")
    assert base.avoidance.speed_limit == hard.avoidance.speed_limit
    assert base.model_payload == hard.model_payload and base.payload == hard.payload
    light = crb.base_scenario(crb.RobotCampaign(robocrane, payload=0.2, load_error=0.05))
    assert (light.model_payload, light.payload) == (0.2, pytest.approx(0.25, abs=1e-15))


def test_a_home_pose_that_cannot_hold_the_payload_is_named(robocrane):
    # RoboCrane's limits bind at 202.5 kg; the settings are refused as they are made
    message = (r"home_pose of robot 'robocrane', which cannot hold the campaign's payload "
               r"\(500 kg for the model, 500.1 kg for the plant")  # fmt: skip
    with pytest.raises(cr.WrenchInfeasibleError, match=message):
        crb.RobotCampaign(robocrane, payload=500.0)


@pytest.mark.parametrize("field, value", [("crossing", -0.1), ("crossing", np.nan),
                                          ("alpha", -1.0), ("alpha", np.nan),
                                          ("alpha_distance", "rim"),
                                          ("duration", 0.0), ("payload", -1.0),
                                          ("load_error", np.inf)])  # fmt: skip
def test_bad_settings_are_refused_by_name(robocrane, field, value):
    with pytest.raises(cr.ConfigError, match=field):
        crb.RobotCampaign(robocrane, **{field: value})


def test_a_robot_with_no_task_is_refused_not_drawn_forever(robocrane, monkeypatch):
    monkeypatch.setattr(crb, "MAX_MISSES", 20)
    monkeypatch.setattr(crb, "END_CLEARANCE", 100.0)  # no end keeps 100 m from the sphere
    with pytest.raises(cr.ConfigError, match=r"no valid case in 20 draws .* 'robocrane'"):
        crb.draw_cases(2, crb.RobotCampaign(robocrane), seed=0)


def test_rows_follow_the_hard_campaigns_rule(robocrane):
    settings = crb.RobotCampaign(robocrane, crossing=0.35)
    cases = crb.draw_cases(3, settings, seed=6)
    rows = crb.run_campaign(cases, settings, "cbf", n_workers=1)
    assert [r["index"] for r in rows] == [0, 1, 2]
    for case, row in zip(cases, rows, strict=True):
        sc = crb.case_scenario(case, settings, "cbf")
        r = cr.simulate(sc, warn=False)
        free = cr.simulate(sc.with_changes(obstacles=()), warn=False)
        assert row["final_error"] == r.summary["final_position_error_norm"]
        assert row["free_final_error"] == free.summary["final_position_error_norm"]
        assert row["moving"]
        ok = r.summary["completed"] and not row["collided"]
        assert row["success"] == (ok and row["final_error"] <= row["free_final_error"] + 0.01)
    s = crb.summarize_campaign(rows)
    assert s["runs"] == 3 and s["successes"] == sum(r["success"] for r in rows)


def test_the_cli_runs_a_robot_file_and_its_failures_reproduce(robocrane, tmp_path, capsys):
    from cablerobot.presets import resolve

    robot_file = tmp_path / "crane.toml"
    robot_file.write_text(resolve("robocrane", "robots").read_text())
    out, folder = tmp_path / "c.json", tmp_path / "fail"
    # seed 6 with a crossing sphere: its first two cases end held far from their goals
    argv = ["campaign", "--kind", "robot", "--robot", str(robot_file), "--law", "cbf",
            "--crossing", "0.35", "--runs", "2", "--seed", "6", "--workers", "1",
            "--save-failures", str(folder), "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    s = json.loads(out.read_text())
    assert (s["kind"], s["seed"], s["crossing"]) == ("robot", 6, 0.35)
    assert s["robot"] == str(robot_file.resolve())
    rows = {r["index"]: r for r in s["per_case"]}
    files = sorted(folder.glob("robot-seed6-case*.toml"))
    assert len(files) == sum(not r["success"] for r in rows.values()) > 0
    for f in files:
        index = int(f.stem.split("case")[-1])
        sc = cr.load_scenario(f)
        assert sc.robot.n_cables == robocrane.n_cables
        r = cr.simulate(sc, warn=False)
        assert r.summary["obstacles"]["collided"] == rows[index]["collided"]
        assert r.summary["final_position_error_norm"] == rows[index]["final_error"]


def test_the_cli_options_of_the_robot_campaign(tmp_path, capsys):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    # no --law: the robot campaign runs the barrier filter unless told otherwise
    common = ["campaign", "--kind", "robot", "--robot", "robocrane", "--runs", "2", "--workers",
              "1"]  # fmt: skip
    assert main([*common, "--out", str(a)]) == 0
    assert main([*common, "--alpha", "0.3", "--alpha-distance", "sphere", "--payload", "0.5",
                 "--load-error", "0.02", "--duration", "8", "--out", str(b)]) == 0  # fmt: skip
    sa, sb = json.loads(a.read_text()), json.loads(b.read_text())
    assert (sa["robot"], sa["seed"], sa["crossing"], sa["slide_hand"], sa["law"]) == (
        "robocrane", 1, 0.0, False, "cbf")  # fmt: skip
    assert (sa["payload"], sa["load_error"], sb["payload"], sb["load_error"]) == (1.0, 0.1, 0.5,
                                                                                  0.02)  # fmt: skip
    assert (sa["duration"], sb["duration"]) == (16.0, 8.0)
    assert (sa["alpha"], sa["alpha_distance"], sb["alpha"], sb["alpha_distance"]) == (
        1.0, "centre", 0.3, "sphere")  # fmt: skip
    # --duration alone changes only where the runs stop: the obstacle-free twins' final errors
    c = tmp_path / "c.json"
    assert main([*common, "--duration", "8", "--out", str(c)]) == 0
    sc = json.loads(c.read_text())
    free = [[r["free_final_error"] for r in s["per_case"]] for s in (sa, sc)]
    assert sc["duration"] == 8.0 and free[0] != free[1]
    assert sa["cases"] == sb["cases"]  # the same draws; another law's settings
    assert [r["final_error"] for r in sa["per_case"]] != [r["final_error"] for r in sb["per_case"]]


@pytest.mark.parametrize("argv, message", [
    (["--kind", "hard", "--crossing", "0.2"], "--crossing: only the robot campaign"),
    (["--alpha", "0.3"], "--alpha: only the robot campaign"),
    (["--kind", "standard", "--robot", "cogiro"], "--robot: only the robot campaign"),
    (["--kind", "robot"], "--robot: the robot campaign needs a robot"),
    (["--kind", "robot", "--robot", "nosuchrobot"], "--robot: 'nosuchrobot': neither a bundled"),
    (["--kind", "hard", "--slide-hand"], "--slide-hand: only the robot campaign"),
    (["--payload", "0.2"], "--payload: only the robot campaign"),
    (["--kind", "hard", "--load-error", "0"], "--load-error: only the robot campaign"),
    (["--duration", "5"], "--duration: only the robot campaign"),
    (["--kind", "robot", "--robot", "robocrane", "--payload", "-1"], "payload: must be a mass"),
])  # fmt: skip
def test_the_cli_refuses_robot_options_where_they_do_not_apply(argv, message, capsys):
    assert main(["campaign", "--runs", "1", *argv]) == 2
    assert message in capsys.readouterr().err


def test_on_dask_the_robot_travels_with_its_chunks(tmp_path, capsys):
    local, dask = tmp_path / "l.json", tmp_path / "d.json"
    common = ["campaign", "--kind", "robot", "--robot", "robocrane", "--law", "cbf", "--runs",
              "2", "--seed", "6", "--crossing", "0.35"]  # fmt: skip
    assert main([*common, "--workers", "1", "--out", str(local)]) == 0
    assert main([*common, "--engine", "dask", "--workers", "2", "--out", str(dask)]) == 0
    assert json.loads(local.read_text())["per_case"] == json.loads(dask.read_text())["per_case"]


def test_a_caspr_model_runs_and_its_cases_are_written_as_files_that_reload(tmp_path, capsys):
    from pathlib import Path

    from cablerobot.scenario_writer import scenario_toml

    folder = Path(__file__).with_name("data") / "caspr" / "IPAnema_1"
    out = tmp_path / "c.json"
    argv = ["campaign", "--kind", "robot", "--robot", str(folder), "--law", "cbf", "--runs", "1",
            "--workers", "1", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    s = json.loads(out.read_text())
    assert s["robot"] == str(folder.resolve()) and s["runs"] == 1
    # what --save-failures writes for a case names the model by that path, and reloads to it
    settings = crb.RobotCampaign(cr.load_robot(folder))
    case = crb.RobotCase(**{**s["cases"][0], "obstacles": tuple(
        (r, tuple(t), tuple(map(tuple, p)), tuple(v), role)
        for r, t, p, v, role in s["cases"][0]["obstacles"])})  # fmt: skip
    sc = crb.case_scenario(case, settings, "cbf")
    f = tmp_path / "case.toml"
    f.write_text(scenario_toml(sc, s["robot"]))
    again = cr.load_scenario(f)
    np.testing.assert_array_equal(again.robot.anchors, sc.robot.anchors)
    r = cr.simulate(again, warn=False)
    assert r.summary["final_position_error_norm"] == s["per_case"][0]["final_error"]


def _setpoint_turns(r):
    """Scalar products of the end-effector's set-point offsets (set point minus position,
    obstacle 1) at consecutive samples where its set point acts: negative at a flip."""
    active = r.avoidance["ee_active"][:, 0] > 0
    offset = r.avoidance["setpoints"][:, 0, :] - r.X[:, :3]
    return np.einsum("ij,ij->i", offset[1:], offset[:-1])[active[1:] & active[:-1]]


def test_with_its_hand_kept_a_platform_goes_round_a_resting_obstacle():
    # CoGiRo, seed 6's first case: the crossing obstacle lifts the platform 2 m and rests under
    # it, with the goal straight behind it, where the slide's tangent sits on a knife-edge
    cogiro = cr.load_robot("cogiro")
    case = crb.draw_cases(1, crb.RobotCampaign(cogiro, crossing=0.35), seed=6)[0]
    runs = {}
    for hand in (False, True):
        st = crb.RobotCampaign(cogiro, crossing=0.35, slide_hand=hand)
        runs[hand] = cr.simulate(crb.case_scenario(case, st, "cbf"), warn=False)
    # without it the set point flips (101 times) and the platform stays 1.88 m off its goal,
    # in a 44 Hz limit cycle
    assert _setpoint_turns(runs[False]).min() < 0.0
    assert runs[False].summary["final_position_error_norm"] > 1.0
    r = runs[True]
    turns = _setpoint_turns(r)
    assert len(turns) > 1000 and turns.min() > 0.0
    assert not r.summary["obstacles"]["collided"]
    assert r.summary["final_position_error_norm"] < 0.1
    # the guarded law refuses it: there it struck a cable in this case
    with pytest.raises(cr.ConfigError, match="slide_hand: the barrier filter's"):
        crb.base_scenario(crb.RobotCampaign(cogiro, slide_hand=True), "guarded")


def test_the_cli_keeps_the_slides_hand_on_asking(tmp_path, capsys):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    common = ["campaign", "--kind", "robot", "--robot", "cogiro", "--law", "cbf", "--runs", "1",
              "--seed", "6", "--crossing", "0.35", "--workers", "1"]  # fmt: skip
    assert main([*common, "--out", str(a)]) == 0
    assert main([*common, "--slide-hand", "--out", str(b)]) == 0
    sa, sb = json.loads(a.read_text()), json.loads(b.read_text())
    assert (sa["slide_hand"], sb["slide_hand"]) == (False, True) and sa["cases"] == sb["cases"]
    errors = [s["per_case"][0]["final_error"] for s in (sa, sb)]
    assert errors[1] < 0.1 < 1.0 < errors[0]  # the case above


def test_a_payload_many_times_the_platforms_mass_gets_a_note(tmp_path, capsys):
    # CASPR's SEGESTA weighs 0.125 kg: the default 1 kg payload is eight times that
    segesta = str(Path(__file__).parent / "data" / "caspr" / "SEGESTA")
    common = ["campaign", "--kind", "robot", "--robot", segesta, "--runs", "1", "--workers", "1",
              "--duration", "0.2"]  # fmt: skip
    assert main(common) == 0
    note = "the campaign's payload (1 kg for the model) is 8 times the platform's mass (0.125 kg)"
    assert note in capsys.readouterr().err
    assert main([*common, "--payload", "0.2"]) == 0  # 1.6 times: no note
    assert "payload" not in capsys.readouterr().err


def test_the_robot_campaign_on_a_caspr_robot_no_preset_is_built_from():
    # CASPR's CAROCA (8 cables, a 150 kg platform, an end-effector sphere of 0.27 m), read from
    # its files: the draws fit it and the barrier filter keeps every clearance
    caroca = cr.load_robot(Path(__file__).parent / "data" / "caspr" / "CAROCA")
    settings = crb.RobotCampaign(caroca)
    cases = crb.draw_cases(4, settings, seed=1)
    rows = crb.run_campaign(cases, settings, "cbf", n_workers=1)
    s = crb.summarize_campaign(rows)
    assert s["statuses"] == {"ok": 4}
    assert s["collisions"] == 0
    assert all(r["min_ee_clearance"] > 0 and r["min_cable_clearance"] > 0 for r in rows)
