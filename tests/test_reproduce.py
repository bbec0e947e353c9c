import json
import re
import shutil
import subprocess

import pytest

from cablerobot.cli import main
from cablerobot.reproduce import DIFFERS, NOT_COMPARABLE, REPRODUCED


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
        assert r["verdict"] in {REPRODUCED, DIFFERS, NOT_COMPARABLE}
        assert set(r) >= {"quantity", "paper", "value", "difference", "verdict", "note"}
    fp = rows["final point x, y, z (Q_z = 50)"]
    assert fp["verdict"] == REPRODUCED and abs(fp["value"][2] - 0.1132) < 1e-3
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
    assert main(["reproduce", "--out", str(tmp_path), "--only", "sec99"]) == 2
    assert "unknown case" in capsys.readouterr().err
