"""Robot description files (TOML) → :class:`~cablerobot.robot.Robot`.

Layout (SI units; see ``data/robots/icasbot.toml`` for a full example)::

    name = "my-robot"
    gravity = [0.0, 0.0, -9.81]          # world frame [m/s²]
    home_pose = [0, 0, 1, 0, 0, 0]        # a pose inside the workspace
    [end_effector]
    mass = 1.0                            # [kg]
    inertia = [[…], […], […]]             # body frame, about the centre [kg m²]
    radius = 0.1                          # enclosing sphere [m]
    com = [0, 0, 0]                       # centre of mass in the attachments' frame [m], optional
    [cables]
    anchors = [[x, y, z], …]              # world frame [m], one per cable
    attachments = [[x, y, z], …]          # platform frame [m], one per cable
    t_min = 0.0                           # lowest tension [N], one or n numbers, optional
    t_max = inf                           # highest tension [N], one or n numbers, optional
    t_ref = 20.0                          # tension distribution's reference [N], optional
    [drums]                               # each one number for all cables, or n numbers
    radius = 0.015                        # [m]
    inertia = 0.0008                      # [kg m²]
    viscous_friction = 0.01               # [N m s/rad]
    [motors]
    stall_torque = 0.75                   # [N m]
    no_load_speed = 30.0                  # [rad/s]

With ``com`` given, the attachments are moved to the centre of mass (the frame every pose
``X`` refers to; axes parallel to the platform frame), and the robot keeps ``com`` as
:attr:`~cablerobot.robot.Robot.com_offset`. The file reference is ``docs/robot-file.md``.
"""

from __future__ import annotations

import os

import numpy as np

from .caspr_file import is_caspr, load_caspr
from .errors import ConfigError
from .presets import check_name_or_path, resolve
from .robot import Robot
from .tomlfields import Table, read_toml
from .validation import as_array, as_float, per_item


def load_robot(name_or_path: str | os.PathLike) -> Robot:
    """Load a robot from a bundled name (``"icasbot"``), a TOML file, or a CASPR model.

    A CASPR model is named by its ``*_bodies.xml`` or ``*_cables.xml`` file or by the folder
    holding both (see :mod:`cablerobot.caspr_file` for how its frames map to cablerobot's).

    Raises
    ------
    ConfigError
        Unknown name, unreadable file, missing or unknown field, bad value; the message
        names the file and the field.
    """
    check_name_or_path(name_or_path, "robot")  # before the CASPR test reads it as a path
    if is_caspr(name_or_path):
        return load_caspr(name_or_path)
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
    com = as_array(ee.get("com", [0.0, 0.0, 0.0]), ee.name("com"), (3,))
    attachments = as_array(cables.get("attachments"), cables.name("attachments"), (-1, 3))
    fields = {
        "name": top.string("name", "robot"),
        "description": top.string("description", ""),
        "gravity": as_array(top.get("gravity"), top.name("gravity"), (3,)),
        "home_pose": as_array(top.get("home_pose"), top.name("home_pose"), (6,)),
        "mass": as_float(ee.get("mass"), ee.name("mass"), positive=True),
        "inertia": as_array(ee.get("inertia"), ee.name("inertia"), (3, 3)),
        "ee_radius": as_float(ee.get("radius"), ee.name("radius"), positive=True),
        "anchors": anchors,
        "attachments": attachments - com,
        "com_offset": com,
        "t_min": _limit(cables, "t_min", 0.0, n),
        "t_max": _limit(cables, "t_max", np.inf, n),
        "t_ref": _limit(cables, "t_ref", None, n),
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


def _limit(table, key, default, n):
    """A tension limit or reference: one number or ``n`` (``inf`` allowed for ``t_max``) [N];
    ``default`` where the key is absent (None: the robot's own default)."""
    value = table.get(key, default)
    if value is None:
        return None
    arr = np.array(value, dtype=object)
    if arr.ndim > 1 or (arr.ndim == 1 and arr.shape[0] != n):
        raise ConfigError(f"{table.name(key)}: expected one number or {n}, got {value!r}")
    items = [value] if arr.ndim == 0 else list(value)
    for x in items:
        if isinstance(x, bool) or not isinstance(x, int | float) or np.isnan(x):
            raise ConfigError(f"{table.name(key)}: expected numbers [N], got {value!r}")
        if x < 0 or (key != "t_max" and not np.isfinite(x)):
            raise ConfigError(f"{table.name(key)}: must be finite and non-negative, got {x!r}")
    return np.full(n, float(items[0])) if arr.ndim == 0 else np.array(items, dtype=float)
