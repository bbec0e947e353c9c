"""Section 3.2: adaptive obstacle avoidance (Table II, Eq. (20)–(21))."""

import numpy as np

from .. import plots
from ..errors import PoseError
from ..obstacles import Obstacle
from .animation import animate
from .avoidance_cases import avoidance_rows, margin_sweep, run_case
from .replay import replay_html
from .verdicts import EXPLAINED, Case, Row, sim


def _o2_sqrt2_row():
    """The printed O2 (with √2) cannot be run: where it lies against the start sphere."""
    sc, _ = sim("sec32-ee-o2", avoidance=False)
    c = np.array([0.009, 0.047, 0.339]) * np.sqrt(2)
    gap = np.linalg.norm(c - sc.start[:3]) - sc.robot.ee_radius - 0.025
    try:
        sc.with_changes(obstacles=(Obstacle.static(c, 0.025),))
        note = "runs"
    except PoseError as exc:
        note = f"refused: {exc}"
    return Row(
        "O2 as printed, [0.009, 0.047, 0.339]·√2: start clearance",
        "a bypass (Fig. 6 b)",
        round(float(gap), 4),
        "m",
        "",
        EXPLAINED,
        f"{note}; the printed point lies inside the end-effector sphere at t = 0, so the case "
        "is run without the √2 (4 mm from the start) and reported as a qualitative one",
        headline=True,
    )


def case_sec32(out):
    c = Case(
        "sec32",
        "Section 3.2 — adaptive obstacle avoidance (Table II, Eq. (20)–(21))",
        "Table II: Q_o = 10, R_o = 1, α = 50·d, RR = 0.2 m, r_o = 0.025 m; load as Section 3.1. "
        "Each case under three laws: the paper's Eq. (8)–(17) as printed, the same with α(d) "
        "capped at RR, and the guarded law (its changes under Deviations). Torque increase: "
        "peak |τ| while the avoidance acted, with against without avoidance.",
    )
    o1 = avoidance_rows(c, run_case("sec32-ee-o1"), "O1", 0.10, goal_reachable=False)
    c.rows.append(_o2_sqrt2_row())
    avoidance_rows(c, run_case("sec32-ee-o2"), "O2 without √2", 0.10)
    cab = avoidance_rows(c, run_case("sec32-cable"), "cable", None)
    sweeps = {
        label: margin_sweep(name)
        for label, name in (
            ("O1", "sec32-ee-o1"),
            ("cable", "sec32-cable"),
            ("fixed (3.3)", "sec33-fixed"),
        )
    }
    plots.plot_clearance_vs_margin(sweeps, out / "clearance_vs_margin.png")
    sc1, sc3 = o1.scenario, cab.scenario
    g1, g3 = o1.on["guarded"], cab.on["guarded"]
    plots.plot_paths_3d(
        [("guarded law", g1), ("paper's law", o1.on["paper"]), ("avoidance off", o1.off)],
        out / "fig6a_paths_o1.png", sc1, title="Fig. 6 (a): O1, paths",
    )  # fmt: skip
    plots.plot_paths_3d(
        [("guarded law", g3), ("paper's law", cab.on["paper"]), ("avoidance off", cab.off)],
        out / "fig6c_paths_cable.png", sc3, title="Fig. 6 (c–d): cable obstacle, paths",
    )  # fmt: skip
    plots.plot_torques(
        [("O1, guarded law", g1), ("O1, avoidance off", o1.off)],
        out / "fig7_left_torques_o1.png", robot=sc1.robot, t_max=3.0,
        title="Fig. 7 (left): motor torques, O1",
    )  # fmt: skip
    plots.plot_torques(
        [("cable, guarded law", g3), ("cable, avoidance off", cab.off)],
        out / "fig7_right_torques_cable.png", robot=sc3.robot, t_max=3.0,
        title="Fig. 7 (right): motor torques, cable case",
    )  # fmt: skip
    plots.plot_clearance(
        [("O1 guarded", g1), ("O1 paper", o1.on["paper"]), ("O1 off", o1.off),
         ("cable guarded", g3), ("cable paper", cab.on["paper"]), ("cable off", cab.off)],
        out / "clearance_sec32.png", title="Clearance to the obstacles, Section 3.2",
    )  # fmt: skip
    c.figures += [
        ("Fig. 6 (a): O1, paths under each law and without avoidance", "fig6a_paths_o1.png"),
        ("Fig. 6 (c–d): cable obstacle", "fig6c_paths_cable.png"),
        ("Fig. 7 (left): torques, O1", "fig7_left_torques_o1.png"),
        ("Fig. 7 (right): torques, cable case", "fig7_right_torques_cable.png"),
        ("Clearance against time (the minimum marked)", "clearance_sec32.png"),
        ("Guarded law: minimum clearance against its margin", "clearance_vs_margin.png"),
    ]
    c.animation = animate(sc1, g1, out / "sec32_o1.gif")
    c.replays.append(replay_html(sc1, g1, "replay-sec32-o1", title="O1, guarded law"))
    return c
