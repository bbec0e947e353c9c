"""Section 3.3: a moving obstacle (Table III, Eq. (22)) and its fixed counterpart."""

from .. import plots
from .animation import animate
from .avoidance_cases import avoidance_rows, bypass_window, run_case, windowed_peak
from .replay import replay_html
from .verdicts import Case, compare


def case_sec33(out):
    c = Case(
        "sec33",
        "Section 3.3 — moving obstacle (Table III, Eq. (22))",
        "Moving obstacle X_o(t) = [−0.032, −0.11, 0.22]·t/0.5 across the Eq. (18) path; "
        "Table III gains; the fixed obstacle (not printed) 0.10 m off the unobstructed path, "
        "0.10 m along it, so that the goal lies outside its safety sphere. Three laws as in "
        "3.2; the moving/fixed comparison uses the guarded law's torque increase.",
    )
    mov = avoidance_rows(c, run_case("sec33-moving"), "moving", None)
    fix = avoidance_rows(c, run_case("sec33-fixed"), "fixed", None)
    scm, onm, offm = mov.scenario, mov.on["guarded"], mov.off
    onf = fix.on["guarded"]
    inc_m = windowed_peak(onm, bypass_window(onm)) / windowed_peak(offm, bypass_window(onm))
    inc_f = windowed_peak(onf, bypass_window(onf)) / windowed_peak(fix.off, bypass_window(onf))
    more = inc_m > inc_f
    c.rows.append(
        compare(
            "torque increase larger for the moving obstacle",
            True,
            bool(more),
            ok=bool(more),
            tolerance="same sign as the paper",
            headline=True,
            note=f"guarded law, peak |τ| while the avoidance acted: moving {inc_m - 1:+.1%}, "
            f"fixed {inc_f - 1:+.1%}",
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
    c.replays.append(
        replay_html(scm, onm, "replay-sec33-moving", title="moving obstacle, guarded law")
    )
    return c
