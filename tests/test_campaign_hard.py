"""The hard campaign's cases, and failures saved as scenario files that reproduce them."""

import json

import numpy as np
import pytest

import cablerobot as cr
from cablerobot import campaign_hard as ch
from cablerobot.cli import main
from cablerobot.core.scene import clearances
from cablerobot.obstacles import pack_obstacles


@pytest.fixture(scope="module")
def hard_cases():
    return ch.draw_cases(6, seed=5)


def test_hard_cases_follow_their_rules(hard_cases):
    robot = cr.load_robot("icasbot")
    for case in hard_cases:
        roles = [o[4] for o in case.obstacles]
        assert roles[:2] == ["path", "cable"] and len(roles) in (2, 3)
        for radius, times, points, velocity, _ in case.obstacles:
            assert ch.RADII[0] <= radius <= ch.RADII[1]
            legs = np.diff(np.array(points), axis=0)
            speeds = np.linalg.norm(legs, axis=1) / np.diff(times) if len(times) > 1 else []
            assert np.all(np.asarray(speeds) <= ch.MAX_SPEED + 1e-12)
            assert np.linalg.norm(velocity) <= ch.MAX_SPEED + 1e-12
        packed = pack_obstacles(ch.obstacles_of(case))
        for X, t in (([*case.start, 0, 0, 0], 0.0), ([*case.goal, 0, 0, 0], 12.0)):
            ee, cab = clearances(np.array(X, float), t, robot.anchors, robot.attachments,
                                 packed, robot.ee_radius)  # fmt: skip
            assert min(ee.min(), cab.min()) >= ch.END_CLEARANCE
    assert any(len(c.obstacles) == 3 for c in hard_cases)


def test_a_hard_case_is_judged_against_its_obstacle_free_twin(hard_cases):
    row = ch.run_case((hard_cases[0], "guarded"))
    sc = ch.case_scenario(hard_cases[0])
    free = cr.simulate(sc.with_changes(obstacles=()), warn=False)
    assert row["free_final_error"] == free.summary["final_position_error_norm"]
    assert sc.payload == pytest.approx(sc.assumed_payload + 0.1)
    ok = not row["collided"] and row["final_error"] <= row["free_final_error"] + 0.01
    assert row["success"] == (ok and row["status"] == "ok")


@pytest.mark.parametrize("kind", ["standard", "hard"])
def test_saved_failures_reload_and_reproduce_their_outcome(kind, tmp_path, capsys):
    out, folder = tmp_path / "c.json", tmp_path / "fail"
    # the paper's law fails most cases: failures to save
    argv = ["campaign", "--kind", kind, "--law", "paper", "--runs", "3", "--seed", "2",
            "--workers", "2", "--save-failures", str(folder), "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    rows = {r["index"]: r for r in json.loads(out.read_text())["per_case"]}
    files = sorted(folder.glob("*.toml"))
    assert len(files) == sum(not r["success"] for r in rows.values()) > 0
    for f in files:
        index = int(f.stem.split("case")[-1])
        r = cr.simulate(cr.load_scenario(f), warn=False)
        assert r.summary["obstacles"]["collided"] == rows[index]["collided"]
        assert r.summary["final_position_error_norm"] == rows[index]["final_error"]


def test_the_anchor_clearance_is_the_least_over_each_obstacles_motion(hard_cases):
    from cablerobot.core.scene import obstacle_center
    from cablerobot.obstacles import Obstacle

    robot = cr.load_robot("icasbot")
    A = robot.anchors
    # one passing 1 cm (beyond its radius) from anchor 0 at t = 2 s, the rest of the run away
    a0 = A[0]
    by = Obstacle.moving(a0 + np.array([-0.4, 0.0, 0.01 + 0.02]), [0.2, 0.0, 0.0], 0.02)
    assert ch.anchor_clearance((by,), A, 12.0) == pytest.approx(0.01, abs=1e-12)
    assert ch.anchor_clearance((by,), A, 1.0) == pytest.approx(np.hypot(0.2, 0.03) - 0.02)
    # oracle: the obstacles' centres sampled every millisecond (core.scene), for drawn cases
    for case in hard_cases:
        obs = ch.obstacles_of(case)
        packed = pack_obstacles(obs)
        sampled = np.inf
        for t in np.arange(0.0, 12.0 + 1e-9, 1e-3):
            for j in range(len(obs)):
                c, _ = obstacle_center(packed, j, t)
                sampled = min(sampled, np.linalg.norm(A - c, axis=1).min() - packed.radius[j])
        got = ch.anchor_clearance(obs, A, 12.0)
        # 1 ms at ≤ 0.35 m/s: the sampled least lies at most 0.2 mm above the exact
        assert got - 1e-12 <= sampled <= got + 2e-4
    row = ch.run_case((hard_cases[0], "guarded"))
    assert row["anchor_clearance"] == ch.anchor_clearance(ch.obstacles_of(hard_cases[0]), A, 12.0)


def test_a_collision_where_an_obstacle_covers_an_anchor_is_named(hard_cases, monkeypatch, capsys):
    from cablerobot import campaign

    robot = cr.load_robot("icasbot")
    a0 = robot.anchors[0]
    out = np.array([a0[0], a0[1], 0.0]) / np.hypot(a0[0], a0[1])  # away from the frame's axis
    # a third obstacle flying in the anchors' plane, from outside the frame, through anchor 0
    # (at t = 1.5 s), where every cable from that anchor starts, whatever the pose
    through = (0.02, (0.0,), (tuple(a0 + 0.3 * out),), tuple(-0.2 * out), "wander")
    case = ch.HardCase(0, hard_cases[0].start, hard_cases[0].goal,
                       (*hard_cases[0].obstacles[:2], through))  # fmt: skip
    row = ch.run_case((case, "cbf"))
    assert row["collided"] and row["anchor_clearance"] == pytest.approx(-0.02, abs=1e-12)
    s = ch.summarize_campaign([row, {**row, "index": 1, "anchor_clearance": 0.001}])
    assert s["collisions"] == 2 and s["anchor_collisions"] == 1
    assert s["failures"][0]["anchor_clearance"] == row["anchor_clearance"]
    monkeypatch.setattr(ch, "draw_cases", lambda n, seed: [case])
    assert (
        main(["campaign", "--kind", "hard", "--law", "cbf", "--runs", "1", "--workers", "1"]) == 0
    )
    text = capsys.readouterr().out
    assert "1 collisions (1 where an obstacle reaches over a cable anchor)" in text
    assert "reaches over a cable anchor by 20.0 mm: no pose avoids it" in text
    # the standard campaign's summary has no such count (its line, no such note)
    assert "anchor_collisions" not in campaign.summarize_campaign([row])


@pytest.mark.parametrize("kind", ["standard", "hard"])
def test_a_robot_the_tasks_do_not_fit_is_refused_not_drawn_forever(kind, monkeypatch):
    # the campaigns draw ICaSbot's tasks: on CoGiRo (a 0.98 m end-effector sphere) every
    # obstacle on or next to a path of a few tens of centimetres overlaps the platform at an end
    from cablerobot import campaign as cs

    module = cs if kind == "standard" else ch
    monkeypatch.setattr(module, "MAX_MISSES", 20)  # the hard one's own limit takes a minute
    cogiro = cr.load_robot("cogiro")
    home = np.asarray(cogiro.home_pose, float)
    base = module.base_scenario().with_changes(robot=cogiro, start=home, goal=home,
                                               tension_distribution="auto")  # fmt: skip
    with pytest.raises(cr.ConfigError, match=r"base: no valid case in 20 draws .* 'cogiro'"):
        module.draw_cases(3, seed=1, base=base)
