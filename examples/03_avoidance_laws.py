"""One moving obstacle, three avoidance laws: the paper's, the guarded law, the barrier filter.

Run: ``python examples/03_avoidance_laws.py [OUT_DIR]`` (default ``runs/examples/03``).

The bundled scenario ``sec33-moving`` sends a sphere across ICaSbot's path (Eq. (22)). The
same scene is run without avoidance, and under each law (``AvoidanceSettings.law``): the
paper's Eq. (8)–(17) as printed, the guarded law, and the barrier-function safety filter
(``"cbf"``). Each run prints its least clearance of the end-effector sphere and of the cables.
"""

import dataclasses
import sys
from pathlib import Path

import cablerobot as cr

out = Path(sys.argv[1] if len(sys.argv) > 1 else "runs/examples/03")
out.mkdir(parents=True, exist_ok=True)

scene = cr.load_scenario("sec33-moving")
runs = {"no avoidance": cr.simulate(scene, avoidance=False, warn=False)}
for law in ("paper", "guarded", "cbf"):
    settings = dataclasses.replace(scene.avoidance, law=law)
    runs[law] = cr.simulate(scene.with_changes(avoidance=settings), warn=False)

for name, result in runs.items():
    o = result.summary["obstacles"]
    print(f"{name:13s} least clearance: end-effector {100 * o['min_ee_clearance']:+.2f} cm, "
          f"cables {100 * o['min_cable_clearance']:+.2f} cm; "
          f"{'COLLISION' if o['collided'] else 'no collision'}; final position error "
          f"{1e3 * result.summary['final_position_error_norm']:.1f} mm")  # fmt: skip
    result.plot_clearance(title=name).savefig(out / f"clearance_{name.replace(' ', '_')}.png")

# every law keeps the parts further from the obstacle than no avoidance does in this scene
plain = runs["no avoidance"].summary["obstacles"]["min_clearance"]
for law in ("paper", "guarded", "cbf"):
    assert runs[law].summary["obstacles"]["min_clearance"] > plain, law
print(f"figures in {out}/")
