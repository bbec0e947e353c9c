"""Every Python block of the README runs (CASPR's habit: a documented call that fails is a test
failure, not a user's surprise)."""

import re
from pathlib import Path

import pytest

README = Path(__file__).parent.parent / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def test_the_readme_has_python_blocks():
    assert BLOCKS


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_readme_block_runs(index):
    exec(compile(BLOCKS[index], f"README.md python block {index + 1}", "exec"), {})


def test_importing_the_plots_keeps_the_backend():
    import importlib
    import subprocess
    import sys

    code = ("import matplotlib; matplotlib.use('svg'); import cablerobot.plots; "
            "import matplotlib.pyplot; print(matplotlib.get_backend())")  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "svg"
    importlib.import_module("cablerobot.plots")


def test_reprs_are_short():
    import cablerobot as cr

    sc = cr.load_scenario("sec32-ee-o1")
    r = cr.simulate(sc.with_changes(duration=0.05), warn=False)
    for obj in (sc, sc.robot, r):
        text = repr(obj)
        assert len(text) < 300 and "array" not in text, text
    assert "sec32-ee-o1" in repr(r) and "status='ok'" in repr(r)


def test_result_to_dataframe():
    pd = pytest.importorskip("pandas")
    import cablerobot as cr

    r = cr.simulate(cr.load_scenario("sec31-qz50").with_changes(duration=0.1), warn=False)
    df = r.to_dataframe()
    assert isinstance(df, pd.DataFrame) and len(df) == len(r.t)
    assert df["z"].to_numpy().tolist() == r.X[:, 2].tolist()
    assert list(df.columns[:7]) == ["t", "x", "y", "z", "psi", "theta", "phi"]
