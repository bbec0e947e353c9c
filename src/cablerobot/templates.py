"""Commented templates of robot and scenario files (``cablerobot new robot|scenario FILE``).

Each template is a working file (it loads as it is) whose comments give every key's unit and
meaning; ``docs/robot-file.md`` and ``docs/scenario-file.md`` are the full reference.
"""

ROBOT = """# A cable robot (cablerobot robot file; reference: docs/robot-file.md). SI units.
name = "my-robot"
description = "an 8-cable fully constrained robot (edit me)"
gravity = [0.0, 0.0, -9.81]            # world frame [m/s^2]: here z points up
home_pose = [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]   # a pose inside the workspace [m, rad]

[end_effector]
mass = 25.0                            # [kg], payloads are given per scenario
# inertia about the centre of mass, body frame [kg m^2]
inertia = [[14.0, 0.0, 0.0], [0.0, 14.0, 0.0], [0.0, 0.0, 14.0]]
radius = 0.09                          # sphere enclosing the end-effector [m]
com = [0.0, 0.0, 0.0]                  # centre of mass in the attachments' frame [m]

[cables]                               # one row per cable
anchors = [                            # fixed cable exits, world frame [m]
    [-2.0, 1.5, 2.0], [2.0, 1.5, 2.0], [2.0, -1.5, 2.0], [-2.0, -1.5, 2.0],
    [-2.0, 1.5, 0.0], [2.0, 1.5, 0.0], [2.0, -1.5, 0.0], [-2.0, -1.5, 0.0],
]
attachments = [                        # platform points, platform frame [m]
    [-0.06, 0.06, 0.0], [0.06, 0.06, 0.0], [0.06, -0.06, 0.0], [-0.06, -0.06, 0.0],
    [-0.06, 0.06, 0.0], [0.06, 0.06, 0.0], [0.06, -0.06, 0.0], [-0.06, -0.06, 0.0],
]
t_min = 0.0                            # lowest tension [N], one number or one per cable
t_max = 720.0                          # highest tension [N] (inf: no limit)
# t_ref = 50.0                         # the tension distribution's reference [N] (default:
                                       # the middle of the limits), more than six cables

[drums]                                # one number for all cables, or one per cable
radius = 0.025                         # [m]
inertia = 0.002                        # drum and rotor about the drum axis [kg m^2]
viscous_friction = 0.02                # [N m s/rad]

[motors]                               # the DC-motor line -ts(1 + w/wn) <= tau <= ts(1 - w/wn)
stall_torque = 36.0                    # ts [N m]
no_load_speed = 200.0                  # wn [rad/s]
"""

SCENARIO = """# A regulation run (cablerobot scenario file; docs/scenario-file.md). SI units.
name = "my-scenario"
title = "ICaSbot: a short move with a known load (edit me)"
robot = "icasbot"                      # bundled name, or a robot file relative to this one

[motion]
start = [0.05, 0.0, 0.45, 0.0, 0.0, 0.0]   # pose at rest [x, y, z, psi, theta, phi] (m, rad)
goal = [0.0, 0.0, 0.3, 0.0, 0.0, 0.0]      # set point
duration = 10.0                        # [s]
dt = 0.001                             # RK4 step [s]

[payload]
plant = 1.0                            # carried [kg]
model = 1.0                            # assumed by the controller [kg]

[controller]
type = "lqr"                           # LQR on the linearised error system (Eq. 3-5)
q_pos = [1.0, 1.0, 50.0, 1.0, 1.0, 1.0]   # one number or six
q_vel = 1.0
r = [1.0, 1.0, 0.1, 1.0, 1.0, 1.0]
tension_distribution = "auto"          # exact for 6 cables, "qp" or "closed-form" for more

[simulation]
plant = "tension"                      # or "motor"

# [[obstacle]]                         # spheres, any number
# radius = 0.025
# center = [0.03, 0.0, 0.38]
# velocity = [0.0, 0.0, 0.0]
#
# [avoidance]                          # the adaptive avoidance controller (Eq. 8-17)
# safety_radius = 0.2
# alpha = 1.0
# q_pos = 10.0
# law = "guarded"                      # or "paper", or "cbf" (barrier-function filter)
"""

TEMPLATES = {"robot": ROBOT, "scenario": SCENARIO}
