"""An 8-cable robot defined in Python: its static tensions, then a move under the regulator.

Run: ``python examples/02_robot_in_python.py [OUT_DIR]`` (default ``runs/examples/02``).

No file is needed to describe a robot: :class:`cablerobot.Robot` takes the anchors (world
frame), the attachments (platform frame), the platform's mass and inertia, gravity, the drums,
the motors and the cables' tension limits. With more than six cables the controller shares
the wrench among the cables with a tension distribution (here the QP nearest the middle of
the limits). The same robot could be written as a TOML file (``cablerobot new robot FILE``).
"""

import sys
from pathlib import Path

import numpy as np

import cablerobot as cr

out = Path(sys.argv[1] if len(sys.argv) > 1 else "runs/examples/02")
out.mkdir(parents=True, exist_ok=True)

# a 4 m x 3 m x 2 m frame, z up, cables from its eight corners to a 12 cm platform
corners = [[-2.0, 1.5], [2.0, 1.5], [2.0, -1.5], [-2.0, -1.5]]
anchors = [[x, y, 2.0] for x, y in corners] + [[x, y, 0.0] for x, y in corners]
attachments = [[0.04 * np.sign(x), 0.04 * np.sign(y), 0.06] for x, y in corners] + [
    [0.04 * np.sign(x), 0.04 * np.sign(y), -0.06] for x, y in corners
]
robot = cr.Robot(
    anchors=anchors,
    attachments=attachments,
    mass=10.0,
    inertia=np.diag([0.05, 0.05, 0.08]),
    gravity=[0.0, 0.0, -9.81],
    drum_radius=0.02,
    drum_inertia=1e-3,
    viscous_friction=0.01,
    stall_torque=20.0,
    no_load_speed=300.0,
    ee_radius=0.1,
    home_pose=[0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
    t_min=10.0,
    t_max=500.0,
    name="frame-8",
)

home = robot.home_pose
T = robot.static_tensions(home, payload=2.0)
# the tensions hold the weight: S_Jᵀ T = m g along z, and nothing else
wrench = -robot.jacobian(home).T @ T
print("static tensions at home [N]:", np.round(T, 2))
print("their wrench [N, N·m]:", np.round(wrench, 6))
assert np.allclose(wrench, [0, 0, 12.0 * 9.81, 0, 0, 0], atol=1e-6)
assert np.all((T >= robot.t_min - 1e-9) & (T <= robot.t_max + 1e-9))

scenario = cr.Scenario(
    robot=robot,
    start=home,
    goal=[0.3, -0.2, 1.2, 0.0, 0.0, 0.1],
    duration=4.0,
    regulator=cr.LQRSettings(q_pos=50.0, q_vel=1.0, r=0.1),
    payload=2.0,
    name="frame-8-move",
)
result = cr.simulate(scenario)
s = result.summary
print(f"move: final position error {1e3 * s['final_position_error_norm']:.3f} mm, "
      f"tensions in [{s['min_tension']:.1f}, {s['max_tension']:.1f}] N "
      f"(limits [{robot.t_min.min():g}, {robot.t_max.max():g}] N), verdict: "
      f"{result.verdict['text']}")  # fmt: skip
assert s["final_position_error_norm"] < 1e-3
result.plot_tensions(title="frame-8: cable tensions").savefig(out / "tensions.png")
print(f"figure in {out}/")
