"""Writing the reproduction report: ``reproduce.json``, ``report.md`` and ``report.html``."""

import base64
import html
import json
from dataclasses import asdict
from pathlib import Path

from ..output import write_json, write_text
from .verdicts import DIFFERS, EXPLAINED, NOT_COMPARABLE, REPRODUCED, VERDICTS


def _fmt(v):
    if v is None:
        return "—"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return "0" if v == 0 else f"{v:.4g}"
    if isinstance(v, list):
        return "(" + ", ".join(_fmt(x) for x in v) + ")"
    return str(v)


DEVIATIONS = [
    (
        "Frame and geometry",
        "z points down, gravity +z; equilateral triangles of half-sides 0.59 and "
        "0.085 m, octahedral 3-3 cables; cable 1 is the one the Eq. (21) cable obstacle lies on "
        "(the paper's numbering is unknown). docs/paper-reading.md.",
    ),
    (
        "Eq. (1)",
        "C = [0; Pᵀ(I Ṗ ȯ + Pȯ × I Pȯ)] (a P lost in the print); generalised cable force "
        "−S_Jᵀ T with S_J = ∂q/∂X. docs/paper-reading.md.",
    ),
    ("Eq. (2), (6)", "the lost minus sign of T = −S_J⁻ᵀ(…) is restored. docs/paper-reading.md."),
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
    (
        "Eq. (21) O2",
        "the printed ×√2 puts O2 inside the end-effector sphere at t = 0 (clearance −0.042 m): "
        "that case cannot start, so it is reported as explained and O2 is run without the √2 "
        "(4 mm from the start), a qualitative case.",
    ),
    (
        "Section 3.3 fixed obstacle",
        "its position is not printed, and no point of the moving obstacle's track both blocks "
        "the path and keeps the goal outside the 0.25 m safety sphere; it is placed 0.10 m "
        "along the unobstructed path and 0.10 m off it, towards the moving obstacle's side "
        "(goal 0.26 m away; struck without avoidance).",
    ),
    (
        "Avoidance laws compared",
        "each avoidance case runs under the paper's law as printed (α = c_α·d), the paper's "
        "law with α(d) capped at RR (a reading: the printed 50·d puts set points metres away), "
        "and the guarded law. The guarded law's clearance follows its margin, an input, so "
        "its clearance rows are not comparable.",
    ),
    (
        "Torque increase",
        "read as the peak |τ| over the time the avoidance acted, with avoidance against "
        "without in the same window ('at the moment of passing the obstacle').",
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
    (
        "Section 4 load the controller knows",
        "the controller's model carries the payload being tested (not stated by the paper); "
        "the reading where the model lacks it is reported beside, and fails the accuracy bound "
        "at once with the soft optimised gains.",
    ),
    (
        "Section 4 geometry and the DLCC bound",
        "in this geometry reading the goal's static torque bounds any payload held there: "
        "3.65 kg at the goal, 4.09 kg at the best point of the 1 cm error sphere; the paper's "
        "4 kg needs a final point near that sphere's edge. The motor line is read on the whole "
        "Eq. (2) torque; the reading on r·T alone is reported beside.",
    ),
    (
        "Section 5 motors",
        "Table VI read as an ideal DC gear motor with its torque–speed line: k = V/ω_n = "
        "0.764 V·s/rad and R = kV/τ_s = 5.39 Ω at the gear output (12 V, 150 rpm, 1.7 N·m); "
        "the printed currents (0.3 A, 1.2 A) fit no ideal motor with that line and are not used. "
        "Electrical time constant neglected; PWM as an average voltage.",
    ),
    (
        "Section 5 loop",
        "outer loop 0.1 s (feedback linearization + LQR + avoidance on measured states), "
        "inner loop 0.01 s: a PD (the text says PID once and PD once) on encoder angle and "
        "speed with the outer loop's torques as feed-forward, tracking the drum motion the "
        "command implies; designed as a critically damped loop of 40 rad/s on each drum's "
        "inertia plus its share of the platform. Plant integrated by RK4 at 1 ms.",
    ),
    (
        "Section 5 sensors and hardware",
        "not given by the paper and chosen: camera 1 mm (x, y) and 5 mrad (yaw), lasers "
        "0.5 mm (z) and 2 mrad (tilts), sampled at 0.1 s with no latency, rates by differences "
        "filtered with 0.05 s; encoders 600 counts per drum revolution; load cells 0.2 N; "
        "cables EA = 10 kN with 5 N·s/m; gear backlash 0.01 rad. Each has a switch.",
    ),
    (
        "Section 5 load and obstacle",
        "0.8 kg payload; the controller's model is the Section 3.1 reading (1 kg end-effector "
        "plus the payload). Eq. (25)'s obstacle overlaps the end-effector sphere at the start; "
        "it is kept 37 % of the way along the path and moved 10 cm off it "
        "(-0.051, 0.0747, 0.9055), where the unprotected run strikes it. Table I gains ask for "
        "more drum speed than Table VI gives (22.6 against 15.7 rad/s): kept, and the PWM "
        "saturates.",
    ),
]


def _cells(r):
    """The table cells of one row: quantity, paper, cablerobot, difference, verdict, note."""
    unit = f" {r.unit}" if r.unit and r.value is not None else ""
    tol = f" ({r.tolerance})" if r.tolerance else ""
    return [r.quantity, _fmt(r.paper), _fmt(r.value) + unit, _fmt(r.difference),
            r.verdict + tol, r.note]  # fmt: skip


def _summary_counts(cases):
    rows = [r for c in cases for r in c.rows]
    return {v: sum(r.verdict == v for r in rows) for v in VERDICTS}


def write_report(cases, out):
    """Write ``reproduce.json``, ``report.md`` and a self-contained ``report.html``."""
    out = Path(out)
    counts = _summary_counts(cases)
    data = {
        "counts": counts,
        "cases": [
            {
                **{k: v for k, v in asdict(c).items() if k not in ("rows", "replays")},
                "rows": [asdict(r) for r in c.rows],
            }
            for c in cases
        ],
        "deviations": [{"topic": t, "reading": d} for t, d in DEVIATIONS],
    }
    write_json(data, out / "reproduce.json")
    write_text(out / "readme_table.md", readme_block(data))
    md = [
        "# cablerobot — reproduction of the reference paper",
        "",
        f"Rows: {counts[REPRODUCED]} reproduced, {counts[DIFFERS]} differ, "
        f"{counts[EXPLAINED]} explained, {counts[NOT_COMPARABLE]} not comparable. Every "
        "cablerobot value comes from a run made "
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
    write_text(out / "report.md", "\n".join(md) + "\n")
    write_text(out / "report.html", _html(cases, counts, out))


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
        f"<p>{counts[REPRODUCED]} reproduced, {counts[DIFFERS]} differ, {counts[EXPLAINED]} "
        f"explained, {counts[NOT_COMPARABLE]} "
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
        parts += c.replays
    parts.append("<h2>Deviations from the printed paper</h2><ul>")
    parts += [f"<li><b>{e(t)}</b>: {e(d)}</li>" for t, d in DEVIATIONS]
    parts.append("</ul></body></html>")
    return "\n".join(parts) + "\n"


#: the README's generated block lies between these two lines
README_START = "<!-- reproduce-table: generated by cablerobot reproduce, do not edit -->"
README_END = "<!-- reproduce-table: end -->"


def _plain(v):
    return _fmt(v).replace("|", "\\|")


def readme_block(data):
    """The README's reproduction table, rendered from ``reproduce.json``'s ``data``.

    Verdict counts per section, then every headline row. ``cablerobot reproduce`` writes it to
    ``readme_table.md``; a test checks that the README carries exactly the block of the stored
    report, so the README's numbers are never edited by hand.
    """
    lines = [README_START, "", "| section | " + " | ".join(VERDICTS) + " |",
             "| --- |" + " --- |" * len(VERDICTS)]  # fmt: skip
    for c in data["cases"]:
        n = {v: sum(r["verdict"] == v for r in c["rows"]) for v in VERDICTS}
        lines.append(f"| {c['key']} | " + " | ".join(str(n[v]) for v in VERDICTS) + " |")
    lines += ["", "| section | quantity | paper | cablerobot | verdict (rule) |",
              "| --- | --- | --- | --- | --- |"]  # fmt: skip
    for c in data["cases"]:
        for r in c["rows"]:
            if not r.get("headline"):
                continue
            unit = f" {r['unit']}" if r["unit"] and r["value"] is not None else ""
            rule = f" ({r['tolerance']})" if r["tolerance"] else ""
            lines.append(f"| {c['key']} | {_plain(r['quantity'])} | {_plain(r['paper'])} | "
                         f"{_plain(r['value'])}{unit} | {r['verdict']}{rule} |")  # fmt: skip
    lines += ["", README_END]
    return "\n".join(lines) + "\n"


def update_readme(readme, report_json):
    """Replace the README's generated block by the one of a ``reproduce.json`` file."""
    text = Path(readme).read_text()
    i, j = text.index(README_START), text.index(README_END) + len(README_END) + 1
    block = readme_block(json.loads(Path(report_json).read_text()))
    write_text(readme, text[:i] + block + text[j:])
