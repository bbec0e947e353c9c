"""Commands without chatter: the chatter measure, the paper's cases and a campaign sample."""

import numpy as np
import pytest

import cablerobot as cr
from cablerobot.smoothness import command_chatter

#: at most this share of a command's total variation may be sample-rate content
CHATTER_LIMIT = 0.05


def test_alternation_scores_by_the_averages_gain_and_smooth_moves_zero():
    k = np.arange(2000)
    alt = 0.5 * (-1.0) ** k
    # a 5-sample average of ±a alternation is ±a/5: four fifths of its variation is removed
    assert command_chatter(alt, 1e-3)[0] == pytest.approx(0.8, abs=2e-3)
    step = np.where(k < 700, 1.0, 3.0)
    ramp = np.linspace(0.0, 5.0, k.size)
    slow = np.sin(2 * np.pi * 2.0 * k * 1e-3)  # a 2 Hz manoeuvre
    both = command_chatter(np.column_stack([step, ramp, slow, np.ones(k.size)]), 1e-3)
    np.testing.assert_allclose(both, 0.0, atol=1e-3)


def test_chatter_needs_the_window_in_samples():
    x = (-1.0) ** np.arange(100)
    assert command_chatter(x, 1e-3, window=1e-3)[0] == 0.0  # one sample: no averaging
    assert command_chatter(x, 1e-2)[0] == 0.0  # window shorter than a sample


@pytest.mark.parametrize(
    "name", ["sec32-cable", "sec32-ee-o1", "sec32-ee-o2", "sec33-moving", "sec33-fixed",
             "sec42-midpath"],
)  # fmt: skip
def test_the_papers_obstacle_cases_command_without_chatter(name):
    r = cr.simulate(cr.load_scenario(name), warn=False)
    dt = r.t[1] - r.t[0]
    assert command_chatter(r.tensions_cmd, dt).max() <= CHATTER_LIMIT
    assert command_chatter(r.torques, dt).max() <= CHATTER_LIMIT


def _campaign_sample_chatter(cases, **avoidance):
    """The worst chatter share of tensions and torques over ``cases`` of the standard campaign."""
    import dataclasses

    from cablerobot.campaign import base_scenario
    from cablerobot.obstacles import Obstacle

    base = base_scenario()
    base = base.with_changes(avoidance=dataclasses.replace(base.avoidance, **avoidance))
    worst = 0.0
    for case in cases:
        sc = base.with_changes(
            start=[*case.start, 0, 0, 0], goal=[*case.goal, 0, 0, 0],
            obstacles=(Obstacle.moving(case.center, case.velocity, case.radius),),
        )  # fmt: skip
        r = cr.simulate(sc, warn=False)
        worst = max(worst, command_chatter(r.tensions_cmd, sc.dt).max(),
                    command_chatter(r.torques, sc.dt).max())  # fmt: skip
    return worst


def test_a_campaign_sample_commands_without_chatter(campaign_cases):
    # 10 of the 200 cases, static and moving; the low-pass's time constant was chosen on
    # these and on cases 10, 30, …, 190 (seed 7's cases 5, 25, … score 0.03, unseen)
    assert _campaign_sample_chatter(campaign_cases[::20]) <= CHATTER_LIMIT


def test_without_the_command_low_pass_the_campaign_sample_chatters(campaign_cases):
    # what the low-pass removes: the wall switching in within a few samples and the give-way's
    # active set changing as cables reach the tension floor (4 of these 10 cases score
    # 0.059–0.118 without it)
    assert _campaign_sample_chatter(campaign_cases[::20], command_smoothing=0.0) > CHATTER_LIMIT
