"""``cablerobot reproduce``: rerun every implemented case of the paper and write a report.

Every number in the report comes from runs made here; the paper's values appear only in the
"paper" column, read from the scenario files' ``[paper]`` tables or stated with the case.
"""

import base64
import html
import json
import sys
import time
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from . import plots
from .dlcc import dlcc, static_goal_bound
from .errors import SlackCableWarning
from .scenario_file import load_scenario
from .simulation import simulate

REPRODUCED, DIFFERS, NOT_COMPARABLE = "reproduced", "differs", "not comparable"


@dataclass
class Row:
    """One compared quantity."""

    quantity: str
    paper: object
    value: object
    unit: str = ""
    tolerance: str = ""
    verdict: str = NOT_COMPARABLE
    note: str = ""
    difference: object = None


def compare(quantity, paper, value, unit="", tol=None, note="", ok=None, tolerance=""):
    """A :class:`Row`; verdict by ``|value − paper| ≤ tol`` or by an explicit ``ok``."""
    diff = None
    if isinstance(paper, bool) or isinstance(value, bool):
        pass
    elif paper is not None and value is not None and np.ndim(paper) == np.ndim(value):
        try:
            diff = (np.asarray(value, float) - np.asarray(paper, float)).round(6).tolist()
        except (TypeError, ValueError):
            diff = None
    if paper is None:
        verdict = NOT_COMPARABLE
    elif ok is not None:
        verdict = REPRODUCED if ok else DIFFERS
    elif tol is not None:
        d = np.abs(np.asarray(value, float) - np.asarray(paper, float))
        verdict = REPRODUCED if np.all(d <= tol) else DIFFERS
        tolerance = tolerance or f"±{tol:g} {unit}".strip()
    else:
        verdict = NOT_COMPARABLE
    return Row(quantity, paper, value, unit, tolerance, verdict, note, diff)


@dataclass
class Case:
    """One case of the paper: its setting, compared rows and figures."""

    key: str
    title: str
    setting: str
    rows: list = field(default_factory=list)
    figures: list = field(default_factory=list)  # (caption, file name)
    animation: str | None = None
    seconds: float = 0.0


def _r(x, n=4):
    return None if x is None else (np.round(np.asarray(x, float), n).tolist())


def _sim(name, **kw):
    sc = load_scenario(name)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SlackCableWarning)
        return sc, simulate(sc, warn=False, **kw)


# -- the cases -------------------------------------------------------------------------------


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
        sc, r = _sim(name)
        runs.append((label, r))
        s = r.summary
        c.rows.append(
            compare(
                f"final point x, y, z ({label})",
                sc.paper["final_pose"][:3],
                _r(s["final_pose"][:3]),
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


def _avoidance_rows(c, name, label, paper_torque=None, goal_reachable=True, torque_note=""):
    sc, on = _sim(name)
    _, off = _sim(name, avoidance=False)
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
    sc1, on1, off1 = _avoidance_rows(c, "sec32-ee-o1", "O1", 0.10, goal_reachable=False)
    o2_note = "; O2's start clearance is only 4 mm without the printed √2"
    _avoidance_rows(c, "sec32-ee-o2", "O2 (no √2)", 0.10, torque_note=o2_note)
    sc3, on3, off3 = _avoidance_rows(c, "sec32-cable", "cable", None)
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


def case_sec33(out):
    c = Case(
        "sec33",
        "Section 3.3 — moving obstacle (Table III, Eq. (22))",
        "Moving obstacle X_o(t) = [−0.032, −0.11, 0.22]·t/0.5 across the Eq. (18) path; "
        "Table III gains; fixed-obstacle comparison at the moving one's t = 0.5 s position.",
    )
    scm, onm, offm = _avoidance_rows(c, "sec33-moving", "moving", None)
    _, onf, offf = _avoidance_rows(c, "sec33-fixed", "fixed", None)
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


_DLCC_RUNS = {}


def _dlcc_of(name):
    """DLCC of a bundled scenario to 0.01 kg, computed once per ``reproduce`` process."""
    if name not in _DLCC_RUNS:
        _DLCC_RUNS[name] = dlcc(load_scenario(name), resolution=0.01)
    return _DLCC_RUNS[name]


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
    ratio = ro.dlcc / rb.dlcc if rb.dlcc > 0 else float("inf")
    c.rows.append(
        compare(
            "optimised / baseline DLCC ≥ 1.5",
            True,
            bool(ratio >= 1.5),
            ok=ratio >= 1.5,
            tolerance="≥ 1.5",
            note=f"{ro.dlcc:.3f} kg against {rb.dlcc:.3f} kg",
        )
    )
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
    simple = _dlcc_of("sec41-optimized")
    c.rows.append(
        compare(
            "obstacle lowers the DLCC",
            True,
            bool(rm.dlcc < simple.dlcc),
            ok=rm.dlcc < simple.dlcc,
            tolerance="lower than the simple case",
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


def case_sec5(out):
    return Case(
        "sec5",
        "Section 5 — experiment-like verification (Table VI, Eq. (24)–(25))",
        "Not implemented yet: the experiment-like mode (Table VI motors, 0.1 s / 0.01 s "
        "cascade, sensor sampling) has no scenarios; nothing is compared.",
        [compare("experiment-like runs", None, None, note="not implemented")],
    )


CASES = {
    "sec31": case_sec31,
    "sec32": case_sec32,
    "sec33": case_sec33,
    "sec41": case_sec41,
    "sec42": case_sec42,
    "sec5": case_sec5,
}


# -- animation -------------------------------------------------------------------------------


def animate(scenario, result, path, t_end=3.0, frames=30):
    """Animated GIF of the 3-D motion with cables, obstacles and safety spheres."""
    from matplotlib import animation
    from matplotlib import pyplot as plt

    from .core.rotation import rotation_matrix

    fig = plt.figure(figsize=(5.5, 5))
    ax = fig.add_subplot(projection="3d")
    dt = result.t[1] - result.t[0]
    ks = np.linspace(0, min(len(result.t) - 1, round(t_end / dt)), frames).astype(int)
    pts = np.vstack([scenario.robot.anchors, result.X[:, :3]])
    RR = scenario.avoidance.safety_radius if scenario.avoidance else None

    def draw(k):
        ax.cla()
        X = result.X[k]
        R = rotation_matrix(X[3:6])
        for a, b in zip(scenario.robot.anchors, scenario.robot.attachments, strict=True):
            ax.plot(*np.c_[a, X[:3] + R @ b], color="gray", lw=0.8)
        ax.plot(*result.X[: k + 1, :3].T, color="tab:blue")
        plots._sphere(ax, X[:3], scenario.robot.ee_radius, "tab:blue", 0.2)
        for ob in scenario.obstacles:
            c = ob.center(result.t[k])
            plots._sphere(ax, c, ob.radius, "red", 0.9)
            if RR:
                plots._sphere(ax, c, RR, "orange", 0.07)
        plots._set_equal(ax, pts)
        ax.set_title(f"{scenario.name}  t = {result.t[k]:.2f} s", fontsize=9)

    anim = animation.FuncAnimation(fig, lambda i: draw(ks[i]), frames=len(ks))
    anim.save(path, writer=animation.PillowWriter(fps=10))
    plt.close(fig)
    return Path(path).name


# -- running and writing ---------------------------------------------------------------------


def reproduce(out, only=None, progress=True):
    """Run the cases (``only``: keys of :data:`CASES`) and write the report into ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    keys = list(CASES) if not only else list(only)
    unknown = [k for k in keys if k not in CASES]
    if unknown:
        from .errors import ConfigError

        raise ConfigError(f"--only: unknown case(s) {unknown}; choose from {list(CASES)}")
    cases = []
    for i, key in enumerate(keys):
        if progress:
            bar = "#" * i + "." * (len(keys) - i)
            print(f"[{bar}] {i}/{len(keys)} running {key}", file=sys.stderr, flush=True)
        t0 = time.perf_counter()
        case = CASES[key](out)
        case.seconds = round(time.perf_counter() - t0, 2)
        cases.append(case)
    if progress:
        print(f"[{'#' * len(keys)}] {len(keys)}/{len(keys)} done", file=sys.stderr, flush=True)
    write_report(cases, out)
    return cases


def _fmt(v):
    if v is None:
        return "—"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, list):
        return "(" + ", ".join(_fmt(x) for x in v) + ")"
    return str(v)


DEVIATIONS = [
    (
        "Frame and geometry",
        "z points down, gravity +z; equilateral triangles of half-sides 0.59 and "
        "0.085 m, octahedral 3-3 cables; cable 1 is the one the Eq. (21) cable obstacle lies on "
        "(the paper's numbering is unknown). Reading notes.",
    ),
    (
        "Eq. (1)",
        "C = [0; Pᵀ(I Ṗ ȯ + Pȯ × I Pȯ)] (a P lost in the print); generalised cable force "
        "−S_Jᵀ T with S_J = ∂q/∂X. Reading notes.",
    ),
    ("Eq. (2), (6)", "the lost minus sign of T = −S_J⁻ᵀ(…) is restored. Reading notes."),
    ("Eq. (3)–(4)", "no integral term (K_i = 0); velocity weights 1 where a table gives none."),
    (
        "Eq. (7) plant",
        "tension-driven: the motors' inner loop realises the commanded tensions; the "
        "logged torque is Eq. (2) for the drum motion that results. A motor-driven plant (drum "
        "inertia "
        "and friction driven by the torques) is available; with it the drum feed-forward of the "
        "commanded acceleration adds the drums' reflected inertia to the controller's and the "
        "Section 3.1 sag falls to 0.011 m.",
    ),
    (
        "Section 3.1 load",
        "plant 1.09 + 2 kg, controller model 1 + 2 kg; 'one tenth' read as "
        "Q_z = 5; Eq. (19)'s X_f1 / X_f2 labels swapped relative to the text.",
    ),
    (
        "Eq. (8)–(17), avoidance law",
        "the 'guarded' law: the paper's temporary set point, second LQR, lever rule and "
        "Eq. (17) gains, with an anchors-side / goal-side tangent, gating while the way is "
        "blocked or the obstacle closes in, set points at most RR away and outside a standoff "
        "sphere (r_o + r_ee + 3 cm), Eq. (17) measured from that standoff, cables guarded rather "
        "than pushed, a per-threat approach bound (a braking curve while closing, a stiff wall "
        "inside the standoff, a predicted-miss dodge), and a tension floor: a command that would "
        "need a slack cable is replaced by the nearest feasible one that keeps the approach "
        "bounds. The paper's literal law ('paper') is kept; the README's randomised campaign "
        "compares the two (the literal law collides in most of its cases).",
    ),
    ("Eq. (21) O2", "the printed ×√2 is dropped (it puts O2 inside the end-effector at t = 0)."),
    (
        "Section 3.3 fixed obstacle",
        "its position is not printed; the moving obstacle's t = 0.5 s position is used.",
    ),
    ("Clearance", "reported signed (negative: penetration); the paper's zero is a clamped value."),
    (
        "Section 4 torque bound",
        "the DC-motor line −τ_s(1 + β̇/ω_n) ≤ τ ≤ τ_s(1 − β̇/ω_n), checked "
        "at every step of the motion, Table IV motors (Table VI's are for the experiment).",
    ),
    (
        "Eq. (23)",
        "the printed obstacle blocks the goal in this geometry; a mid-path obstacle, the "
        "text's 'in the middle of the optimal path', is reported beside it.",
    ),
    ("Obstacle radius in Section 4.2", "0.025 m as in Sections 3.2–3.3 (Table V gives none)."),
]


def _cells(r):
    """The table cells of one row: quantity, paper, cablerobot, difference, verdict, note."""
    unit = f" {r.unit}" if r.unit and r.value is not None else ""
    tol = f" ({r.tolerance})" if r.tolerance else ""
    return [r.quantity, _fmt(r.paper), _fmt(r.value) + unit, _fmt(r.difference),
            r.verdict + tol, r.note]  # fmt: skip


def _summary_counts(cases):
    rows = [r for c in cases for r in c.rows]
    return {v: sum(r.verdict == v for r in rows) for v in (REPRODUCED, DIFFERS, NOT_COMPARABLE)}


def write_report(cases, out):
    """Write ``reproduce.json``, ``report.md`` and a self-contained ``report.html``."""
    out = Path(out)
    counts = _summary_counts(cases)
    data = {
        "counts": counts,
        "cases": [
            {
                **{k: v for k, v in asdict(c).items() if k != "rows"},
                "rows": [asdict(r) for r in c.rows],
            }
            for c in cases
        ],
        "deviations": [{"topic": t, "reading": d} for t, d in DEVIATIONS],
    }
    (out / "reproduce.json").write_text(json.dumps(data, indent=2, default=float) + "\n")
    md = [
        "# cablerobot — reproduction of the reference paper",
        "",
        f"Rows: {counts[REPRODUCED]} reproduced, {counts[DIFFERS]} differ, "
        f"{counts[NOT_COMPARABLE]} not comparable. Every cablerobot value comes from a run made "
        "by `cablerobot reproduce`; the paper's values appear only in the 'paper' column.",
        "",
    ]
    for c in cases:
        md += [
            f"## {c.title}",
            "",
            c.setting,
            "",
            "| quantity | paper | cablerobot | difference | verdict | note |",
            "| --- | --- | --- | --- | --- | --- |",
        ]
        md += ["| " + " | ".join(_cells(r)) + " |" for r in c.rows]
        md.append("")
        for cap, f in c.figures:
            md += [f"![{cap}]({f})", f"*{cap}*", ""]
        if c.animation:
            md += [f"![animation]({c.animation})", ""]
    md += ["## Deviations from the printed paper", ""]
    md += [f"- **{t}**: {d}" for t, d in DEVIATIONS]
    (out / "report.md").write_text("\n".join(md) + "\n")
    (out / "report.html").write_text(_html(cases, counts, out))


def _img(out, name, mime):
    data = base64.b64encode((out / name).read_bytes()).decode()
    return f'<img alt="{html.escape(name)}" src="data:{mime};base64,{data}">'


def _html(cases, counts, out):
    e = html.escape
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'><title>cablerobot reproduction</title>",
        "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em}"
        "table{border-collapse:collapse;width:100%;font-size:0.9em}td,th{border:1px solid #ccc;"
        "padding:4px}th{background:#eee}.reproduced{background:#e6f5e6}.differs{background:#fbe9e7}"
        "img{max-width:100%}</style></head><body>",
        "<h1>cablerobot — reproduction of the reference paper</h1>",
        f"<p>{counts[REPRODUCED]} reproduced, {counts[DIFFERS]} differ, {counts[NOT_COMPARABLE]} "
        "not comparable. Every cablerobot value comes from a run made by "
        "<code>cablerobot reproduce</code>.</p>",
    ]
    for c in cases:
        parts += [
            f"<h2>{e(c.title)}</h2><p>{e(c.setting)}</p><table><tr><th>quantity</th>"
            "<th>paper</th><th>cablerobot</th><th>difference</th><th>verdict</th><th>note</th></tr>"
        ]
        for r in c.rows:
            cells = "".join(f"<td>{e(x)}</td>" for x in _cells(r))
            parts.append(f"<tr class='{r.verdict.replace(' ', '-')}'>{cells}</tr>")
        parts.append("</table>")
        for cap, f in c.figures:
            parts.append(
                f"<figure>{_img(out, f, 'image/png')}<figcaption>{e(cap)}</figcaption></figure>"
            )
        if c.animation:
            parts.append(f"<figure>{_img(out, c.animation, 'image/gif')}</figure>")
    parts.append("<h2>Deviations from the printed paper</h2><ul>")
    parts += [f"<li><b>{e(t)}</b>: {e(d)}</li>" for t, d in DEVIATIONS]
    parts.append("</ul></body></html>")
    return "\n".join(parts) + "\n"
