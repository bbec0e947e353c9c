"""Section 4: the Dynamic Load Carrying Capacity, simple case (4.1) and with an obstacle (4.2)."""

from .. import plots
from ..dlcc import dlcc, optimize_gains, static_bound_near_goal, static_goal_bound
from ..scenario_file import load_scenario
from ..simulation import simulate
from .animation import animate
from .verdicts import NOT_COMPARABLE, Case, compare

_DLCC_RUNS = {}


def _dlcc_of(name, **reading):
    """DLCC of a bundled scenario to 0.01 kg under a reading (:func:`cablerobot.dlcc.dlcc`'s
    ``torque`` and ``model_knows``), computed once per ``reproduce`` process."""
    key = (name, tuple(sorted(reading.items())))
    if key not in _DLCC_RUNS:
        _DLCC_RUNS[key] = dlcc(load_scenario(name), resolution=0.01, **reading)
    return _DLCC_RUNS[key]


#: the readings of Section 4 the report compares (label, dlcc keyword arguments)
READINGS = (
    ("known load, whole Eq. (2) torque", {}),
    ("model without the payload", {"model_knows": False}),
    ("motor line on r·T only", {"torque": "rT"}),
)


def _readings_rows(c, cases):
    """DLCC of each case under each reading, and the reading nearest each paper value."""
    for name, label, paper in cases:
        values = []
        for reading, kw in READINGS:
            res = _dlcc_of(name, **kw)
            b = res.binding
            values.append((abs(res.dlcc - paper), reading, res.dlcc))
            c.rows.append(
                compare(
                    f"DLCC reading: {label}, {reading}",
                    paper,
                    round(res.dlcc, 3),
                    "kg",
                    tol=0.1,
                    note=f"binding: {b.describe()}" if b else "no violation in range",
                )
            )
        gap, reading, value = min(values)
        c.rows.append(
            compare(
                f"reading nearest the paper's {paper} kg ({label})",
                None,
                reading,
                headline=True,
                note=f"{value:.3f} kg, {gap:.3f} kg from the paper's",
            )
        )


def _dlcc_rows(c, name, label, paper, note=""):
    sc = load_scenario(name)
    res = _dlcc_of(name)
    b = res.binding
    c.rows.append(
        compare(
            f"DLCC ({label})",
            paper,
            round(res.dlcc, 3),
            "kg",
            tol=0.1,
            headline=True,
            note=(f"binding: {b.describe()}" if b else "no violation in range")
            + (f"; {note}" if note else ""),
        )
    )
    return sc, res


def case_sec41(out):
    c = Case(
        "sec41",
        "Section 4.1 — DLCC, simple case (Table IV, Eq. (18))",
        "Constraints along the whole motion: motor torque inside −τ_s(1 + β̇/ω_n) ≤ τ ≤ "
        "τ_s(1 − β̇/ω_n) (τ_s = 0.75 N·m, ω_n = 286.5 rpm), final error ≤ R_e = 0.01 m, "
        "positive tensions; the controller knows its load; search to 0.01 kg.",
    )
    _dlcc_rows(
        c,
        "sec41-table4",
        "printed Table IV gains",
        4.0,
        "the step command of Eq. (5) drives the drums past the torque line at "
        "once; only the end point's static torque would give ≈ 4 kg",
    )
    _, rb = _dlcc_rows(c, "sec41-baseline", "non-optimised baseline: Table I gains", 1.3)
    sco, ro = _dlcc_rows(c, "sec41-optimized", "gains from the DLCC gain search", 4.0)
    bound = static_goal_bound(sco)
    c.rows.append(
        compare(
            "static-torque bound at the goal",
            None,
            round(bound, 3),
            "kg",
            note="τ_s / (r T/m) − m_ee: the optimised DLCC meets it",
        )
    )
    near = static_bound_near_goal(sco)
    c.rows.append(
        compare(
            "static-torque bound on the 1 cm error sphere around the goal",
            None,
            round(near, 3),
            "kg",
            note="a run may end anywhere within R_e: where the final point is tangent to the "
            "error sphere (the paper's Section 4) the payload can reach this",
            headline=True,
        )
    )
    if rb.dlcc > 0:
        ratio = ro.dlcc / rb.dlcc
        note = f"{ro.dlcc:.3f} kg against {rb.dlcc:.3f} kg"
        row = compare("optimised / baseline DLCC ≥ 1.5", True, round(ratio, 3), ok=ratio >= 1.5,
                      tolerance="≥ 1.5", note=note)  # fmt: skip
    else:
        row = compare(
            "optimised / baseline DLCC ≥ 1.5", True, None,
            note=f"the baseline's DLCC is 0 (binding: {rb.binding.describe()}): no ratio can "
            f"be formed; optimised {ro.dlcc:.3f} kg",
        )  # fmt: skip
        row.verdict = NOT_COMPARABLE
    c.rows.append(row)
    # a small gain search under the reading nearest the paper's baseline (the line on r·T)
    gs = optimize_gains(load_scenario("sec41-table4"), qz=(25.0, 100.0), qo=(1.0, 5.0),
                        qv=(1.0, 10.0), resolution=0.1, torque="rT")  # fmt: skip
    w = gs.best
    c.rows.append(
        compare(
            "DLCC of a gain search with the motor line on r·T (8 weight sets)",
            4.0,
            round(gs.best_dlcc, 3),
            "kg",
            tol=0.1,
            note=f"best q_pos = {w.q_pos.tolist()}, q_vel = {w.q_vel.tolist()}; the paper's "
            "optimised gains (Table IV) are printed, its search is not",
            headline=True,
        )
    )
    _readings_rows(c, [("sec41-table4", "printed Table IV gains", 4.0),
                       ("sec41-baseline", "Table I baseline", 1.3),
                       ("sec41-optimized", "gain search", 4.0)])  # fmt: skip
    at = simulate(sco, payload=ro.dlcc, warn=False)
    plots.plot_error_bound(at, sco.goal, 0.01, out / "fig11_error_bound.png")
    plots.plot_torque_envelope(
        at,
        sco.robot,
        out / "fig12_left_torque_envelope.png",
        title=f"Torques at the DLCC ({ro.dlcc:.2f} kg), optimised gains",
    )
    plots.plot_margins(ro.scan, out / "dlcc_margins_sec41.png")
    c.figures += [
        ("Fig. 11: path and the allowable-error sphere", "fig11_error_bound.png"),
        ("Fig. 12 (left): torques against their envelopes", "fig12_left_torque_envelope.png"),
        ("Constraint margins against the payload", "dlcc_margins_sec41.png"),
    ]
    return c


def case_sec42(out):
    c = Case(
        "sec42",
        "Section 4.2 — DLCC with an obstacle (Table V, Eq. (23))",
        "As Section 4.1 plus positive obstacle clearance; Table V avoidance settings.",
    )
    _dlcc_rows(
        c,
        "sec42-table5",
        "Eq. (23) obstacle, Table V gains",
        2.5,
        "Eq. (23)'s obstacle lies 5.7 cm from the goal, inside end-effector sphere + "
        "obstacle: the accuracy constraint cannot hold at any load",
    )
    scm, rm = _dlcc_rows(c, "sec42-midpath", "obstacle mid-path, optimised gains", 2.5)
    _readings_rows(c, [("sec42-midpath", "obstacle mid-path", 2.5)])
    simple = _dlcc_of("sec41-optimized")
    lower = rm.dlcc < simple.dlcc - max(rm.resolution, simple.resolution)
    c.rows.append(
        compare(
            "obstacle lowers the DLCC",
            True,
            bool(lower),
            ok=lower,
            tolerance="lower than the simple case by more than the 0.01 kg resolution",
            headline=True,
            note=f"{rm.dlcc:.3f} kg against {simple.dlcc:.3f} kg; the paper: 30 % "
            "lower, here the end point's static torque binds in both",
        )
    )
    at = simulate(scm, payload=rm.dlcc, warn=False)
    free = simulate(load_scenario("sec41-optimized"), payload=rm.dlcc, warn=False)
    plots.plot_paths_3d(
        [("with avoidance", at), ("no obstacle", free)], out / "fig13_paths_full_load.png", scm
    )
    plots.plot_torque_envelope(
        at,
        scm.robot,
        out / "fig14_left_torque_envelope.png",
        title=f"Torques at the DLCC ({rm.dlcc:.2f} kg) with the obstacle",
    )
    c.figures += [
        ("Fig. 13: full-load paths with and without the obstacle", "fig13_paths_full_load.png"),
        ("Fig. 14 (left): torques against their envelopes", "fig14_left_torque_envelope.png"),
    ]
    c.animation = animate(scm, at, out / "sec42_midpath.gif")
    return c
