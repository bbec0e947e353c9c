"""Section 3.1: the simple spatial case (Table I, Eq. (18)–(19))."""

import numpy as np

from .. import plots
from .verdicts import EXPLAINED, Case, compare, sim


def case_sec31(out):
    c = Case(
        "sec31",
        "Section 3.1 — simple spatial case (Table I, Eq. (18)–(19))",
        "ICaSbot, X0 → Xf of Eq. (18) in 10 s; plant 1.09 + 2 kg, controller model 1 + 2 kg; "
        "Table I weights with Q_z = 50 and Q_z = 5 ('one tenth'); tension-driven plant "
        "(Eq. (7)), RK4 at 1 ms.",
    )
    runs = []
    paper_points = []
    for name, label in (("sec31-qz50", "Q_z = 50"), ("sec31-qz5", "Q_z = 5")):
        sc, r = sim(name)
        runs.append((label, r))
        s = r.summary
        final, paper_final = s["final_pose"], sc.paper["final_pose"]
        paper_points.append((label, paper_final))
        c.rows.append(
            compare(
                f"final z ({label})",
                paper_final[2],
                round(final[2], 4),
                "m",
                tol=1e-3,
                tolerance="±1 mm: the printed point's last digit is 0.1 mm, and the sag "
                "depends on the load reading to about 1 mm",
                note=sc.paper.get("source", ""),
                headline=True,
            )
        )
        c.rows.append(
            compare(
                f"final x ({label})",
                paper_final[0],
                round(final[0], 5),
                "m",
                tol=2e-4,
                tolerance="±0.2 mm (two printed digits)",
                note="nothing in this model offsets x at rest (the payload hangs on the z axis "
                "and x decays without sag); the paper's offset has no stated cause",
                headline=True,
            )
        )
        own = float(np.linalg.norm(np.subtract(paper_final[:3], sc.goal[:3])))
        err = s["final_position_error_norm"]
        row = compare(
            f"final error norm ({label})",
            sc.paper["final_error_norm"],
            round(err, 4),
            "m",
            tol=0.003,
            tolerance="±3 mm (the text's 'about')",
            headline=True,
        )
        if abs(sc.paper["final_error_norm"] - own) > 0.001:
            # the text's number and the paper's own final point disagree
            row.verdict = EXPLAINED
            row.note = (f"the text's {sc.paper['final_error_norm']} contradicts the paper's own "
                        f"Eq. (19) point, whose error norm is {own:.4f} m; cablerobot gives "
                        f"{err:.4f} m")  # fmt: skip
        c.rows.append(row)
        c.rows.append(
            compare(
                f"velocity at start / end ({label})",
                [0.0, 0.0],
                [round(float(np.linalg.norm(r.Xd[0, :3])), 5), round(s["final_speed"], 5)],
                "m/s",
                tol=1e-3,
            )
        )
        a0 = float(np.linalg.norm(r.Xdd[0, :3]))
        c.rows.append(
            compare(
                f"acceleration at start / end ({label})",
                [0.0, 0.0],
                [round(a0, 3), round(float(np.linalg.norm(r.Xdd[-1, :3])), 5)],
                "m/s²",
                tol=1e-3,
                note="a state-feedback regulator started at rest away from its set "
                "point starts with −K_p e(0); the paper's 'starts from zero' cannot "
                "hold for Eq. (5)",
            )
        )
        share = s["peak_torque_share"]
        c.rows.append(
            compare(
                f"peak motor torque ({label})",
                None,
                round(s["peak_torque"], 3),
                "N·m",
                note="peak share of the Table IV motors' speed-dependent envelope "
                + ("beyond no-load speed" if share is None else f"{100 * share:.0f} %")
                + (
                    ": those motors could not realise this run (the paper prints no torque "
                    "number to compare; Section 4 treats the envelope as a constraint)"
                    if share is None or share > 1
                    else ""
                ),
                headline=True,
            )
        )
    plots.plot_pose(
        runs,
        out / "fig4_left_pose.png",
        goal=sc.goal,
        title="Pose against time (paper Fig. 4 left; stars: the paper's Eq. (19) final points)",
        marks=[(j, 10.0, m[j], f"paper, {lab}") for lab, m in paper_points for j in (0, 2)],
    )
    plots.plot_torques(runs, out / "fig4_right_motor_torques.png", robot=sc.robot)
    plots.plot_speed_accel(runs, out / "fig5_velocity_acceleration.png")
    c.figures += [
        ("Fig. 4 (left): pose against time", "fig4_left_pose.png"),
        ("Fig. 4 (right): motor torques", "fig4_right_motor_torques.png"),
        ("Fig. 5: velocity and acceleration norms", "fig5_velocity_acceleration.png"),
    ]
    return c
