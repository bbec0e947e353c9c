"""Every script in examples/ runs and makes what it says (CASPR's habit: an example that no
longer runs is a test failure). Each script checks its own claims with asserts; these tests
check that it ends cleanly and writes its files."""

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).parent.parent / "examples"
#: what each script writes into its output folder
WRITES = {
    "01_regulate_icasbot.py": ["sec31-qz5_pose.png", "sec31-qz50_torques.png"],
    "02_robot_in_python.py": ["tensions.png"],
    "03_avoidance_laws.py": ["clearance_no_avoidance.png", "clearance_cbf.png"],
    "04_dlcc.py": ["dlcc.json"],
    "05_sweep.py": ["study.toml", "sweep/sweep.csv"],
}


@pytest.fixture(scope="module", autouse=True)
def compiled_core():
    """The closed loop compiled (or loaded) in this process first, so that the scripts, which
    run in processes of their own, load it from the cache instead of each compiling it anew
    (minutes on a fresh machine, while the test workers compile it too)."""
    import cablerobot as cr

    cr.simulate(cr.load_scenario("sec33-moving").with_changes(duration=0.01), warn=False)


def test_every_example_is_listed_here_and_in_its_readme():
    scripts = sorted(p.name for p in EXAMPLES.glob("*.py"))
    assert scripts == sorted(WRITES)
    index = (EXAMPLES / "README.md").read_text()
    assert all(f"`{name}`" in index for name in scripts)


@pytest.mark.parametrize("name", sorted(WRITES))
def test_example_runs_and_writes_its_files(name, tmp_path):
    out = tmp_path / "out"
    run = subprocess.run([sys.executable, str(EXAMPLES / name), str(out)], capture_output=True,
                         text=True, timeout=600)  # fmt: skip
    assert run.returncode == 0, run.stderr[-2000:]
    for file in WRITES[name]:
        assert (out / file).is_file(), file
