"""Section 3.3: a moving obstacle (Table III, Eq. (22)) and its fixed counterpart."""

from .. import plots
from .animation import animate
from .sec32 import avoidance_rows
from .verdicts import Case, compare


def case_sec33(out):
    c = Case(
        "sec33",
        "Section 3.3 — moving obstacle (Table III, Eq. (22))",
        "Moving obstacle X_o(t) = [−0.032, −0.11, 0.22]·t/0.5 across the Eq. (18) path; "
        "Table III gains; fixed-obstacle comparison at the moving one's t = 0.5 s position.",
    )
    scm, onm, offm = avoidance_rows(c, "sec33-moving", "moving", None)
    _, onf, offf = avoidance_rows(c, "sec33-fixed", "fixed", None)
    more = (onm.summary["peak_torque"] / offm.summary["peak_torque"]) > (
        onf.summary["peak_torque"] / offf.summary["peak_torque"]
    )
    c.rows.append(
        compare(
            "torque increase larger for the moving obstacle",
            True,
            bool(more),
            ok=bool(more),
            tolerance="same sign as the paper",
        )
    )
    plots.plot_paths_3d(
        [("moving, on", onm), ("moving, off", offm)],
        out / "fig8_paths_moving.png",
        scm,
        instants=(0.0, 0.4, 0.8),
    )
    plots.plot_clearance([("moving", onm), ("fixed", onf)], out / "fig9_left_clearance.png")
    plots.plot_torques(
        [("moving", onm), ("fixed", onf)],
        out / "fig9_right_torques.png",
        robot=scm.robot,
        t_max=3.0,
    )
    c.figures += [
        ("Fig. 8: paths with the moving obstacle", "fig8_paths_moving.png"),
        ("Fig. 9 (left): clearance, moving and fixed", "fig9_left_clearance.png"),
        ("Fig. 9 (right): torques, moving and fixed", "fig9_right_torques.png"),
    ]
    c.animation = animate(scm, onm, out / "sec33_moving.gif")
    return c
