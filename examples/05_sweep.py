"""A parameter study from Python: payload × vertical weight, one table row per run.

Run: ``python examples/05_sweep.py [OUT_DIR]`` (default ``runs/examples/05``).

A sweep is a base scenario, the fields to vary and the metrics to keep, written as a small
TOML spec (``docs/sweep-file.md``); ``cablerobot sweep SPEC.toml`` runs one from the command
line. Here the script writes the spec, runs it on this machine's processes (or, unchanged, on a
Dask cluster: pass a :class:`cablerobot.engine.DaskEngine`) and reads the table back.
"""

import csv
import sys
from pathlib import Path

from cablerobot.engine import LocalEngine
from cablerobot.sweep import run_sweep
from cablerobot.sweep_spec import load_spec

out = Path(sys.argv[1] if len(sys.argv) > 1 else "runs/examples/05")
out.mkdir(parents=True, exist_ok=True)
spec_file = out / "study.toml"
spec_file.write_text("""\
base = "sec41-optimized"  # its controller's model follows the payload: a known load
metrics = ["final_position_error_norm", "peak_torque", "verdict_ok"]

[grid]
payload = [0.0, 1.5, 3.0]
q_pos = [[1, 1, 5, 1, 1, 1], [1, 1, 50, 1, 1, 1]]
""")
engine = LocalEngine(2)
try:
    rows = run_sweep(load_spec(spec_file), out / "sweep", engine=engine, progress=False)
finally:
    engine.close()
print(f"{len(rows)} runs; table in {out}/sweep/sweep.csv")
with open(out / "sweep" / "sweep.csv", newline="") as fh:
    table = list(csv.DictReader(fh))
for r in table:
    print(f"payload {float(r['payload']):.1f} kg, q_z {float(r['q_pos_3']):4.0f}: "
          f"final error {1e3 * float(r['final_position_error_norm']):6.3f} mm, "
          f"peak torque {float(r['peak_torque']):.3f} N·m, verdict ok: "
          f"{r['verdict_ok']}")  # fmt: skip
assert len(table) == 6 and not any(r["error"] for r in table)
# at either weight, a heavier payload asks more torque of the motors
for qz in ("5.0", "50.0"):
    torque = [float(r["peak_torque"]) for r in table if r["q_pos_3"] == qz]
    assert torque == sorted(torque), (qz, torque)
