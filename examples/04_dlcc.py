"""The Dynamic Load Carrying Capacity (Section 4) of a move, and what binds it.

Run: ``python examples/04_dlcc.py [OUT_DIR]`` (default ``runs/examples/04``).

The DLCC is the largest payload with which the move keeps the motors within their torque
envelope, its final error within the accuracy bound and every cable taut (and clear of any
obstacle). ``cr.dlcc`` finds it by the paper's incremental search refined by bisection; its
result names the constraint that binds first.
"""

import json
import sys
from pathlib import Path

import cablerobot as cr

out = Path(sys.argv[1] if len(sys.argv) > 1 else "runs/examples/04")
out.mkdir(parents=True, exist_ok=True)

# the Section 4.1 move with the gains of the project's DLCC gain search
scenario = cr.load_scenario("sec41-optimized")
capacity = cr.dlcc(scenario, resolution=0.1, max_payload=6.0, n_workers=1)
print(f"DLCC of {scenario.name}: {capacity.dlcc:.2f} kg, to 0.1 kg; "
      f"binding: {capacity.binding.describe()}")  # fmt: skip
# at the capacity the move keeps every constraint; 0.1 kg more breaks the binding one
held = cr.simulate(scenario.with_changes(payload=capacity.dlcc), warn=False)
broken = cr.simulate(scenario.with_changes(payload=capacity.dlcc + 0.1), warn=False)
print(f"at {capacity.dlcc:.2f} kg: {held.verdict['text']}")
print(f"at {capacity.dlcc + 0.1:.2f} kg: {broken.verdict['text']}")
assert held.verdict["ok"] and not broken.verdict["ok"]
(out / "dlcc.json").write_text(
    json.dumps({"dlcc": capacity.dlcc, "binding": capacity.binding.describe()}, indent=1)
)
print(f"result in {out}/dlcc.json")
