"""Every option of every command, each shown to take effect (cheap settings throughout)."""

import argparse
import json
import re
from pathlib import Path

import numpy as np
import pytest

from cablerobot.cli import build_parser, main
from cablerobot.presets import resolve


@pytest.fixture(scope="module")
def short(tmp_path_factory):
    """sec31-qz50 and sec32-ee-o2 cut to 1 s (files, as a user would pass them)."""
    d = tmp_path_factory.mktemp("scenarios")
    out = {}
    for name in ("sec31-qz50", "sec32-ee-o2", "sec41-optimized"):
        text = resolve(name, "scenarios").read_text()
        text = re.sub(r"duration = [0-9.]+", "duration = 1.0", text)
        (d / f"{name}.toml").write_text(text)
        out[name] = str(d / f"{name}.toml")
    return out


def _summary(folder):
    return json.loads((Path(folder) / "summary.json").read_text())


def test_simulate_out_payload_and_no_figures(short, tmp_path, capsys):
    out = tmp_path / "a"
    main(["simulate", short["sec31-qz50"], "--out", str(out), "--payload", "1.5", "--no-figures"])
    assert _summary(out)["payload"] == 1.5
    assert not list(out.glob("*.png")) and (out / "results.csv").exists()
    main(["simulate", short["sec31-qz50"], "--out", str(tmp_path / "b")])
    assert list((tmp_path / "b").glob("*.png"))


def test_simulate_plant(short, tmp_path, capsys):
    main(["simulate", short["sec31-qz50"], "--out", str(tmp_path / "t"), "--no-figures",
          "--plant", "tension"])  # fmt: skip
    main(["simulate", short["sec31-qz50"], "--out", str(tmp_path / "m"), "--no-figures",
          "--plant", "motor"])  # fmt: skip
    a = np.loadtxt(tmp_path / "t" / "results.csv", delimiter=",", skiprows=1)
    b = np.loadtxt(tmp_path / "m" / "results.csv", delimiter=",", skiprows=1)
    assert a.shape == b.shape and np.abs(a - b).max() > 1e-6  # the plant model changed the run


def test_simulate_no_avoidance(short, tmp_path, capsys):
    main(["simulate", short["sec32-ee-o2"], "--out", str(tmp_path / "on"), "--no-figures"])
    main(["simulate", short["sec32-ee-o2"], "--out", str(tmp_path / "off"), "--no-figures",
          "--no-avoidance"])  # fmt: skip
    assert _summary(tmp_path / "on")["obstacles"]["avoidance"] == "on"
    assert _summary(tmp_path / "off")["obstacles"]["avoidance"] == "off"


def test_dlcc_resolution_ceiling_step_accuracy_and_no_figures(short, tmp_path, capsys):
    out = tmp_path / "d"
    code = main(["dlcc", short["sec41-optimized"], "--out", str(out), "--no-figures",
                 "--resolution", "0.25", "--max-payload", "1.0", "--step", "0.5",
                 "--accuracy", "0.5"])  # fmt: skip
    assert code == 0
    rep = json.loads((out / "dlcc.json").read_text())
    assert rep["resolution"] == 0.25
    payloads = [e["payload"] for e in rep["scan"]]
    assert max(payloads) <= 1.0 + 1e-12  # the ceiling
    np.testing.assert_allclose(np.diff(payloads), 0.5)  # the step
    assert rep["dlcc"] <= 1.0
    assert not list(out.glob("*.png"))
    # a 1 s run cannot settle within 1 cm: with --accuracy 0.01 accuracy binds at once
    tight = tmp_path / "e"
    main(["dlcc", short["sec41-optimized"], "--out", str(tight), "--no-figures",
          "--resolution", "0.25", "--max-payload", "1.0", "--step", "0.5",
          "--accuracy", "0.01"])  # fmt: skip
    rep_t = json.loads((tight / "dlcc.json").read_text())
    assert rep_t["binding_constraint"] == "accuracy"
    assert rep["binding_constraint"] != "accuracy"


def test_workspace_grid_box_orientation_payload_workers(tmp_path, capsys):
    out = tmp_path / "w"
    code = main(["workspace", "icasbot", "--grid", "2", "3", "1", "--box", "-0.1", "0.1",
                 "-0.1", "0.1", "0.3", "0.3", "--orientation", "0.0", "0.0", "0.2",
                 "--payload", "0.5", "--workers", "1", "--out", str(out)])  # fmt: skip
    assert code == 0
    rows = np.genfromtxt(out / "workspace.csv", delimiter=",", names=True)
    assert rows.size == 2 * 3 * 1
    np.testing.assert_allclose(sorted(set(rows["x"])), [-0.1, 0.1])
    np.testing.assert_allclose(sorted(set(rows["y"])), [-0.1, 0.0, 0.1])
    np.testing.assert_allclose(rows["z"], 0.3)
    np.testing.assert_allclose(rows["phi"], 0.2)
    assert "payload 0.5 kg" in capsys.readouterr().out


def test_workspace_one_point_per_axis_is_the_box_middle(tmp_path):
    out = tmp_path / "w"
    code = main(["workspace", "icasbot", "--grid", "1", "1", "2", "--box", "-0.2", "0.1",
                 "0.0", "0.1", "0.3", "0.4", "--workers", "1", "--out", str(out)])  # fmt: skip
    assert code == 0
    rows = np.genfromtxt(out / "workspace.csv", delimiter=",", names=True)
    np.testing.assert_allclose(rows["x"], -0.05)
    np.testing.assert_allclose(rows["y"], 0.05)
    np.testing.assert_allclose(sorted(rows["z"]), [0.3, 0.4])


def test_workspace_dlcc_map_move_resolution_ceiling(short, tmp_path, capsys):
    def dlcc_of(move, resolution):
        out = tmp_path / f"m{move}-{resolution}"
        code = main(["workspace", "icasbot", "--grid", "1", "1", "1", "--box", "0", "0", "0",
                     "0", "0.3", "0.3", "--dlcc-map", short["sec41-optimized"], "--move", "0", "0",
                     str(move), "0", "0", "0", "--resolution", str(resolution),
                     "--max-payload", "1.0", "--workers", "1", "--out", str(out)])  # fmt: skip
        assert code == 0
        m = np.genfromtxt(out / "dlcc_map.csv", delimiter=",", names=True, dtype=None,
                          encoding="utf-8")  # fmt: skip
        return float(m["dlcc"])

    # a 1 mm move settles within R_e in the 1 s run up to the ceiling; a 15 cm one cannot
    small = dlcc_of(0.001, 0.5)
    assert small == pytest.approx(1.0)
    big = dlcc_of(0.15, 0.5)
    assert not big >= 1.0


def test_campaign_runs_seed_law_workers_out(tmp_path, capsys):
    f1, f2, f3 = (tmp_path / f"c{i}.json" for i in range(3))
    main(["campaign", "--runs", "2", "--seed", "3", "--workers", "1", "--out", str(f1)])
    main(["campaign", "--runs", "2", "--seed", "4", "--workers", "1", "--out", str(f2)])
    main(["campaign", "--runs", "2", "--seed", "3", "--law", "paper", "--workers", "1",
          "--out", str(f3)])  # fmt: skip
    s1, s2, s3 = (json.loads(f.read_text()) for f in (f1, f2, f3))
    assert s1["runs"] == 2 and (s1["seed"], s1["law"]) == (3, "guarded")
    assert (s2["seed"], s3["law"]) == (4, "paper")
    assert s1["cases"] != s2["cases"]  # another seed, other cases
    assert s1["cases"] == s3["cases"] and s1["per_case"] != s3["per_case"]  # same cases, other law


def test_engine_dask_gives_the_local_campaign(tmp_path, capsys):
    local, dask = tmp_path / "l.json", tmp_path / "d.json"
    main(["campaign", "--runs", "2", "--workers", "1", "--out", str(local)])
    main(["campaign", "--runs", "2", "--engine", "dask", "--workers", "2", "--out", str(dask)])
    assert json.loads(local.read_text())["per_case"] == json.loads(dask.read_text())["per_case"]


def test_validate_seed_changes_the_random_states(tmp_path, capsys):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    main(["validate", "sec31-qz5", "--states", "2", "--seed", "1", "--out", str(a)])
    main(["validate", "sec31-qz5", "--states", "2", "--seed", "2", "--out", str(b)])
    ja, jb = json.loads(a.read_text()), json.loads(b.read_text())
    assert ja["random_states"] == 2
    assert ja["max_rel_acceleration_diff"] != jb["max_rel_acceleration_diff"]


def test_every_option_of_every_command_is_exercised_here():
    """A new option needs a test in this file (or the listed ones) that shows its effect."""
    p = build_parser()
    sub = next(a for a in p._actions if isinstance(a, argparse._SubParsersAction))
    here = Path(__file__).read_text()
    others = (
        "test_cli.py",
        "test_output.py",
        "test_reproduce.py",
        "test_sweep.py",
        "test_campaign_hard.py",
        "test_campaign_robot.py",
    )
    elsewhere = "".join(Path(__file__).with_name(n).read_text() for n in others)
    missing = []
    for name, sp in sub.choices.items():
        for a in sp._actions:
            for opt in a.option_strings:
                if opt in ("-h", "--help"):
                    continue
                if f'"{opt}"' not in here and f'"{opt}"' not in elsewhere:
                    missing.append(f"{name} {opt}")
    assert not missing, f"options without a test: {missing}"


@pytest.mark.parametrize(
    "argv",
    [
        ["campaign", "--runs", "1", "--seed", "-1"],
        ["campaign", "--kind", "hard", "--runs", "1", "--seed", "-5"],
        ["validate", "sec31-qz5", "--states", "1", "--seed", "-1"],
    ],
)
def test_a_negative_seed_is_a_named_error_not_a_crash(argv, capsys):
    # numpy refuses a negative seed; it reached the user as an internal error
    assert main(argv) != 0
    err = capsys.readouterr().err
    assert "--seed: expected a non-negative integer, got -" in err
    assert "internal error" not in err and "Traceback" not in err
