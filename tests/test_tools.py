"""The project's own tools keep pointing at the code they check."""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_every_mutant_targets_one_line_of_the_present_source():
    # a mutant whose text the code no longer contains would stop the mutation check at that
    # mutant (and the README's table would describe code that is gone)
    path = ROOT / "tools" / "mutation_check.py"
    spec = importlib.util.spec_from_file_location("mutation_check", path)
    mc = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mc)
    stale = []
    for m in mc.MUTANTS:
        text = (ROOT / "src/cablerobot" / m.module).read_text()
        if text.count(m.old) != 1:
            stale.append(f"{m.module}: {m.what} ({text.count(m.old)} matches)")
    assert not stale, stale
    assert len(mc.MUTANTS) >= 30
