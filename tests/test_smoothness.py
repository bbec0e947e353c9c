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


@pytest.mark.xfail(
    strict=True,
    reason="known: where the guarded law gives way to the tension floor, the wall's fast onset "
    "and each cable reaching the floor leave sample-rate corners: 4 of these 10 cases score "
    "0.059 to 0.118",
)
def test_a_campaign_sample_commands_without_chatter(campaign_cases):
    from cablerobot.campaign import base_scenario
    from cablerobot.obstacles import Obstacle

    worst = 0.0
    for case in campaign_cases[::20]:  # 10 of the 200 cases, static and moving
        sc = base_scenario().with_changes(
            start=[*case.start, 0, 0, 0], goal=[*case.goal, 0, 0, 0],
            obstacles=(Obstacle.moving(case.center, case.velocity, case.radius),),
        )  # fmt: skip
        r = cr.simulate(sc, warn=False)
        worst = max(worst, command_chatter(r.tensions_cmd, sc.dt).max(),
                    command_chatter(r.torques, sc.dt).max())  # fmt: skip
    assert worst <= CHATTER_LIMIT
