"""No behaviour change: today's outputs against the fingerprints stored in ``tests/data/``.

See ``tests/fingerprint.py``: the stored files were written before a refactoring of the core's
data structures (named structures instead of positional tuples, the avoidance and reproduce
modules split by job); every number must come out the same, to 1e-12 of its scale.
"""

import json

import fingerprint as fp
import numpy as np
import pytest


@pytest.mark.parametrize("name", fp.SCENARIOS)
def test_scenario_logs_are_unchanged(name):
    with np.load(fp.DATA / f"logs-{name}.npz") as f:
        stored = dict(f)
    assert stored["t"].size > 50
    assert fp.arrays_close(stored, fp.scenario_logs(name)) == []


def test_campaign_is_unchanged(campaign_results):
    stored = json.loads((fp.DATA / "campaign.json").read_text())
    assert len(stored) == fp.CAMPAIGN_RUNS
    assert fp.close(stored, campaign_results) == []


def test_reproduce_json_is_unchanged(tmp_path):
    stored = json.loads((fp.DATA / "reproduce.json").read_text())
    assert {c["key"] for c in stored["cases"]} >= {"sec31", "sec32", "sec33", "sec41", "sec42"}
    assert fp.close(stored, fp.reproduce_numbers(tmp_path)) == []


def test_the_comparison_can_fail():
    a = {"x": np.linspace(0.0, 1.0, 5)}
    b = {"x": a["x"] + np.array([0, 0, 2e-12, 0, 0])}
    assert fp.arrays_close(a, a) == [] and len(fp.arrays_close(a, b)) == 1
    assert fp.close({"v": [1.0, "ok"]}, {"v": [1.0 + 1e-9, "ok"]}) != []
    assert fp.close({"v": [1.0, None]}, {"v": [1.0, None]}) == []
