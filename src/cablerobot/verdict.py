"""The physical verdict of a run: every violated limit, with its time, cable and size.

A run that *completes* may still be one that real hardware could not make: a motor asked for more
than its torque line gives, a cable that would have gone slack or beyond its limits, a collision,
a wrench no tensions within the limits produce, a goal not reached (or lying inside an obstacle's
keep-out). :func:`check_constraints` lists them in that order; the DLCC search
(:mod:`cablerobot.dlcc`) uses the same list as its constraints, and :func:`run_verdict` makes it
the verdict that ``simulate`` puts into every result's summary and the command line prints.
"""

from dataclasses import asdict, dataclass

import numpy as np

from .core.scene import clearances
from .errors import ConfigError


def torque_share(robot, torques, omega):
    """Each torque as a share of the DC-motor envelope bound in its own direction.

    Returns
    -------
    ndarray, shape (k, n)
        ``τ / upper(β̇)`` for ``τ ≥ 0``, ``τ / lower(β̇)`` for ``τ < 0``; above 1 means outside
        the envelope (``inf`` where the bound is zero or has the wrong sign).
    """
    lo, hi = robot.torque_envelope(omega)
    with np.errstate(divide="ignore", invalid="ignore"):
        share = np.where(torques >= 0, torques / hi, torques / lo)
        bad = np.where(torques >= 0, hi <= 0, lo >= 0) & (torques != 0)
    return np.where(bad, np.inf, np.nan_to_num(share, nan=0.0))


#: default final-accuracy bound R_e [m] (Table IV)
#: torques the motor line may bound (see :func:`dlcc`)
TORQUE_READINGS = ("eq2", "rT")
R_E = 0.01


@dataclass(frozen=True)
class Violation:
    """One violated constraint: its name, the motor or cable (1-based), time [s] and size.

    ``value`` is None where the size has no finite measure: a torque asked of a motor beyond
    its no-load speed, where the envelope's bound in that direction is zero (``detail`` says
    so). Summaries are written as strict JSON, which has no infinity.
    """

    constraint: str
    index: int | None
    time: float | None
    value: float | None
    detail: str

    def describe(self):
        """One line for people."""
        where = "" if self.index is None else f" {self.index}"
        when = "" if self.time is None else f" at t = {self.time:.3f} s"
        return f"{self.constraint}{where}{when}: {self.detail}"


def check_constraints(scenario, result, accuracy=R_E, torque="eq2"):
    """Every DLCC constraint along one run.

    Returns
    -------
    violations : list of Violation
        In the order: run status, torque, tension (slack), tension limits, wrench
        feasibility, clearance, accuracy (empty if all hold).
    margins : dict
        ``torque`` (1 − peak share of the envelope; None where a torque lies beyond its
        motor's no-load speed), ``tension`` (min tension [N]),
        ``accuracy`` (R_e − final position error [m]), ``clearance`` (min clearance [m] or
        None): positive means the constraint holds with that much to spare.
    """
    s = result.summary
    out = []
    if not s["completed"]:
        out.append(Violation("run", None, s["duration"], 0.0, s["message"]))
    if torque not in TORQUE_READINGS:
        raise ConfigError(f"torque: must be one of {sorted(TORQUE_READINGS)}, got {torque!r}")
    torques = result.torques if torque == "eq2" else scenario.robot.drum_radius * result.tensions
    share = torque_share(scenario.robot, torques, result.omega)
    over = share > 1.0
    if over.any():
        k = int(np.argmax(over.any(axis=1)))
        i = int(np.argmax(share[k]))
        value = float(share[k, i])
        what = "beyond the no-load speed" if not np.isfinite(value) else f"{100 * value:.0f} %"
        out.append(
            Violation(
                "torque",
                i + 1,
                float(result.t[k]),
                value if np.isfinite(value) else None,
                f"τ = {torques[k, i]:+.3f} N·m is {what} of the motor "
                f"envelope at β̇ = {result.omega[k, i]:+.2f} rad/s",
            )
        )
    neg = result.tensions < 0
    if neg.any():
        k = int(np.argmax(neg.any(axis=1)))
        i = int(np.argmin(result.tensions[k]))
        out.append(
            Violation(
                "tension",
                i + 1,
                float(result.t[k]),
                float(result.tensions[k, i]),
                f"cable tension {result.tensions[k, i]:.3g} N (slack)",
            )
        )
    robot = scenario.robot
    tol = 1e-9 * np.maximum(1.0, np.abs(result.tensions))
    outside = ((result.tensions < robot.t_min - tol) & ~neg) | (result.tensions > robot.t_max + tol)
    if outside.any():
        k = int(np.argmax(outside.any(axis=1)))
        i = int(np.argmax(outside[k]))
        out.append(
            Violation(
                "tension limits",
                i + 1,
                float(result.t[k]),
                float(result.tensions[k, i]),
                f"cable tension {result.tensions[k, i]:.4g} N outside "
                f"[{robot.t_min[i]:g}, {robot.t_max[i]:g}] N",
            )
        )
    wi = s.get("wrench_infeasible", {"samples": 0})
    if wi["samples"]:
        out.append(
            Violation(
                "wrench",
                None,
                wi["first_time"],
                wi["max_residual"],
                f"wrench infeasible within the tension limits from t = {wi['first_time']:.3f} s "
                f"(nearest feasible wrench misses by up to {wi['max_residual']:.3g})",
            )
        )
    clearance = None
    if scenario.obstacles:
        o = s["obstacles"]
        clearance = o["min_clearance"]
        if o["collided"]:
            out.append(
                Violation(
                    "clearance",
                    None,
                    o["first_collision_time"],
                    clearance,
                    f"collision: {o['first_collision']}",
                )
            )
    err = s["final_position_error_norm"]
    if err > accuracy:
        out.append(
            Violation(
                "accuracy",
                None,
                float(result.t[-1]),
                err,
                f"final error {1000 * err:.1f} mm > R_e = {1000 * accuracy:.1f} mm",
            )
        )
    finite = share[np.isfinite(share)]
    margins = {
        # None: some torque lies beyond its motor's no-load speed (no finite share)
        "torque": float(1.0 - finite.max(initial=0.0)) if finite.size == share.size else None,
        "tension": float(result.tensions.min()),
        "accuracy": float(accuracy - err),
        "clearance": clearance,
    }
    return out, margins


def run_verdict(scenario, result, accuracy=R_E):
    """The verdict of a run: ``{"ok": bool, "violations": [...], "text": str}``.

    ``violations`` are :class:`Violation` s as dicts (constraint, index, time, value, detail),
    from :func:`check_constraints` with the final-accuracy bound ``accuracy`` [m], plus a
    ``goal keep-out`` entry where the goal pose itself overlaps an obstacle (or, with the guarded
    law, its standoff) at the end of the run, so that a goal the robot may not reach is named
    as the cause.
    """
    v, _ = check_constraints(scenario, result, accuracy)
    if scenario.obstacles:
        from .obstacles import pack_obstacles

        robot = scenario.robot
        ee, cab = clearances(scenario.goal, float(result.t[-1]), robot.anchors, robot.attachments,
                             pack_obstacles(scenario.obstacles), robot.ee_radius)  # fmt: skip
        margin = scenario.avoidance.effective_margin if scenario.avoidance is not None else 0.0
        worst = float(min(ee.min(), cab.min()))
        if worst < margin:
            detail = (f"the goal pose keeps only {worst:+.4f} m from an obstacle (keep-out "
                      f"{margin:.3f} m): it cannot be reached safely")  # fmt: skip
            v.append(Violation("goal keep-out", None, float(result.t[-1]), worst, detail))
    text = "ok" if not v else "FAILED: " + "; ".join(x.describe() for x in v)
    return {"ok": not v, "violations": [asdict(x) for x in v], "text": text}
