"""Section 3.1: the simple spatial case (Table I, Eq. (18)–(19))."""

import numpy as np

from .. import plots
from .verdicts import Case, compare, rounded, sim


def case_sec31(out):
    c = Case(
        "sec31",
        "Section 3.1 — simple spatial case (Table I, Eq. (18)–(19))",
        "ICaSbot, X0 → Xf of Eq. (18) in 10 s; plant 1.09 + 2 kg, controller model 1 + 2 kg; "
        "Table I weights with Q_z = 50 and Q_z = 5 ('one tenth'); tension-driven plant "
        "(Eq. (7)), RK4 at 1 ms.",
    )
    runs = []
    for name, label in (("sec31-qz50", "Q_z = 50"), ("sec31-qz5", "Q_z = 5")):
        sc, r = sim(name)
        runs.append((label, r))
        s = r.summary
        c.rows.append(
            compare(
                f"final point x, y, z ({label})",
                sc.paper["final_pose"][:3],
                rounded(s["final_pose"][:3]),
                "m",
                tol=1e-3,
                note=sc.paper.get("source", ""),
            )
        )
        c.rows.append(
            compare(
                f"final error norm ({label})",
                sc.paper["final_error_norm"],
                round(s["final_position_error_norm"], 4),
                "m",
                tol=0.003,
                note="the paper's own Eq. (19) point gives 0.0132" if label == "Q_z = 50" else "",
            )
        )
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
                note="peak share of the speed-dependent envelope "
                + ("beyond no-load speed" if share is None else f"{100 * share:.0f} %"),
            )
        )
    plots.plot_pose(
        runs,
        out / "fig4_left_pose.png",
        goal=sc.goal,
        title="Pose against time (paper Fig. 4 left)",
    )
    plots.plot_torques(runs, out / "fig4_right_motor_torques.png", robot=sc.robot)
    plots.plot_speed_accel(runs, out / "fig5_velocity_acceleration.png")
    c.figures += [
        ("Fig. 4 (left): pose against time", "fig4_left_pose.png"),
        ("Fig. 4 (right): motor torques", "fig4_right_motor_torques.png"),
        ("Fig. 5: velocity and acceleration norms", "fig5_velocity_acceleration.png"),
    ]
    return c
