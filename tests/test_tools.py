"""The project's own tools keep pointing at the code they check, and run."""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _tool(name):
    """The module of ``tools/<name>.py`` (the tools are scripts, not a package)."""
    spec = importlib.util.spec_from_file_location(name, ROOT / "tools" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_mutant_targets_one_line_of_the_present_source():
    # a mutant whose text the code no longer contains would stop the mutation check at that
    # mutant (and the README's table would describe code that is gone)
    mc = _tool("mutation_check")
    stale = []
    for m in mc.MUTANTS:
        text = (ROOT / "src/cablerobot" / m.module).read_text()
        if text.count(m.old) != 1:
            stale.append(f"{m.module}: {m.what} ({text.count(m.old)} matches)")
    assert not stale, stale
    assert len(mc.MUTANTS) >= 30


def test_the_other_robots_probe_draws_tasks_that_fit_and_judges_them():
    import numpy as np

    import cablerobot as cr
    from cablerobot.core.scene import clearances

    probe = _tool("other_robots_probe")
    robot = cr.load_robot("robocrane")
    base = probe.base_scenario(robot, "cbf", 2.0, 1.0)
    rng = np.random.default_rng(0)
    drawn = [sc for sc in (probe.draw_case(rng, base) for _ in range(20)) if sc is not None]
    assert drawn
    for sc in drawn:
        assert abs(np.linalg.norm(sc.goal[:3] - sc.start[:3]) - probe.MOVE) < 1e-12
        for X in (sc.start, sc.goal):
            ee, cab = clearances(X, 0.0, robot.anchors, robot.attachments,
                                 sc.packed_obstacles(), robot.ee_radius)  # fmt: skip
            assert min(ee.min(), cab.min()) >= probe.END_CLEARANCE
    # --crossing: the sphere runs through the path's midpoint and rests at the mirror of its
    # static place, as far outside the end-effector sphere's sweep on the other side
    from cablerobot.core.scene import segment_distance

    crossing = [sc for sc in (probe.draw_case(rng, base, 0.35) for _ in range(20)) if sc]
    assert crossing
    for sc in crossing:
        ob = sc.obstacles[0]
        mid = 0.5 * (sc.start[:3] + sc.goal[:3])
        assert segment_distance(ob.points[0], ob.points[-1], mid) < 1e-9
        off = np.linalg.norm(ob.points[-1] - mid) - robot.ee_radius - ob.radius
        assert -1e-12 <= off <= 0.05 + 1e-12
        np.testing.assert_array_equal(ob.center(ob.times[-1] + 5.0), ob.points[-1])
    # --alpha-distance reaches the packed settings: α(d) from the end-effector's sphere
    sphere = probe.base_scenario(robot, "cbf", 2.0, 1.0, "sphere")
    assert sphere.packed_avoidance().alpha_offset == robot.ee_radius
    assert base.packed_avoidance().alpha_offset == 0.0
    out = probe.run_probe(robot, 2, seed=0, duration=2.0)
    assert out["cases"] == 2
    assert out["successes"] + len(out["failures"]) == 2


def test_the_failure_timeline_ends_at_the_first_collision_and_names_its_part():
    import numpy as np
    import pytest

    import cablerobot as cr
    from cablerobot import campaign_hard as ch
    from cablerobot.obstacles import Obstacle

    tool = _tool("failure_timeline")
    ob = Obstacle.moving([0.0, 0.0, 0.36], [0.0, 0.0, 0.0], 0.02)  # on the straight way
    sc = ch.base_scenario("cbf", 3.0).with_changes(
        start=[0.15, 0, 0.45, 0, 0, 0], goal=[-0.15, 0, 0.3, 0, 0, 0], obstacles=(ob,)
    )
    blind = sc.with_changes(avoidance=None)
    r = cr.simulate(blind, warn=False)
    hit = r.summary["obstacles"]
    assert hit["collided"]
    rows = tool.timeline(r, blind, every=0.1)
    last = rows[-1]
    assert last["t"] == pytest.approx(hit["first_collision_time"])
    assert last["clearance"] <= 0.0
    named = f"{last['part']} with obstacle {last['obstacle']}"
    assert named.lower() == hit["first_collision"].lower()
    assert np.allclose(np.diff([row["t"] for row in rows[:-1]]), 0.1)
    # the least clearance is the least of every logged clearance at that sample
    k = len(r.t) // 3
    least = min(r.avoidance["ee_clearance"][k].min(), r.avoidance["cable_clearance"][k].min())
    assert tool.least_clearance(r, k)[0] == least
    assert tool.outcome(r, None) == (False, f"collision: {hit['first_collision']} at "
                                            f"{hit['first_collision_time']:.3f} s")  # fmt: skip
    # with the barrier filter the run keeps clear: the timeline goes on to the run's end, and
    # the verdict is the campaigns' rule against the obstacle-free twin
    guarded = cr.simulate(sc, warn=False)
    assert not guarded.summary["obstacles"]["collided"]
    assert tool.timeline(guarded, sc, every=0.5)[-1]["t"] == pytest.approx(3.0)
    free = cr.simulate(sc.with_changes(obstacles=()), warn=False)
    ok = (guarded.summary["final_position_error_norm"]
          <= free.summary["final_position_error_norm"] + 0.01)  # fmt: skip
    assert tool.outcome(guarded, free)[0] == ok
    changes = tool.target_changes(guarded, sc.goal)
    assert changes[0][0] == 0.0
    with pytest.raises(ValueError, match="no obstacle"):
        tool.timeline(free, sc.with_changes(obstacles=()))
