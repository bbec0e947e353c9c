"""Robot description files (TOML) → :class:`~cablerobot.robot.Robot`.

Layout (SI units; see ``data/robots/icasbot.toml`` for a full example)::

    name = "my-robot"
    gravity = [0.0, 0.0, -9.81]          # world frame [m/s²]
    home_pose = [0, 0, 1, 0, 0, 0]        # a pose inside the workspace
    [end_effector]
    mass = 1.0                            # [kg]
    inertia = [[…], […], […]]             # body frame, about the centre [kg m²]
    radius = 0.1                          # enclosing sphere [m]
    [cables]
    anchors = [[x, y, z], …]              # world frame [m], one per cable
    attachments = [[x, y, z], …]          # body frame [m], one per cable
    [drums]                               # each one number for all cables, or n numbers
    radius = 0.015                        # [m]
    inertia = 0.0008                      # [kg m²]
    viscous_friction = 0.01               # [N m s/rad]
    [motors]
    stall_torque = 0.75                   # [N m]
    no_load_speed = 30.0                  # [rad/s]
"""

from .errors import ConfigError
from .presets import resolve
from .robot import Robot
from .tomlfields import Table, read_toml
from .validation import as_array, as_float, per_item


def load_robot(name_or_path):
    """Load a robot from a bundled name (``"icasbot"``) or a TOML file path.

    Raises
    ------
    ConfigError
        Unknown name, unreadable file, missing or unknown field, bad value; the message
        names the file and the field.
    """
    path = resolve(name_or_path, "robots")
    return robot_from_dict(read_toml(path), str(path))


def robot_from_dict(data, where="robot"):
    """Build a :class:`Robot` from a parsed robot table (see the module docstring)."""
    top = Table(data, where)
    ee = top.table("end_effector")
    cables = top.table("cables")
    drums = top.table("drums")
    motors = top.table("motors")
    anchors = as_array(cables.get("anchors"), cables.name("anchors"), (-1, 3))
    n = anchors.shape[0]
    fields = {
        "name": top.string("name", "robot"),
        "description": top.string("description", ""),
        "gravity": as_array(top.get("gravity"), top.name("gravity"), (3,)),
        "home_pose": as_array(top.get("home_pose"), top.name("home_pose"), (6,)),
        "mass": as_float(ee.get("mass"), ee.name("mass"), positive=True),
        "inertia": as_array(ee.get("inertia"), ee.name("inertia"), (3, 3)),
        "ee_radius": as_float(ee.get("radius"), ee.name("radius"), positive=True),
        "anchors": anchors,
        "attachments": as_array(cables.get("attachments"), cables.name("attachments"), (-1, 3)),
        "drum_radius": per_item(drums.get("radius"), drums.name("radius"), n, positive=True),
        "drum_inertia": per_item(drums.get("inertia"), drums.name("inertia"), n, nonnegative=True),
        "viscous_friction": per_item(
            drums.get("viscous_friction"), drums.name("viscous_friction"), n, nonnegative=True
        ),
        "stall_torque": per_item(
            motors.get("stall_torque"), motors.name("stall_torque"), n, positive=True
        ),
        "no_load_speed": per_item(
            motors.get("no_load_speed"), motors.name("no_load_speed"), n, positive=True
        ),
    }
    for t in (top, ee, cables, drums, motors):
        t.finish()
    try:
        return Robot(**fields)
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from exc
