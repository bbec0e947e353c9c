import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from cablerobot.cli import main
from cablerobot.reproduce import DIFFERS, EXPLAINED, NOT_COMPARABLE, REPRODUCED, VERDICTS


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    assert main(["reproduce", "--out", str(out), "--only", "sec31,sec5"]) == 0
    return out


def test_files_are_written(report):
    for name in ("report.md", "report.html", "reproduce.json", "fig4_left_pose.png",
                 "fig4_right_motor_torques.png", "fig5_velocity_acceleration.png",
                 "fig16_sec5_pose.png", "fig17_sec5_tensions_speeds.png",
                 "fig18_sec5_paths_obstacle.png", "fig20_sec5_obstacle.png"):  # fmt: skip
        assert (report / name).stat().st_size > 500, name


def test_table_structure_and_values(report):
    data = json.loads((report / "reproduce.json").read_text())
    keys = [c["key"] for c in data["cases"]]
    assert keys == ["sec31", "sec5"]
    rows = {r["quantity"]: r for r in data["cases"][0]["rows"]}
    for r in rows.values():
        assert r["verdict"] in set(VERDICTS)
        assert set(r) >= {"quantity", "paper", "value", "difference", "verdict", "note"}
    z = rows["final z (Q_z = 50)"]
    assert z["verdict"] == REPRODUCED and abs(z["value"] - 0.1132) < 1e-3
    # x: the paper's −0.7 mm is not absorbed by a loose tolerance
    x = rows["final x (Q_z = 50)"]
    assert (x["verdict"] == REPRODUCED) == (abs(x["value"] - x["paper"]) <= 2e-4)
    # "0.011" contradicts the paper's own Eq. (19) point: explained, not reproduced
    norm = rows["final error norm (Q_z = 50)"]
    assert norm["verdict"] == EXPLAINED and "0.0132" in norm["note"]
    assert rows["acceleration at start / end (Q_z = 50)"]["verdict"] == DIFFERS
    sec5 = {r["quantity"]: r for r in data["cases"][1]["rows"]}
    bypass = sec5["obstacle bypassed in the experiment (Fig. 18–19)"]
    assert bypass["verdict"] == REPRODUCED
    off, on = bypass["value"]
    assert off < 0 < on  # the rule of the verdict, checked against the numbers it reports
    lag = sec5["the experiment lags the simulation (Fig. 16–17: friction and motor inertia)"]
    assert (lag["verdict"] == REPRODUCED) == (lag["value"] > 0)
    assert all(r["tolerance"] or r["verdict"] == NOT_COMPARABLE for r in sec5.values())
    assert data["deviations"] and data["counts"][REPRODUCED] >= 4
    md = (report / "report.md").read_text()
    assert "| quantity | paper | cablerobot | difference | verdict | note |" in md
    assert "## Deviations from the printed paper" in md


def test_html_is_self_contained(report):
    text = (report / "report.html").read_text()
    refs = re.findall(r"""(?:src|href)\s*=\s*["']([^"']+)""", text)
    assert refs and all(r.startswith("data:") for r in refs)
    assert "http://" not in text and "https://" not in text
    assert text.count("data:image/png;base64,") >= 3


@pytest.mark.skipif(not shutil.which("chromium"), reason="Chromium is not installed")
def test_html_renders_in_headless_chromium(report, tmp_path):
    png = tmp_path / "page.png"
    subprocess.run(
        ["chromium", "--headless", "--no-sandbox", "--disable-gpu",
         "--disable-background-networking", f"--screenshot={png}", "--window-size=1200,1600",
         (report / "report.html").as_uri()],
        check=True, capture_output=True, timeout=120,
    )  # fmt: skip
    from PIL import Image

    img = Image.open(png).convert("L")
    lo, hi = img.getextrema()
    assert hi - lo > 100  # not a blank page


def test_unknown_case_is_an_error(capsys, tmp_path):
    out = tmp_path / "report"
    assert main(["reproduce", "--out", str(out), "--only", "sec99"]) == 2
    assert "unknown case" in capsys.readouterr().err
    assert not out.exists()  # refused before the output folder (its lock, its file list)


def test_an_empty_case_list_is_an_error_not_every_case(capsys, tmp_path):
    # "--only ''" once meant no filter (every case, a minute of runs): an empty name is a
    # mistake, refused like any unknown case
    assert main(["reproduce", "--out", str(tmp_path), "--only", ""]) == 2
    assert "--only" in capsys.readouterr().err
    assert not (tmp_path / "reproduce.json").exists()  # no case ran


# -- the verdict rules, on the stored full report (tests/data/reproduce.json) ----------------


@pytest.fixture(scope="module")
def stored():
    return json.loads((Path(__file__).parent / "data" / "reproduce.json").read_text())


def _rows(stored, key):
    case = next(c for c in stored["cases"] if c["key"] == key)
    return {r["quantity"]: r for r in case["rows"]}


def test_a_law_margin_is_never_a_reproduction(stored):
    for key in ("sec32", "sec33"):
        for q, r in _rows(stored, key).items():
            if q.startswith("min clearance with avoidance") and "guarded law" in q:
                assert r["verdict"] == NOT_COMPARABLE and "margin" in r["note"], q


def test_paper_law_clearance_verdict_follows_its_tolerance(stored):
    n = 0
    for key in ("sec32", "sec33"):
        for q, r in _rows(stored, key).items():
            if q.startswith("min clearance with avoidance") and "paper's law" in q:
                if r["paper"] is None:
                    continue
                n += 1
                within = abs(r["value"] - r["paper"]) <= 0.01
                assert (r["verdict"] == REPRODUCED) == within, q
    assert n >= 6


def test_torque_increase_verdict_can_fail(stored):
    rows = _rows(stored, "sec32")
    torque = [r for q, r in rows.items() if q.startswith("peak |τ| increase") and r["paper"]]
    assert torque and all((r["verdict"] == REPRODUCED) == (abs(r["value"] - 0.10) <= 0.05)
                          for r in torque)  # fmt: skip


def test_a_decrease_counts_only_above_the_resolution(stored):
    r = _rows(stored, "sec42")["obstacle lowers the DLCC"]
    mid = _rows(stored, "sec42")["DLCC (obstacle mid-path, optimised gains)"]["value"]
    simple = _rows(stored, "sec41")["DLCC (gains from the DLCC gain search)"]["value"]
    assert r["value"] == (mid < simple - 0.01)
    assert (r["verdict"] == REPRODUCED) == r["value"]


def test_no_ratio_against_a_zero_baseline(stored):
    rows = _rows(stored, "sec41")
    base = rows["DLCC (non-optimised baseline: Table I gains)"]["value"]
    ratio = rows["optimised / baseline DLCC ≥ 1.5"]
    if base == 0:
        assert ratio["verdict"] == NOT_COMPARABLE and ratio["value"] is None
    else:
        opt = rows["DLCC (gains from the DLCC gain search)"]["value"]
        assert ratio["value"] == pytest.approx(opt / base, abs=1e-3)
        assert (ratio["verdict"] == REPRODUCED) == (opt / base >= 1.5)


def test_the_printed_o2_is_explained(stored):
    r = _rows(stored, "sec32")["O2 as printed, [0.009, 0.047, 0.339]·√2: start clearance"]
    assert r["verdict"] == EXPLAINED and r["value"] < 0


def test_readme_carries_the_generated_table(stored):
    from cablerobot.reproduce.report import README_END, README_START, readme_block

    text = (Path(__file__).parent.parent / "README.md").read_text()
    block = text[text.index(README_START) : text.index(README_END) + len(README_END) + 1]
    assert block == readme_block(stored)


def _chromium_dom(page, tmp_path):
    out = subprocess.run(
        ["chromium", "--headless", "--no-sandbox", "--disable-gpu",
         "--disable-background-networking", "--dump-dom", page.as_uri()],
        check=True, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    return out.stdout


def test_replay_is_self_contained(tmp_path):
    import cablerobot as cr
    from cablerobot.reproduce.replay import replay_html

    sc = cr.load_scenario("sec33-moving").with_changes(duration=1.0)
    frag = replay_html(sc, cr.simulate(sc, warn=False), "r1", frames=20)
    refs = re.findall(r"""(?:src|href)\s*=\s*["']([^"']+)""", frag)
    assert refs == [] and "http" not in frag
    data = json.loads(re.search(r"<script type='application/json'>(.*?)</script>", frag).group(1))
    assert len(data["frames"]) == 20 and len(data["anchors"]) == 6 and data["obstacles"]


@pytest.mark.skipif(not shutil.which("chromium"), reason="Chromium is not installed")
def test_replay_renders_and_its_slider_moves_the_robot(tmp_path):
    import cablerobot as cr
    from cablerobot.reproduce.replay import replay_html

    sc = cr.load_scenario("sec33-moving").with_changes(duration=2.0)
    frag = replay_html(sc, cr.simulate(sc, warn=False), "r1", frames=30)
    move = ("<script>const s = document.querySelector('#r1 input'); s.value = s.max;"
            "s.dispatchEvent(new Event('input'));</script>")  # fmt: skip
    pages = {}
    for name, extra in (("start", ""), ("end", move)):
        p = tmp_path / f"{name}.html"
        p.write_text(f"<!doctype html><html><body>{frag}{extra}</body></html>")
        dom = _chromium_dom(p, tmp_path)
        root = re.search(r'<div class="replay" id="r1"([^>]*)>', dom).group(1)
        pages[name] = dict(re.findall(r'data-(\w+)="([^"]*)"', root))
    assert pages["start"]["frame"] == "0" and pages["end"]["frame"] == "29"
    moved = abs(float(pages["end"]["ey"]) - float(pages["start"]["ey"]))
    moved += abs(float(pages["end"]["ex"]) - float(pages["start"]["ex"]))
    assert moved > 5.0  # pixels: the end-effector is drawn elsewhere at the end of the run
