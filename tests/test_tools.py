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
