"""Sweeps from spec files: checks, engines that agree bit for bit, interruption and resume."""

import os
import re
import signal
import subprocess
import sys
import time
from importlib.resources import files
from pathlib import Path

import pytest

from cablerobot.cli import main
from cablerobot.engine import DaskEngine, LocalEngine, get_engine
from cablerobot.errors import ConfigError
from cablerobot.sweep import run_sweep
from cablerobot.sweep_spec import load_spec

SPEC = """
base = "sec31-qz50"
metrics = ["final_position_error_norm", "peak_torque_share", "min_tension", "verdict_ok"]

[grid]
payload = [1.0, 2.0]
duration = [{duration}]

[random]
n = {n}
seed = 3
q_vel = {{uniform = [0.5, 2.0]}}
goal = {{normal = [[0, 0, 0.1, 0, 0, 0], [0.01, 0.01, 0.01, 0, 0, 0]]}}
"""


def _spec(tmp_path, duration=0.3, n=2, name="s.toml"):
    p = tmp_path / name
    p.write_text(SPEC.format(duration=duration, n=n))
    return p


@pytest.mark.parametrize(
    "text, field",
    [
        ('base = "sec31-qz50"\n[grid]\npaylod = [1.0]\n', "'paylod' (did you mean 'payload'?)"),
        ('base = "sec31-qz50"\n[grid]\npayload = []\n', "grid.payload: empty grid"),
        ('base = "sec31-qz50"\n[grid]\npayload = ["1.0"]\n', "grid.payload[0]: expected numbers"),
        ('base = "sec31-qz50"\n[grid]\npayload = [true]\n', "grid.payload[0]: expected numbers"),
        ('base = "sec31-qz50"\n[grid]\ngoal = [[0, 0, 0.1]]\n', "grid.goal[0]: expected 6 numbers"),
        ('base = "sec31-qz50"\n', "nothing to vary"),
        ('base = "sec31-qz50"\nmetrics = ["final_eror"]\n[grid]\npayload = [1.0]\n',
         "'final_eror' (did you mean"),
        ('base = "sec31-qz50"\n[random]\nn = 0\npayload = {uniform = [0, 1]}\n', "random.n"),
        ('base = "sec31-qz50"\n[random]\nn = 2\npayload = {uniform = [1, 0]}\n', "hi < lo"),
        ('base = "sec31-qz50"\n[random]\nn = 2\npayload = {gauss = [1, 0]}\n', "unknown draw"),
        ('[grid]\npayload = [1.0]\n', "base:"),
        ('base = "sec31-qz5O"\n[grid]\npayload = [1.0]\n', "base: 'sec31-qz5O' is neither"),
        ('base = "no/such.toml"\n[grid]\npayload = [1.0]\n', "such.toml not found"),
        ('base = "sec31-qz50"\nextra = 1\n[grid]\npayload = [1.0]\n', "unknown field(s) 'extra'"),
        # the base cannot take the field whatever its value: refused at load, not run
        ('base = "sec31-qz50"\n[grid]\nobstacle_radius = [0.05]\n', "has no obstacle"),
    ],
)  # fmt: skip
def test_a_malformed_spec_names_the_file_and_the_field(tmp_path, text, field):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(ConfigError) as e:
        load_spec(p)
    assert str(p) in str(e.value) and field in str(e.value)


def test_the_spec_makes_every_grid_point_with_every_draw(tmp_path):
    spec = load_spec(_spec(tmp_path, n=3))
    assert len(spec.runs) == 2 * 1 * 3
    assert [r["payload"] for r in spec.runs] == [1.0] * 3 + [2.0] * 3
    assert len({r["q_vel"][0] for r in spec.runs}) == 6  # drawn, one value per run …
    assert all(len(set(r["q_vel"])) == 1 for r in spec.runs)  # … for every DOF
    again = load_spec(_spec(tmp_path, n=3, name="t.toml"))
    assert again.digest == spec.digest  # seeded: the same runs


def test_a_sweep_on_a_dask_local_cluster_gives_the_local_pools_table(tmp_path):
    spec = load_spec(_spec(tmp_path))
    run_sweep(spec, tmp_path / "local", engine=LocalEngine(2), progress=False)
    with DaskEngine(n_workers=2) as eng:
        run_sweep(spec, tmp_path / "dask", engine=eng, progress=False)
    a = (tmp_path / "local" / "sweep.csv").read_text()
    b = (tmp_path / "dask" / "sweep.csv").read_text()
    assert a == b and a.count("\n") == 1 + len(spec.runs)


def test_killing_a_sweep_half_way_and_resuming_gives_the_uninterrupted_table(tmp_path):
    # 8 runs of 20 s (about 0.1 s each to compute): long enough against the 10 ms polling
    # that the kill lands mid-sweep (with 1 s runs a fast machine finished all eight first)
    spec_path = _spec(tmp_path, duration=20.0, n=4)
    whole = tmp_path / "whole"
    assert main(["sweep", str(spec_path), "--out", str(whole), "--workers", "1",
                 "--no-progress", "--no-figures"]) == 0  # fmt: skip
    part = tmp_path / "part"
    cmd = [sys.executable, "-m", "cablerobot", "sweep", str(spec_path), "--out", str(part),
           "--workers", "1", "--no-progress", "--no-figures"]  # fmt: skip
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    ckpt = part / "sweep.checkpoint.csv"
    deadline = time.time() + 300
    while time.time() < deadline:
        if ckpt.exists() and ckpt.read_text().count("\n") >= 4:  # header and 3 runs
            break
        time.sleep(0.01)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    done = ckpt.read_text().count("\n") - 1
    assert 3 <= done < 8 and not (part / "sweep.csv").exists()
    # without --resume the checkpoint is not thrown away
    assert main(["sweep", str(spec_path), "--out", str(part), "--no-progress"]) == 2
    assert main(["sweep", str(spec_path), "--out", str(part), "--workers", "1", "--resume",
                 "--no-progress", "--no-figures"]) == 0  # fmt: skip
    assert (part / "sweep.csv").read_text() == (whole / "sweep.csv").read_text()
    assert not ckpt.exists()


def test_resume_refuses_another_specs_checkpoint(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    (out / "sweep.checkpoint.csv").write_text("run\n")
    with pytest.raises(ConfigError, match="another spec"):
        run_sweep(load_spec(_spec(tmp_path)), out, resume=True, progress=False)


def test_an_unreachable_scheduler_fails_fast_naming_its_address(capsys):
    t0 = time.perf_counter()
    with pytest.raises(ConfigError, match=re.escape("tcp://127.0.0.1:9")):
        get_engine("local", scheduler="tcp://127.0.0.1:9")
    assert time.perf_counter() - t0 < 15.0
    assert main(["campaign", "--runs", "1", "--scheduler", "tcp://127.0.0.1:9"]) == 2
    assert "tcp://127.0.0.1:9" in capsys.readouterr().err


def test_every_bulk_study_takes_an_engine():
    import inspect

    from cablerobot.campaign import run_campaign
    from cablerobot.dlcc import dlcc, optimize_gains
    from cablerobot.workspace import dlcc_map, wrench_feasible_workspace

    for fn in (run_campaign, dlcc, optimize_gains, dlcc_map, wrench_feasible_workspace,
               run_sweep):  # fmt: skip
        assert "engine" in inspect.signature(fn).parameters, fn.__name__


def test_weights_on_a_base_without_lqr_are_refused_before_any_run(tmp_path):
    base = tmp_path / "pd.toml"
    text = (files("cablerobot") / "data/scenarios/sec31-qz50.toml").read_text()
    text = text.replace('type = "lqr"', 'type = "pd"\nkp = 50.0\nkd = 10.0')
    base.write_text("\n".join(line for line in text.splitlines()
                              if not line.startswith(("q_pos", "q_vel", "r ="))))  # fmt: skip
    p = tmp_path / "w.toml"
    p.write_text('base = "pd.toml"\n[grid]\nq_vel = [1.0, 2.0]\n')
    with pytest.raises(ConfigError, match=r"w\.toml: q_vel: the base scenario's controller is not"):
        load_spec(p)


def test_a_run_that_cannot_start_is_a_row_with_its_error(tmp_path):
    p = tmp_path / "far.toml"
    p.write_text('base = "sec31-qz50"\n[grid]\nduration = [0.2]\n'
                 "goal = [[0, 0, 0.1, 0, 0, 0], [5, 5, 5, 0, 0, 0]]\n")  # fmt: skip
    rows = run_sweep(load_spec(p), tmp_path / "o", progress=False)
    assert rows[0]["error"] == "" and "Error" in rows[1]["error"]
    assert Path(tmp_path / "o" / "sweep.csv").exists()
