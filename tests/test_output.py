"""Output files: atomic writes, one run per folder, stale files removed, figures returned."""

import json
import subprocess
import sys
import textwrap

import matplotlib
import numpy as np
import pytest

import cablerobot as cr
from cablerobot import compiled_cache, output, plots
from cablerobot.cli import main
from cablerobot.errors import ConfigError
from cablerobot.output import OutputFolder, write_atomic


@pytest.fixture(scope="module")
def short_result():
    sc = cr.load_scenario("sec32-ee-o2").with_changes(duration=0.3)
    return cr.simulate(sc, warn=False)


def test_an_interrupted_write_leaves_the_old_file_whole(tmp_path):
    path = tmp_path / "results.csv"
    path.write_text("old,complete\n")

    def half_then_interrupt(tmp):
        with open(tmp, "w") as fh:
            fh.write("new,")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_atomic(path, half_then_interrupt)
    assert path.read_text() == "old,complete\n"
    assert [p.name for p in tmp_path.iterdir()] == ["results.csv"]  # no temporary left


def test_written_files_get_the_usual_permissions(tmp_path):
    output.write_text(tmp_path / "a.txt", "x")
    assert (tmp_path / "a.txt").stat().st_mode & 0o777 == 0o666 & ~output._UMASK


def test_ctrl_c_while_simulate_writes_leaves_no_file_that_looks_complete(
    tmp_path, monkeypatch, capsys
):
    out = tmp_path / "run"
    assert main(["simulate", "sec31-qz50", "--out", str(out), "--no-figures"]) in (0, 1)
    before = (out / "results.csv").read_bytes()

    real = np.savetxt

    def interrupted(fname, X, **kw):
        real(fname, X[:10], **kw)  # part of the table reaches the disk, then Ctrl-C
        raise KeyboardInterrupt

    monkeypatch.setattr(output.np, "savetxt", interrupted)
    with pytest.raises(KeyboardInterrupt):
        main(["simulate", "sec31-qz5", "--out", str(out), "--no-figures"])
    # the previous run's files were cleared when the new run took the folder, and the
    # interrupted table never appeared under its name
    assert not (out / "results.csv").exists() or (out / "results.csv").read_bytes() == before
    assert not any(p.suffix == ".part" for p in out.iterdir())
    # the folder's lock was released: the next run goes ahead
    monkeypatch.setattr(output.np, "savetxt", real)
    assert main(["simulate", "sec31-qz5", "--out", str(out), "--no-figures"]) in (0, 1)
    assert json.loads((out / "summary.json").read_text())["scenario"] == "sec31-qz5"


def test_a_second_run_into_a_busy_folder_is_refused(tmp_path, capsys):
    held = OutputFolder(tmp_path / "run")
    try:
        code = main(["simulate", "sec31-qz50", "--out", str(tmp_path / "run"), "--no-figures"])
    finally:
        held.close()
    assert code == 2
    assert "being written by another cablerobot run" in capsys.readouterr().err
    assert not (tmp_path / "run" / "results.csv").exists()


def test_concurrent_processes_never_mix_their_files(tmp_path):
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "cablerobot", "simulate", "--out", str(out), "--no-figures"]
    procs = [subprocess.Popen([*cmd, name], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True) for name in ("sec31-qz50", "sec31-qz5")]  # fmt: skip
    codes = [p.wait(timeout=600) for p in procs]
    errs = [p.stderr.read() for p in procs]
    for p in procs:
        p.stdout.close()
        p.stderr.close()
    # either one was refused (exit 2, saying why) or they ran one after the other; in both
    # cases the summary and the table on disk come from the same run
    for code, err in zip(codes, errs, strict=True):
        assert code in (0, 1) or (code == 2 and "another cablerobot run" in err), err
    s = json.loads((out / "summary.json").read_text())
    last = np.loadtxt(out / "results.csv", delimiter=",", skiprows=1)[-1]
    np.testing.assert_allclose(last[1:7], s["final_pose"], rtol=1e-8, atol=1e-12)


def test_a_reused_folder_drops_the_last_runs_figures_and_keeps_the_users(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["simulate", "sec32-ee-o2", "--out", str(out)]) in (0, 1)
    assert (out / "fig9_clearance.png").exists()
    (out / "my-notes.txt").write_text("mine")
    assert main(["simulate", "sec31-qz50", "--out", str(out)]) in (0, 1)
    names = {p.name for p in out.iterdir() if not p.name.startswith(".")}
    assert names == {"results.csv", "summary.json", "pose.png", "my-notes.txt",
                     "fig4_motor_torques.png", "fig5_velocity_acceleration.png"}  # fmt: skip


def test_a_tampered_manifest_cannot_delete_outside_the_folder(tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("keep")
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / OutputFolder.MANIFEST).write_text(f"../victim.txt\n{victim}\n")
    OutputFolder(tmp_path / "run").close()
    assert victim.read_text() == "keep"


def test_an_output_folder_below_a_file_is_bad_input(tmp_path):
    (tmp_path / "f").write_text("")
    with pytest.raises(ConfigError, match="--out"):
        OutputFolder(tmp_path / "f" / "run")


def test_plot_functions_return_figures_without_a_path_and_keep_the_backend(short_result):
    backend = matplotlib.get_backend()
    fig = plots.plot_pose([("run", short_result)], None)
    assert isinstance(fig, matplotlib.figure.Figure) and len(fig.axes) == 6
    assert matplotlib.get_backend() == backend


def test_result_plots_draw_on_a_given_axes_or_a_new_figure(short_result):
    from matplotlib.figure import Figure

    fig = Figure()
    ax = fig.add_subplot()
    assert short_result.plot_tensions(ax=ax) is fig
    assert len(ax.lines) == short_result.tensions.shape[1]
    new = short_result.plot_clearance()
    assert isinstance(new, Figure) and new is not fig
    # one solid and one dotted line per obstacle, plus the contact line
    assert len(new.axes[0].lines) == 2 * short_result.avoidance["ee_clearance"].shape[1] + 1
    pose = short_result.plot_pose(part="orientation", goal=np.zeros(6))
    ydata = pose.axes[0].lines[0].get_ydata()
    np.testing.assert_array_equal(ydata, short_result.X[:, 3])
    with pytest.raises(ValueError, match="part"):
        short_result.plot_pose(part="velocity")


def test_plot_clearance_without_obstacles_says_so():
    r = cr.simulate(cr.load_scenario("sec31-qz50").with_changes(duration=0.05), warn=False)
    with pytest.raises(ValueError, match="no obstacles"):
        r.plot_clearance()


def test_a_corrupt_numba_cache_is_cleared_and_the_call_repeated(tmp_path):
    """A real numba cache file, truncated: the next process's call fails in numba's cache
    loader; ``recovering`` recognises it, clears the files and calls again."""
    mod = tmp_path / "tiny_jit.py"
    mod.write_text(
        textwrap.dedent("""
        from numba import njit

        @njit(cache=True)
        def twice(x):
            return 2.0 * x
    """)
    )
    run = lambda code: subprocess.run(  # noqa: E731
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=300
    )
    assert run("import tiny_jit; print(tiny_jit.twice(1.5))").stdout.strip() == "3.0"
    data = [p for p in compiled_cache.cache_files(tmp_path) if p.suffix == ".nbc"]
    assert data
    for p in data:
        p.write_bytes(p.read_bytes()[:20])
    probe = textwrap.dedent(f"""
        import functools, tiny_jit
        from cablerobot import compiled_cache as cc
        cc.cache_files = functools.partial(cc.cache_files, {str(tmp_path)!r})
        try:
            tiny_jit.twice(1.0)
        except Exception as exc:
            print("cache error" if cc.is_cache_error(exc) else "other error")
        import importlib, sys
        del sys.modules["tiny_jit"]
        fresh = importlib.import_module("tiny_jit")
        print(cc.recovering(fresh.twice)(2.0))
    """)
    r = run(probe)
    assert r.stdout.split() == ["cache", "error", "4.0"], r.stderr
    assert "unreadable" in r.stderr


def test_is_cache_error_is_false_for_ordinary_errors():
    try:
        raise ValueError("x")
    except ValueError as exc:
        assert not compiled_cache.is_cache_error(exc)
