"""Scenario files (TOML) → :class:`~cablerobot.scenario.Scenario`.

Layout (see ``data/scenarios/`` for the bundled paper cases)::

    name = "sec31-qz50"
    title = "Section 3.1, Table I, Eq. (18)-(19)"
    robot = "icasbot"                     # bundled name, or a path relative to this file
    [motion]
    start = [0.05, 0, 0.45, 0, 0, 0]
    goal = [0, 0, 0.1, 0, 0, 0]
    duration = 10.0                       # [s]
    dt = 0.001                            # RK4 step [s], optional
    control_period = 0.001                # controller hold [s], optional
    [payload]
    plant = 2.0                           # carried [kg]
    model = 2.0                           # assumed by the controller [kg], optional
    model_mass = 1.0                      # end-effector mass assumed by the controller, optional
    [controller]
    type = "lqr"                          # or "pd" with kp, kd
    q_pos = [1, 1, 50, 1, 1, 1]           # one number or six
    q_vel = 1
    r = [1, 1, 0.1, 1, 1, 1]
    tension_distribution = "auto"         # "exact" (6 cables), "qp", "closed-form", optional
    [simulation]
    plant = "tension"                     # or "motor" (drum dynamics driven by torques)
    stop_on_slack = false
    stop_on_collision = false
    [[obstacle]]                          # any number; a sphere that is
    radius = 0.025                        #   [m]
    center = [x, y, z]                    #   static, or with velocity = [vx, vy, vz] (Eq. 22),
    # waypoints = [[t, x, y, z], ...]     #   or moving piecewise-linearly through timed points
    [avoidance]                           # the adaptive avoidance controller (Eq. 8-17)
    enabled = true
    safety_radius = 0.2                   # RR [m]
    alpha = 50.0                          # alpha(d) = alpha * d
    alpha_cable = 50.0                    # optional, default alpha
    alpha_distance = "centre"             # optional: d of alpha(d) from the end-effector's
                                          #   centre (Eq. 9), or "sphere": d - r_ee
    q_pos = 10.0                          # Q_o (one number or six)
    q_vel = 1.0
    r = 1.0                               # R_o
    end_effector = true
    cables = true
    [digital]                             # experiment-like two-rate loop (Section 5), optional
    outer_period = 0.1                    # feedback linearization + LQR + avoidance [s]
    inner_period = 0.01                   # motor loop on the encoders [s]
    bandwidth = 40.0                      # inner loop natural frequency [rad/s]
    [sensors]                             # with [digital]; see cablerobot.digital.SensorSettings
    seed = 0
    camera_noise = 0.001                  # [m]
    encoder_counts = 600                  # per drum revolution
    [hardware]                            # with [digital]; see cablerobot.digital.HardwareSettings
    motor = "dc"                          # or "ideal"
    cables = "elastic"                    # or "rigid"
    backlash = 0.01                       # [rad]
    [paper]                               # the paper's reported values, for comparison only
    final_pose = [...]
"""

from __future__ import annotations

import os
from pathlib import Path

from .digital import DigitalSettings, HardwareSettings, SensorSettings
from .errors import CableRobotError, ConfigError
from .obstacles import ALPHA_DISTANCES, COMMAND_SMOOTHING, AvoidanceSettings, Obstacle
from .presets import resolve
from .regulator import LQRSettings, PDSettings
from .robot_file import load_robot
from .scenario import Scenario
from .tomlfields import Table, read_toml


def load_scenario(name_or_path: str | os.PathLike) -> Scenario:
    """Load a scenario from a bundled name or a TOML file path.

    Raises
    ------
    ConfigError, PoseError, ControllerError
        With the file and field named in the message.
    """
    path = resolve(name_or_path, "scenarios")
    return scenario_from_dict(read_toml(path), str(path), base=path.parent)


def _robot(spec, base):
    candidate = Path(base) / spec
    if spec.endswith(".toml") and candidate.is_file():
        return load_robot(candidate)
    return load_robot(spec)


def regulator_from_table(t):
    """A regulator settings object from a ``[controller]``-like :class:`Table`."""
    kind = t.string("type", "lqr", choices={"lqr", "pd"})
    try:
        if kind == "lqr":
            return LQRSettings(q_pos=t.get("q_pos"), q_vel=t.get("q_vel", 1.0), r=t.get("r", 1.0))
        return PDSettings(kp=t.get("kp"), kd=t.get("kd"))
    except ConfigError as exc:
        raise t.wrap(exc) from exc


def scenario_from_dict(data, where="scenario", base="."):
    """Build a :class:`Scenario` from a parsed scenario table (see the module docstring)."""
    top = Table(data, where)
    try:
        robot = _robot(top.string("robot"), base)
    except CableRobotError as exc:
        raise type(exc)(f"{top.name('robot')}: {exc}") from exc
    motion = top.table("motion")
    payload = top.table("payload", required=False)
    controller = top.table("controller")
    sim = top.table("simulation", required=False)
    paper = top.get("paper", {})
    if not isinstance(paper, dict):
        raise ConfigError(f"{top.name('paper')}: expected a table")
    kwargs = dict(
        robot=robot,
        name=top.string("name", Path(where).stem),
        title=top.string("title", ""),
        description=top.string("description", ""),
        start=motion.get("start"),
        goal=motion.get("goal"),
        duration=motion.get("duration"),
        dt=motion.get("dt", 1e-3),
        control_period=motion.get("control_period", None),
        payload=payload.get("plant", 0.0),
        model_payload=payload.get("model", None),
        model_mass=payload.get("model_mass", None),
        regulator=regulator_from_table(controller),
        tension_distribution=controller.string(
            "tension_distribution", "auto", choices={"auto", "exact", "qp", "closed-form"}
        ),
        plant=sim.string("plant", "tension", choices={"tension", "motor"}),
        stop_on_slack=sim.boolean("stop_on_slack", False),
        stop_on_collision=sim.boolean("stop_on_collision", False),
        paper=paper,
    )
    kwargs["obstacles"] = tuple(_obstacle(t, j) for j, t in enumerate(top.tables("obstacle")))
    kwargs["avoidance"] = _avoidance(top)
    kwargs.update(_digital(top))
    for t in (top, motion, payload, controller, sim):
        t.finish()
    try:
        return Scenario(**kwargs)
    except CableRobotError as exc:
        # the same kind of error (bad field, bad pose, no controller), naming the file
        raise type(exc)(f"{where}: {exc}") from exc


def _obstacle(t, j):
    """One ``[[obstacle]]`` table → :class:`Obstacle`."""
    t.only("name", "radius", "center", "velocity", "t0", "waypoints")
    name = t.string("name", str(j + 1))
    radius = t.get("radius")
    try:
        if t.has("waypoints"):
            if t.has("center"):
                raise ConfigError("give either center (with an optional velocity) or waypoints")
            wp = t.get("waypoints")
            try:
                rows = [[float(v) for v in row] for row in wp]
            except (TypeError, ValueError) as exc:
                raise ConfigError(f"waypoints: expected rows [t, x, y, z], got {wp!r}") from exc
            if not rows or any(len(r) != 4 for r in rows):
                raise ConfigError(f"waypoints: expected rows [t, x, y, z], got {wp!r}")
            times = [r[0] for r in rows]
            ob = Obstacle.path(times, [r[1:] for r in rows], radius, name=name)
        else:
            ob = Obstacle.moving(
                t.get("center"), t.get("velocity", [0.0, 0.0, 0.0]), radius,
                t0=t.get("t0", 0.0), name=name,
            )  # fmt: skip
    except ConfigError as exc:
        raise t.wrap(exc) from exc
    t.finish()
    return ob


def _avoidance(top):
    """The ``[avoidance]`` table → :class:`AvoidanceSettings` (None if absent or disabled)."""
    if not top.has("avoidance"):
        return None
    t = top.table("avoidance")
    t.only(
        "enabled", "safety_radius", "alpha", "alpha_cable", "alpha_distance", "q_pos", "q_vel",
        "r", "end_effector", "cables", "t_min", "d_floor", "law", "margin", "brake_limit",
        "tension_floor", "alpha_cap", "barrier_rate", "barrier_margin",
        "barrier_accel_error", "command_smoothing", "observer_time", "observer_band",
        "speed_limit", "ceiling_gap", "refuge_horizon", "refuge_margin", "refuge_step",
        "escape", "slide_hand",
    )  # fmt: skip
    enabled = t.boolean("enabled", True)
    try:
        settings = AvoidanceSettings(
            safety_radius=t.get("safety_radius"),
            alpha=t.get("alpha"),
            alpha_cable=t.get("alpha_cable", None),
            alpha_distance=t.string("alpha_distance", "centre", choices=set(ALPHA_DISTANCES)),
            weights=LQRSettings(q_pos=t.get("q_pos"), q_vel=t.get("q_vel", 1.0), r=t.get("r", 1.0)),
            end_effector=t.boolean("end_effector", True),
            cables=t.boolean("cables", True),
            t_min=t.get("t_min", 0.05),
            d_floor=t.get("d_floor", 0.01),
            law=t.string("law", "guarded", choices={"guarded", "paper", "cbf"}),
            margin=t.get("margin", None),
            brake_limit=t.get("brake_limit", 10.0),
            tension_floor=t.get("tension_floor", 1.0),
            alpha_cap=t.get("alpha_cap", None),
            barrier_rate=t.get("barrier_rate", 8.0),
            barrier_margin=t.get("barrier_margin", 0.005),
            barrier_accel_error=t.get("barrier_accel_error", 1.0),
            command_smoothing=t.get("command_smoothing", COMMAND_SMOOTHING),
            observer_time=t.get("observer_time", 0.1),
            observer_band=t.get("observer_band", 0.05),
            speed_limit=t.get("speed_limit", None),
            ceiling_gap=t.get("ceiling_gap", None),
            refuge_horizon=t.get("refuge_horizon", 0.0),
            refuge_margin=t.get("refuge_margin", 0.03),
            refuge_step=t.get("refuge_step", 0.15),
            escape=t.boolean("escape", True),
            slide_hand=t.boolean("slide_hand", False),
        )
    except ConfigError as exc:
        raise t.wrap(exc) from exc
    t.finish()
    return settings if enabled else None


#: keys of the experiment-like tables, as the settings classes name them
_DIGITAL_TABLES = {
    "digital": DigitalSettings,
    "sensors": SensorSettings,
    "hardware": HardwareSettings,
}


def _digital(top):
    """The ``[digital]``, ``[sensors]`` and ``[hardware]`` tables → settings (keyword arguments)."""
    out = {}
    for key, cls in _DIGITAL_TABLES.items():
        if not top.has(key):
            continue
        t = top.table(key)
        fields = tuple(cls.__dataclass_fields__)
        t.only(*fields)
        try:
            out[key] = cls(**{f: t.get(f) for f in fields if t.has(f)})
        except ConfigError as exc:
            raise t.wrap(exc) from exc
        t.finish()
    if ("sensors" in out or "hardware" in out) and "digital" not in out:
        raise ConfigError(f"{top.name('digital')}: [sensors] and [hardware] need a [digital] table")
    return out
