"""The randomised avoidance campaign (README: success rate)."""

import pytest

from cablerobot.campaign import draw_cases, summarize_campaign


@pytest.fixture(scope="module")
def campaign(campaign_cases, campaign_results):
    return campaign_cases, summarize_campaign(campaign_results)


def test_draws_are_reproducible_and_mixed(campaign):
    cases, _ = campaign
    again = draw_cases(10)
    assert [c.center for c in again] == [c.center for c in cases[:10]]
    assert sum(c.moving for c in cases) == 100
    assert sum(c.offset == 0.0 for c in cases) >= 40  # collinear: the V1 × V2 degenerate case


def test_guarded_law_success_rate(campaign):
    _, s = campaign
    # The target: 95 %. Measured 198 / 200 with seed 20261213 (README; seeds 7, 11 and
    # 42: 198, 197 and 200), so a regression of more than eight runs fails here.
    assert s["runs"] == 200
    assert s["success_rate"] >= 0.95
    assert s["static_successes"] >= 98
    # at most one run fails to complete: case 31 climbs to the anchors' plane, where the cables
    # lie flat, and with the command low-pass runs on to the pitch singularity (README)
    assert s["statuses"].get("ok", 0) >= 199
    assert s["collisions"] <= 3
    assert s["slack_runs"] <= 2  # measured 0: near an obstacle no command asks a cable to push
