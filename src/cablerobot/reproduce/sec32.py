"""Section 3.2: adaptive obstacle avoidance (Table II, Eq. (20)–(21))."""

from .. import plots
from .animation import animate
from .verdicts import Case, compare, sim


def avoidance_rows(c, name, label, paper_torque=None, goal_reachable=True, torque_note=""):
    """Append the clearance, torque and error rows of one avoidance case to ``c``."""
    sc, on = sim(name)
    _, off = sim(name, avoidance=False)
    o_on, o_off = on.summary["obstacles"], off.summary["obstacles"]
    paper = sc.paper
    c.rows.append(
        compare(
            f"min clearance without avoidance ({label})",
            paper.get("min_clearance_without"),
            round(o_off["min_clearance"], 4),
            "m",
            ok=(o_off["min_clearance"] <= 0) if "min_clearance_without" in paper else None,
            tolerance="collides (≤ 0)",
            note="signed: negative is penetration (the paper clamps at 0)",
        )
    )
    c.rows.append(
        compare(
            f"min clearance with avoidance ({label})",
            paper.get("min_clearance_with"),
            round(o_on["min_clearance"], 4),
            "m",
            ok=o_on["min_clearance"] >= 0.025 if "min_clearance_with" in paper else None,
            tolerance="≥ 0.025 m (paper: about 3 cm)",
            note=f"end-effector {o_on['min_ee_clearance']:+.4f} m, cables "
            f"{o_on['min_cable_clearance']:+.4f} m",
        )
    )
    inc = on.summary["peak_torque"] / off.summary["peak_torque"] - 1
    c.rows.append(
        compare(
            f"peak |τ| increase with avoidance ({label})",
            paper_torque,
            round(inc, 3),
            "",
            tol=0.1 if paper_torque is not None else None,
            note=f"{off.summary['peak_torque']:.3f} → {on.summary['peak_torque']:.3f} "
            "N·m over the whole run" + torque_note,
        )
    )
    err, err0 = on.summary["final_position_error_norm"], off.summary["final_position_error_norm"]
    c.rows.append(
        compare(
            f"final error added by avoidance ({label})",
            0.0 if goal_reachable else None,
            round(err - err0, 4),
            "m",
            tol=0.005 if goal_reachable else None,
            note=f"{err:.4f} m with, {err0:.4f} m without (the payload sag)"
            if goal_reachable
            else "the goal lies inside the obstacle's reach: not reachable",
        )
    )
    return sc, on, off


def case_sec32(out):
    c = Case(
        "sec32",
        "Section 3.2 — adaptive obstacle avoidance (Table II, Eq. (20)–(21))",
        "Guarded avoidance law (the paper's Eq. (8)–(17) with the changes listed under "
        "Deviations); Table II: Q_o = 10, R_o = 1, α = 50·d (capped at RR), RR = 0.2 m, "
        "r_o = 0.025 m; load as Section 3.1.",
    )
    sc1, on1, off1 = avoidance_rows(c, "sec32-ee-o1", "O1", 0.10, goal_reachable=False)
    o2_note = "; O2's start clearance is only 4 mm without the printed √2"
    avoidance_rows(c, "sec32-ee-o2", "O2 (no √2)", 0.10, torque_note=o2_note)
    sc3, on3, off3 = avoidance_rows(c, "sec32-cable", "cable", None)
    plots.plot_paths_3d(
        [("avoidance on", on1), ("avoidance off", off1)], out / "fig6a_paths_o1.png", sc1
    )
    plots.plot_paths_3d(
        [("avoidance on", on3), ("avoidance off", off3)], out / "fig6c_paths_cable.png", sc3
    )
    plots.plot_torques(
        [("O1, avoidance on", on1), ("O1, avoidance off", off1)],
        out / "fig7_left_torques_o1.png",
        robot=sc1.robot,
        t_max=3.0,
    )
    plots.plot_torques(
        [("cable, avoidance on", on3), ("cable, avoidance off", off3)],
        out / "fig7_right_torques_cable.png",
        robot=sc3.robot,
        t_max=3.0,
    )
    plots.plot_clearance(
        [("O1 on", on1), ("O1 off", off1), ("cable on", on3), ("cable off", off3)],
        out / "clearance_sec32.png",
    )
    c.figures += [
        ("Fig. 6 (a): O1, paths with and without avoidance", "fig6a_paths_o1.png"),
        ("Fig. 6 (c–d): cable obstacle", "fig6c_paths_cable.png"),
        ("Fig. 7 (left): torques, O1", "fig7_left_torques_o1.png"),
        ("Fig. 7 (right): torques, cable case", "fig7_right_torques_cable.png"),
        ("Clearance against time", "clearance_sec32.png"),
    ]
    c.animation = animate(sc1, on1, out / "sec32_o1.gif")
    return c
