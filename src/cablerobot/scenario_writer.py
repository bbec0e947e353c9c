"""Scenario files from :class:`~cablerobot.scenario.Scenario` objects (the reader's inverse).

Used to save a campaign's failures as files that reproduce them. Numbers are written with
``repr``, so a file reloads to the same floats and the run it describes is the same run.
"""

from __future__ import annotations

import numpy as np

from .errors import ConfigError
from .regulator import LQRSettings


def _num(x) -> str:
    return repr(float(x))


def _vec(v) -> str:
    return "[" + ", ".join(_num(x) for x in np.ravel(v)) + "]"


def _text(s) -> str:
    return '"' + str(s).replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def _weights(reg) -> list[str]:
    return [f"q_pos = {_vec(reg.q_pos)}", f"q_vel = {_vec(reg.q_vel)}", f"r = {_vec(reg.r)}"]


def scenario_toml(sc, robot: str, description: str = "") -> str:
    """TOML text of ``sc`` (see ``docs/scenario-file.md``) naming ``robot`` as its robot.

    Parameters
    ----------
    sc : Scenario
        Without ``[digital]``, ``[sensors]`` or ``[hardware]`` (experiment-like runs).
    robot : str
        A bundled robot name, or a path the file may refer to.
    description : str

    Raises
    ------
    ConfigError
        A scenario this writer cannot express (digital loop, an obstacle that moves on after
        timed waypoints).
    """
    if sc.digital is not None:
        raise ConfigError("scenario_toml: experiment-like scenarios ([digital]) are not written")
    reg = sc.regulator
    lines = [f"name = {_text(sc.name)}", f"title = {_text(sc.title)}",
             f"description = {_text(description)}", f"robot = {_text(robot)}", "",
             "[motion]", f"start = {_vec(sc.start)}", f"goal = {_vec(sc.goal)}",
             f"duration = {_num(sc.duration)}", f"dt = {_num(sc.dt)}"]  # fmt: skip
    if sc.control_period is not None:
        lines.append(f"control_period = {_num(sc.control_period)}")
    lines += ["", "[payload]", f"plant = {_num(sc.payload)}"]
    if sc.model_payload is not None:
        lines.append(f"model = {_num(sc.model_payload)}")
    if sc.model_mass is not None:
        lines.append(f"model_mass = {_num(sc.model_mass)}")
    lines += ["", "[controller]"]
    if isinstance(reg, LQRSettings):
        lines += ['type = "lqr"', *_weights(reg)]
    else:
        lines += ['type = "pd"', f"kp = {_vec(reg.kp)}", f"kd = {_vec(reg.kd)}"]
    lines.append(f"tension_distribution = {_text(sc.tension_distribution)}")
    lines += ["", "[simulation]", f"plant = {_text(sc.plant)}",
              f"stop_on_slack = {str(bool(sc.stop_on_slack)).lower()}",
              f"stop_on_collision = {str(bool(sc.stop_on_collision)).lower()}"]  # fmt: skip
    for k, ob in enumerate(sc.obstacles):
        lines += ["", "[[obstacle]]", f"name = {_text(ob.name or k + 1)}",
                  f"radius = {_num(ob.radius)}"]  # fmt: skip
        if ob.times.size == 1:
            lines += [f"center = {_vec(ob.points[0])}", f"velocity = {_vec(ob.velocity)}",
                      f"t0 = {_num(ob.times[0])}"]  # fmt: skip
        elif np.any(ob.velocity != 0.0):
            raise ConfigError(f"scenario_toml: obstacle {ob.name or k + 1} moves on after its "
                              "waypoints, which a file cannot say")  # fmt: skip
        else:
            rows = ", ".join(_vec([t, *p]) for t, p in zip(ob.times, ob.points, strict=True))
            lines.append(f"waypoints = [{rows}]")
    a = sc.avoidance
    if a is not None:
        lines += ["", "[avoidance]", f"safety_radius = {_num(a.safety_radius)}",
                  f"alpha = {_num(a.alpha)}", *_weights(a.weights),
                  f"end_effector = {str(a.end_effector).lower()}",
                  f"cables = {str(a.cables).lower()}", f"t_min = {_num(a.t_min)}",
                  f"d_floor = {_num(a.d_floor)}", f"law = {_text(a.law)}",
                  f"brake_limit = {_num(a.brake_limit)}",
                  f"tension_floor = {_num(a.tension_floor)}",
                  f"command_smoothing = {_num(a.command_smoothing)}"]  # fmt: skip
        if a.alpha_cable is not None:
            lines.append(f"alpha_cable = {_num(a.alpha_cable)}")
        if a.alpha_distance != "centre":  # the default, Eq. (9): files before it read the same
            lines.append(f"alpha_distance = {_text(a.alpha_distance)}")
        if a.slide_hand:  # off by default: files before it read the same
            lines.append("slide_hand = true")
        if a.margin is not None:
            lines.append(f"margin = {_num(a.margin)}")
        if a.alpha_cap is not None:
            lines.append(f"alpha_cap = {_num(a.alpha_cap)}")
        if a.speed_limit is not None:
            lines.append(f"speed_limit = {_num(a.speed_limit)}")
        if a.ceiling_gap is not None:
            lines.append(f"ceiling_gap = {_num(a.ceiling_gap)}")
        if a.refuge_horizon > 0.0:
            lines += [f"refuge_horizon = {_num(a.refuge_horizon)}",
                      f"refuge_margin = {_num(a.refuge_margin)}",
                      f"refuge_step = {_num(a.refuge_step)}",
                      f"escape = {str(a.escape).lower()}"]  # fmt: skip
        barrier = (a.barrier_rate, a.barrier_margin, a.barrier_accel_error, a.observer_time,
                   a.observer_band)  # fmt: skip
        if a.law == "cbf" or barrier != (8.0, 0.005, 1.0, 0.1, 0.05):
            lines += [f"barrier_rate = {_num(a.barrier_rate)}",
                      f"barrier_margin = {_num(a.barrier_margin)}",
                      f"barrier_accel_error = {_num(a.barrier_accel_error)}",
                      f"observer_time = {_num(a.observer_time)}",
                      f"observer_band = {_num(a.observer_band)}"]  # fmt: skip
    return "\n".join(lines) + "\n"
