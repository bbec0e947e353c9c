"""The avoidance cases of Sections 3.2–3.3 under three laws, side by side.

Every case runs without avoidance and with: the paper's law as printed (``law = "paper"``,
``α(d) = c_α·d`` uncapped), the paper's law under the reading that caps ``α(d)`` at ``RR``, and
the project's guarded law. Its rows give each law's minimum clearance, final error and the
torque increase around the bypass. The guarded law's clearance follows its 3 cm margin, an input:
its rows are not counted as reproductions (:func:`margin_sweep` shows the dependence). The
torque increase is the paper's "at the moment of passing the obstacle": peak |τ| over the time
the avoidance acted, with against without avoidance in the same window.
"""

from dataclasses import dataclass, replace

import numpy as np

from ..scenario_file import load_scenario
from .verdicts import NOT_COMPARABLE, compare, sim

#: the laws compared, with their row labels
LAWS = (
    ("paper", "paper's law as printed"),
    ("paper-capped", "paper's law, α(d) ≤ RR"),
    ("guarded", "guarded law"),
)
#: "about 3 cm" read to its printed digit: ±1 cm
CLEARANCE_TOL = 0.01
#: "about 10 %" read to its printed digit: ±5 percentage points
TORQUE_TOL = 0.05


def with_law(sc, law):
    """``sc`` with its avoidance law replaced (``"paper-capped"``: the paper's, α ≤ RR)."""
    av = sc.avoidance
    if law == "paper":
        return sc.with_changes(avoidance=replace(av, law="paper", alpha_cap=None))
    if law == "paper-capped":
        return sc.with_changes(avoidance=replace(av, law="paper", alpha_cap=av.safety_radius))
    return sc.with_changes(avoidance=replace(av, law="guarded"))


def bypass_window(on):
    """``(t0, t1)``: from the first to the last sample at which an avoidance term acted in
    ``on`` (the bypass), or None when none acted."""
    act = on.avoidance["ee_active"].any(axis=1) | on.avoidance["cable_active"].any(axis=(1, 2))
    k = np.flatnonzero(act)
    return (float(on.t[k[0]]), float(on.t[k[-1]])) if k.size else None


def windowed_peak(r, window):
    """Peak |τ| [N·m] of a run inside ``window`` (s; None: nan)."""
    if window is None:
        return float("nan")
    k = (r.t >= window[0]) & (r.t <= window[1])
    return float(np.abs(r.torques[k]).max()) if k.any() else float("nan")


@dataclass
class CaseRuns:
    """A case's scenario, its unprotected run and one run per law."""

    scenario: object
    off: object
    on: dict


def run_case(name):
    """Every law's run of a bundled avoidance scenario, and the unprotected one."""
    sc, off = sim(name, avoidance=False)
    on = {law: sim(with_law(sc, law))[1] for law, _ in LAWS}
    return CaseRuns(sc, off, on)


def _status_note(r):
    s = r.summary
    return "" if s["completed"] else f"; {s['message']}"


def avoidance_rows(c, runs, label, paper_torque=None, goal_reachable=True):
    """Append a case's rows to ``c``: clearance without, then per law clearance, torque, error."""
    sc, off = runs.scenario, runs.off
    paper = sc.paper
    o_off = off.summary["obstacles"]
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
    err0 = off.summary["final_position_error_norm"]
    for law, law_label in LAWS:
        r = runs.on[law]
        o = r.summary["obstacles"]
        clear = o["min_clearance"]
        detail = (f"end-effector {o['min_ee_clearance']:+.4f} m, cables "
                  f"{o['min_cable_clearance']:+.4f} m" + _status_note(r))  # fmt: skip
        row = compare(
            f"min clearance with avoidance ({label}, {law_label})",
            paper.get("min_clearance_with"),
            round(clear, 4),
            "m",
            tol=CLEARANCE_TOL if "min_clearance_with" in paper else None,
            tolerance="'about 3 cm': ±1 cm",
            note=detail,
            headline=True,
        )
        if law == "guarded":
            row.verdict = NOT_COMPARABLE
            row.tolerance = "the law's own margin: not a reproduction"
            margin = 100 * sc.avoidance.effective_margin
            row.note = (f"set by the guarded law's {margin:.0f} cm margin (the clearance "
                        f"follows the margin: see the figure); {detail}")  # fmt: skip
        c.rows.append(row)
        window = bypass_window(r)
        base, peak = windowed_peak(off, window), windowed_peak(r, window)
        inc = peak / base - 1
        where = ("no avoidance term acted" if window is None else
                 f"peak |τ| while the avoidance acted, t = {window[0]:.2f}–{window[1]:.2f} s, "
                 f"without → with: {base:.3f} → {peak:.3f} N·m")  # fmt: skip
        c.rows.append(
            compare(
                f"peak |τ| increase during the bypass ({label}, {law_label})",
                paper_torque,
                round(inc, 3),
                "",
                tol=TORQUE_TOL if paper_torque is not None else None,
                tolerance="'about 10 %': ±5 points",
                note=where + _status_note(r),
                headline=paper_torque is not None,
            )
        )
        err = r.summary["final_position_error_norm"]
        c.rows.append(
            compare(
                f"final error added by avoidance ({label}, {law_label})",
                0.0 if goal_reachable else None,
                round(err - err0, 4),
                "m",
                tol=0.005 if goal_reachable else None,
                note=(
                    f"{err:.4f} m with, {err0:.4f} m without (the payload sag)"
                    if goal_reachable
                    else "the goal lies inside the obstacle's reach: not reachable"
                )
                + _status_note(r),
            )
        )
    return runs


def margin_sweep(name, margins=(0.01, 0.02, 0.03, 0.04, 0.05)):
    """Guarded law's minimum clearance [m] of a case for each margin [m] (the figure's points)."""
    sc = with_law(load_scenario(name), "guarded")
    out = []
    for m in margins:
        _, r = sim(sc.with_changes(avoidance=replace(sc.avoidance, margin=m)))
        out.append(r.summary["obstacles"]["min_clearance"])
    return list(margins), out
