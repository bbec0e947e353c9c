import json
import subprocess
import sys

import numpy as np
import pytest

from cablerobot.cli import main


def test_simulate_writes_results_summary_and_figures(tmp_path, capsys):
    # completed, but it ends 4.2 cm from its goal (the payload sag of Section 3.1): exit 1
    assert main(["simulate", "sec31-qz5", "--out", str(tmp_path)]) == 1
    printed = capsys.readouterr().out
    assert "final pose" in printed and "peak torque" in printed
    last = printed.strip().splitlines()[-1]
    assert (
        last
        == "verdict       FAILED: accuracy at t = 10.000 s: final error 41.6 mm > R_e = 10.0 mm"
    )
    header = (tmp_path / "results.csv").read_text().splitlines()[0].split(",")
    pose = ["x", "y", "z", "psi", "theta", "phi"]
    expected = ["t", *pose, *("d" + c for c in pose)]
    for p in ("T", "tau", "omega"):
        expected += [f"{p}{i}" for i in range(1, 7)]
    assert header[: len(expected)] == expected
    data = np.loadtxt(tmp_path / "results.csv", delimiter=",", skiprows=1)
    assert data.shape == (10001, len(header))
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key in ("final_pose", "final_error_norm", "peak_torque", "peak_torque_share",
                "min_tension", "slack", "status"):  # fmt: skip
        assert key in summary
    np.testing.assert_allclose(summary["final_pose"], data[-1, 1:7], atol=1e-8)
    for png in ("pose.png", "fig4_motor_torques.png", "fig5_velocity_acceleration.png"):
        assert (tmp_path / png).stat().st_size > 10_000


def test_scenarios_lists_bundled(capsys):
    assert main(["scenarios"]) == 0
    out = capsys.readouterr().out
    assert "sec31-qz50" in out and "sec31-qz5" in out


def test_errors_exit_2_with_message(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(
        'robot = "icasbot"\n[controller]\nq_pos = 1\n[motion]\nstart = [0,0,0.3,0,0,0]\n'
    )
    assert main(["simulate", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "motion.goal: required field is missing" in capsys.readouterr().err


@pytest.mark.parametrize("cmd", [[], ["simulate"], ["scenarios"]])
def test_help_on_every_command(cmd):
    out = subprocess.run(
        [sys.executable, "-m", "cablerobot", *cmd, "--help"], capture_output=True, text=True
    )
    assert out.returncode == 0 and "usage: cablerobot" in out.stdout


def test_a_closed_pipe_is_not_a_traceback():
    out = subprocess.run(
        f"{sys.executable} -m cablerobot scenarios | head -n 1", shell=True, capture_output=True,
        text=True, timeout=300,
    )  # fmt: skip
    assert out.stdout.count("\n") == 1
    assert "Traceback" not in out.stderr and "BrokenPipe" not in out.stderr


def test_internal_errors_have_their_own_exit_code(monkeypatch, capsys):
    import cablerobot.cli as cli

    def boom(args):
        raise RuntimeError("deliberate")

    monkeypatch.setattr(cli, "_cmd_robots", boom)
    parser = cli.build_parser
    monkeypatch.setattr(cli, "build_parser", lambda: _with(parser(), boom))
    assert cli.main(["robots"]) == cli.EXIT_INTERNAL
    assert "internal error" in capsys.readouterr().err
    assert cli.main(["simulate", "no-such-scenario"]) == cli.EXIT_BAD_INPUT


def _with(parser, func):
    """The parser with the ``robots`` command bound to ``func``."""
    for action in parser._subparsers._group_actions:
        action.choices["robots"].set_defaults(func=func)
    return parser


@pytest.mark.parametrize(
    "argv",
    [
        ["campaign", "--runs", "0"],
        ["campaign", "--runs", "-5"],
        ["campaign", "--workers", "0", "--runs", "2"],
        ["dlcc", "sec41-table4", "--accuracy", "0"],
        ["dlcc", "sec41-table4", "--step", "-1"],
    ],
)
def test_bad_numeric_options_are_bad_input(argv, capsys):
    assert main(argv) == 2
    assert "error:" in capsys.readouterr().err


def test_optimize_honours_the_search_options(tmp_path, capsys):
    out = tmp_path / "d"
    argv = ["dlcc", "sec41-optimized", "--optimize", "--max-payload", "1.0", "--step", "0.5",
            "--search-resolution", "0.25", "--resolution", "0.25", "--out", str(out),
            "--no-figures"]  # fmt: skip
    assert main(argv) == 0
    err = capsys.readouterr().err
    data = json.loads((out / "dlcc.json").read_text())
    # every candidate searched within the ceiling, which binds here: the warning says so
    assert all(row["dlcc"] <= 1.0 for row in data["gain_search"])
    assert "search ceiling" in err
    assert isinstance(data["optimized_controller"]["q_pos"][0], float)
    import cablerobot as cr

    again = cr.load_scenario(out / "optimized-scenario.toml")
    assert again.regulator.q_pos.tolist() == data["optimized_controller"]["q_pos"]


def test_a_cold_cache_gets_a_one_line_notice(monkeypatch, tmp_path, capsys):
    import cablerobot.cli as cli
    from cablerobot.core.integrator import run_closed_loop_into

    cache_file = run_closed_loop_into._cache._cache_file
    monkeypatch.setattr(cache_file, "_index_path", str(tmp_path / "missing.nbi"))
    cli._compile_notice()
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "compiling the numerical core" in err
    monkeypatch.setattr(cache_file, "_index_path", str(tmp_path))  # exists: no notice
    cli._compile_notice()
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("kind", ["robot", "scenario"])
def test_new_writes_a_template_that_loads(kind, tmp_path):
    import cablerobot as cr

    path = tmp_path / f"my-{kind}.toml"
    assert main(["new", kind, str(path)]) == 0
    loaded = cr.load_robot(path) if kind == "robot" else cr.load_scenario(path)
    assert loaded.name.startswith("my-")
    assert main(["new", kind, str(path)]) == 2  # no silent overwrite
    assert main(["new", kind, str(path), "--force"]) == 0
