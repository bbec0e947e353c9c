"""Regulate ICaSbot to a set point (Section 3.1): two vertical weights, their error and torques.

Run: ``python examples/01_regulate_icasbot.py [OUT_DIR]`` (default ``runs/examples/01``).

The bundled scenario ``sec31-qz50`` moves the platform 35 cm up (z points down in ICaSbot's
frame) with a 2 kg payload under the feedback-linearization regulator of Eq. (3)–(7). The
paper's point: a larger weight on the vertical error (``q_z``) ends nearer the goal (the paper
gives about 4 cm for ``q_z = 5`` and 1.1 cm for 50) but asks more of the motors. This script
runs both weights and prints what each gives.
"""

import sys
from pathlib import Path

import cablerobot as cr

out = Path(sys.argv[1] if len(sys.argv) > 1 else "runs/examples/01")
out.mkdir(parents=True, exist_ok=True)

summaries = {}
for name in ("sec31-qz5", "sec31-qz50"):
    scenario = cr.load_scenario(name)
    result = cr.simulate(scenario)
    s = summaries[name] = result.summary
    print(f"{name}: q_z = {scenario.regulator.q_pos[2]:g}, "
          f"final position error {1e3 * s['final_position_error_norm']:.2f} mm, "
          f"peak torque {s['peak_torque']:.3f} N·m "
          f"({100 * s['peak_torque_share']:.0f} % of the motor envelope), "
          f"least tension {s['min_tension']:.2f} N")  # fmt: skip
    assert s["min_tension"] > 0.0  # no cable goes slack on the way
    result.plot_pose(goal=scenario.goal, title=name).savefig(out / f"{name}_pose.png")
    result.plot_torques(title=name).savefig(out / f"{name}_torques.png")

# the paper's trade: the larger vertical weight ends nearer the goal and asks more torque
low, high = summaries["sec31-qz5"], summaries["sec31-qz50"]
assert high["final_position_error_norm"] < low["final_position_error_norm"]
assert high["peak_torque"] > low["peak_torque"]
print(f"figures in {out}/")
