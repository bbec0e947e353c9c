"""Run a :class:`~cablerobot.scenario.Scenario` through the compiled closed loop (Eq. (7)).

:func:`simulate` returns a :class:`Result` with every logged signal and a ``summary`` dict.
Nothing is clamped or hidden: a commanded or actual negative tension is recorded in the
summary (and raises a :class:`~cablerobot.errors.SlackCableWarning`), and a run that
diverges or meets a singular pose ends there, with its status and time in the summary.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .compiled_cache import recovering
from .core import integrator
from .core.digital_loop import run_digital_loop
from .core.logs import Logs
from .errors import ConfigError, SimulationError, SlackCableWarning
from .scenario import check_scenario
from .verdict import run_verdict, torque_share

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from numpy.typing import ArrayLike

    from .scenario import Scenario

_STATUS = {
    integrator.STATUS_OK: ("ok", "completed"),
    integrator.STATUS_NONFINITE: ("diverged", "the state or command became non-finite"),
    integrator.STATUS_CONTROLLER_SINGULAR: (
        "singular",
        "the controller met a singular Jacobian (S_J not invertible) or a give-way problem "
        "whose normal matrix stayed singular",
    ),
    integrator.STATUS_PLANT_SINGULAR: ("singular", "the plant's inertia matrix became singular"),
    integrator.STATUS_SLACK_STOP: ("slack", "stopped at the first negative cable tension"),
    integrator.STATUS_COLLISION: ("collision", "stopped at the first collision (clearance ≤ 0)"),
    integrator.STATUS_PITCH_SINGULAR: (
        "singular",
        "the pitch θ reached ±π/2, the Euler-rate singularity of P (Eq. (1))",
    ),
    integrator.STATUS_DIVERGED: (
        "diverged",
        "the integration diverged: the pitch jumped by more than 0.5 rad in one step (the "
        "step dt is too large for these dynamics, or the model is extreme)",
    ),
}


def status_name(status: int) -> str:
    """The summary's status name (``"ok"``, ``"collision"``, …) of a core ``STATUS_*`` code."""
    return _STATUS[status][0]


@dataclass(frozen=True, eq=False)
class Result:
    """Logged signals of one run, sampled every integration step.

    Attributes
    ----------
    t : ndarray, shape (k,)
        Time [s].
    X, Xd, Xdd : ndarray, shape (k, 6)
        Pose, rate and acceleration of the plant.
    lengths : ndarray, shape (k, n)
        Cable lengths [m].
    tensions : ndarray, shape (k, n)
        Plant cable tensions [N] (negative: the cable would be slack).
    tensions_cmd : ndarray, shape (k, n)
        Tensions the controller commanded (Eq. (6)) [N].
    torques : ndarray, shape (k, n)
        Motor torques applied [N·m].
    omega : ndarray, shape (k, n)
        Drum speeds ``β̇`` [rad/s].
    wrench_residual : ndarray, shape (k,)
        0 where the commanded tensions produce the wrench Eq. (6) asks for within the tension
        limits; otherwise the wrench error of the nearest feasible wrench commanded instead.
    summary : dict
        See :func:`summarize`.
    digital : dict
        Experiment-like runs only (:class:`cablerobot.core.digital_loop.DigitalLogs`):
        ``X_est``, ``Xd_est`` (k, 6) the state the outer loop used; ``command`` (k, n) duty
        cycles or torques; ``saturated`` (k, n) 1 where the duty was clipped; ``beta``,
        ``beta_enc``, ``beta_ref`` (k, n) drum angle, encoder reading and inner reference [rad];
        ``T_meas`` (k, n) load cells [N].
    avoidance : dict
        Obstacle signals, each with ``k`` rows: ``ee_clearance`` (k, m) and ``cable_clearance``
        (k, m, n) signed clearances [m]; ``ee_active`` (k, m) and ``cable_active`` (k, m, n),
        1 where that avoidance term acted; ``setpoints`` (k, m, 3) the end-effector's
        temporary set points (NaN when inactive), all with ``m = 0`` columns without
        obstacles; ``target`` (k, 3) the position the command steered to: the goal (always,
        without obstacles), the barrier filter's refuge (``refuge_horizon``) or an escape's
        via pose (``escape``).
    """

    t: np.ndarray
    X: np.ndarray
    Xd: np.ndarray
    Xdd: np.ndarray
    lengths: np.ndarray
    tensions: np.ndarray
    tensions_cmd: np.ndarray
    torques: np.ndarray
    omega: np.ndarray
    summary: dict
    avoidance: dict = field(default_factory=dict)
    wrench_residual: np.ndarray = field(default_factory=lambda: np.zeros(0))
    digital: dict = field(default_factory=dict)

    def __repr__(self):
        s = self.summary
        return (f"Result(scenario={s.get('scenario')!r}, status={s.get('status')!r}, "
                f"samples={len(self.t)}, t_end={float(self.t[-1]):.3f} s, cables="
                f"{self.tensions.shape[1]}, final_position_error="
                f"{s.get('final_position_error_norm', float('nan')):.4g} m)")  # fmt: skip

    def to_dataframe(self) -> pd.DataFrame:
        """Every logged signal as a :class:`pandas.DataFrame`, one row per sample, the columns
        of ``results.csv`` (:func:`cablerobot.output.csv_columns`); needs the optional
        ``tables`` extra (``pip install 'cablerobot[tables]'``)."""
        try:
            import pandas as pd
        except ImportError as exc:
            raise ImportError(
                "Result.to_dataframe needs pandas: pip install 'cablerobot[tables]'"
            ) from exc
        from .output import csv_columns, result_table

        return pd.DataFrame(result_table(self), columns=csv_columns(self))

    def plot_pose(
        self,
        ax: Axes | None = None,
        part: str = "position",
        goal: ArrayLike | None = None,
        title: str | None = None,
    ) -> Figure:
        """Position or Euler angles against time on ``ax`` (or a new figure); returns the
        :class:`matplotlib.figure.Figure` (:func:`cablerobot.result_plots.plot_pose`)."""
        from . import result_plots

        return result_plots.plot_pose(self, ax, part=part, goal=goal, title=title)

    def plot_tensions(
        self, ax: Axes | None = None, commanded: bool = False, title: str | None = None
    ) -> Figure:
        """Cable tensions against time; returns the figure
        (:func:`cablerobot.result_plots.plot_tensions`)."""
        from . import result_plots

        return result_plots.plot_tensions(self, ax, commanded=commanded, title=title)

    def plot_torques(self, ax: Axes | None = None, title: str | None = None) -> Figure:
        """Motor torques against time; returns the figure
        (:func:`cablerobot.result_plots.plot_torques`)."""
        from . import result_plots

        return result_plots.plot_torques(self, ax, title=title)

    def plot_clearance(self, ax: Axes | None = None, title: str | None = None) -> Figure:
        """Clearances to each obstacle against time; returns the figure
        (:func:`cablerobot.result_plots.plot_clearance`)."""
        from . import result_plots

        return result_plots.plot_clearance(self, ax, title=title)

    @property
    def verdict(self) -> dict:
        """The physical verdict (:func:`cablerobot.verdict.run_verdict`): ``ok``, every violated
        limit with its time, cable and size, and one line of ``text``."""
        return self.summary["verdict"]

    @property
    def ok(self) -> bool:
        """True if the run completed (the integration finished; see :attr:`verdict` for whether
        hardware could have made it)."""
        return self.summary["status"] == "ok"


@recovering
def simulate(
    scenario: Scenario,
    *,
    payload: float | None = None,
    model_payload: float | None = None,
    avoidance: bool = True,
    warn: bool = True,
) -> Result:
    """Simulate a scenario.

    Parameters
    ----------
    scenario : Scenario
    payload : float, optional
        Override the plant's payload [kg].
    model_payload : float, optional
        Override the controller's assumed payload [kg]; by default it follows ``payload`` when
        that is given and the scenario's controller knows its load.
    avoidance : bool
        False runs the plain regulator even if the scenario has avoidance settings (the
        obstacles are still monitored).
    warn : bool
        Issue a :class:`SlackCableWarning` when a tension goes negative.

    Returns
    -------
    Result
    """
    check_scenario(scenario)
    for name, flag in (("avoidance", avoidance), ("warn", warn)):
        if not isinstance(flag, bool | np.bool_):
            # a string such as "off" is true: it would run the avoidance it meant to turn off
            raise ConfigError(f"{name}: expected True or False, got {flag!r}")
    sc = scenario
    if payload is not None:
        known = sc.assumed_payload == sc.payload
        changes = {"payload": payload}
        if model_payload is not None:
            changes["model_payload"] = model_payload
        elif known:
            changes["model_payload"] = payload
        sc = sc.with_changes(**changes)
    elif model_payload is not None:
        sc = sc.with_changes(model_payload=model_payload)
    ci = sc.core_inputs(avoidance)
    dlogs = None
    if sc.digital is None:
        status, k_end, logs = integrator.run_closed_loop(
            sc.start, np.zeros(6), ci.plant, ci.model_hat, ci.dist, sc.goal, ci.K, ci.obstacles,
            ci.avoid, ci.loop,
        )  # fmt: skip
    else:
        di = sc.digital_inputs()
        status, k_end, logs, dlogs = run_digital_loop(
            di.y0, ci.plant, ci.model_hat, ci.dist, sc.goal, ci.K, ci.obstacles, ci.avoid,
            ci.loop, di.digital, di.sensors, di.hardware,
        )  # fmt: skip
    m = k_end + 1
    if m == 0:
        raise SimulationError(
            f"{sc.name}: the run cannot take its first sample: {_STATUS[status][1]} at t = 0 "
            "(check the masses, inertia, drum radii and the goal's size)"
        )
    logs = Logs(*(a[:m].copy() for a in logs))
    LX, LV, LA, Lq, LT, LTc, Ltau, Lw = (logs.X, logs.Xd, logs.Xdd, logs.q, logs.T, logs.T_cmd,
                                         logs.tau, logs.omega)  # fmt: skip
    keys = ("ee_clearance", "cable_clearance", "ee_active", "cable_active", "setpoints",
            "target")  # fmt: skip
    avo = {key: getattr(logs, key) for key in keys}
    t = np.arange(m) * sc.dt
    summary = summarize(sc, t, LX, LV, LA, LT, LTc, Ltau, Lw, status)
    summary["wrench_infeasible"] = _wrench_infeasible(t, logs.wrench_residual)
    summary["tension_limits"] = _outside_limits(t, LT, sc.robot)
    summary["obstacles"] = summarize_obstacles(sc, t, avo, avoidance)
    if warn and summary["slack"]["plant"]["samples"] + summary["slack"]["commanded"]["samples"]:
        s = summary["slack"]
        first = s["plant"]["first_time"] if s["plant"]["samples"] else s["commanded"]["first_time"]
        warnings.warn(
            f"{sc.name}: negative cable tension (slack cable) from t = {first:.3f} s; "
            f"minimum plant tension {summary['min_tension']:.3g} N. Tensions are not clamped.",
            SlackCableWarning,
            stacklevel=2,
        )
    digital = {} if dlogs is None else {k: v[:m].copy() for k, v in dlogs._asdict().items()}
    if digital:
        summary["digital"] = summarize_digital(sc, t, digital, LT)
    result = Result(t, LX, LV, LA, Lq, LT, LTc, Ltau, Lw, summary, avo, logs.wrench_residual,
                    digital)  # fmt: skip
    summary["verdict"] = run_verdict(sc, result)
    return result


def summarize_obstacles(sc, t, avo, avoidance_on):
    """Minimum clearances, collisions and avoidance activity of a run (empty without obstacles)."""
    if not sc.obstacles:
        return {}
    ee, cab = avo["ee_clearance"], avo["cable_clearance"]
    je = np.unravel_index(np.argmin(ee), ee.shape)
    jc = np.unravel_index(np.argmin(cab), cab.shape)
    hit = (ee <= 0).any(axis=1) | (cab <= 0).any(axis=(1, 2))
    first = int(np.argmax(hit)) if hit.any() else None
    what = None
    if first is not None:
        if (ee[first] <= 0).any():
            what = f"end-effector with obstacle {int(np.argmin(ee[first])) + 1}"
        else:
            j, i = np.unravel_index(np.argmin(cab[first]), cab[first].shape)
            what = f"cable {i + 1} with obstacle {j + 1}"
    dt = sc.dt
    on = avoidance_on and sc.avoidance is not None
    return {
        "avoidance": "on" if on else "off",
        "min_ee_clearance": float(ee[je]),
        "min_ee_clearance_obstacle": int(je[1]) + 1,
        "min_ee_clearance_time": float(t[je[0]]),
        "min_cable_clearance": float(cab[jc]),
        "min_cable_clearance_cable": int(jc[2]) + 1,
        "min_cable_clearance_obstacle": int(jc[1]) + 1,
        "min_cable_clearance_time": float(t[jc[0]]),
        "min_clearance": float(min(ee[je], cab[jc])),
        "collided": bool(hit.any()),
        "first_collision_time": None if first is None else float(t[first]),
        "first_collision": what,
        "ee_avoidance_time": float(avo["ee_active"].any(axis=1).sum() * dt),
        "cable_avoidance_time": float(avo["cable_active"].any(axis=(1, 2)).sum() * dt),
        "refuge_time": float(np.any(avo["target"] != sc.goal[:3], axis=1).sum() * dt),
        "cables_avoiding": (np.flatnonzero(avo["cable_active"].any(axis=(0, 1))) + 1).tolist(),
    }


def summarize_digital(sc, t, d, T):
    """Duty saturation, slack elastic cables and estimation error of an experiment-like run."""
    sat = d["saturated"]
    return {
        "outer_period": sc.digital.outer_period,
        "inner_period": sc.digital.inner_period,
        "duty_saturated_share": float(sat.any(axis=1).mean()),
        "duty_saturated_time": float(sat.any(axis=1).sum() * sc.dt),
        "slack_cable_samples": int((T <= 0.0).any(axis=1).sum()),
        "motor": sc.hardware.motor,
        "cables": sc.hardware.cables,
        "backlash": sc.hardware.backlash,
        "sensors": "ideal" if sc.sensors.ideal else "modelled",
        "seed": sc.sensors.seed,
    }


def _wrench_infeasible(t, residual):
    """Samples where no tensions within the limits gave the commanded wrench."""
    rows = np.flatnonzero(residual > 0.0)
    if rows.size == 0:
        return {"samples": 0, "first_time": None, "max_residual": 0.0}
    return {
        "samples": int(rows.size),
        "first_time": float(t[rows[0]]),
        "max_residual": float(residual.max()),
    }


def _outside_limits(t, T, robot):
    """Samples where a plant tension left ``[t_min, t_max]`` (slack counts separately)."""
    tol = 1e-9 * np.maximum(1.0, np.abs(T))
    out = (T < robot.t_min - tol) | (T > robot.t_max + tol)
    rows = np.flatnonzero(out.any(axis=1))
    if rows.size == 0:
        return {"samples": 0, "first_time": None, "cables": []}
    return {
        "samples": int(rows.size),
        "first_time": float(t[rows[0]]),
        "cables": (np.flatnonzero(out.any(axis=0)) + 1).tolist(),
    }


def _first_negative(t, T):
    neg = T < 0
    rows = np.flatnonzero(neg.any(axis=1))
    if rows.size == 0:
        return {"samples": 0, "first_time": None, "cables": []}
    return {
        "samples": int(rows.size),
        "first_time": float(t[rows[0]]),
        "cables": (np.flatnonzero(neg.any(axis=0)) + 1).tolist(),
    }


def summarize(sc, t, X, Xd, Xdd, T, Tc, tau, omega, status):
    """Summary of a run: final pose and error, torque peaks, tensions, slack, status."""
    name, message = _STATUS[status]
    err = X[-1] - sc.goal
    share = torque_share(sc.robot, tau, omega)
    peak = np.unravel_index(np.argmax(np.abs(tau)), tau.shape)
    ipeak_share = np.unravel_index(np.argmax(share), share.shape)
    imin = np.unravel_index(np.argmin(T), T.shape)
    complete = status == integrator.STATUS_OK
    if not complete:
        message = f"{message} at t = {t[-1]:.4f} s"
    return {
        "scenario": sc.name,
        "status": name,
        "message": message,
        "completed": complete,
        "duration": float(t[-1]),
        "payload": sc.payload,
        "model_payload": sc.assumed_payload,
        "goal": sc.goal.tolist(),
        "final_pose": X[-1].tolist(),
        "final_error": err.tolist(),
        "final_position_error_norm": float(np.linalg.norm(err[:3])),
        "final_error_norm": float(np.linalg.norm(err)),
        "final_speed": float(np.linalg.norm(Xd[-1, :3])),
        "peak_torque": float(np.abs(tau[peak])),
        "peak_torque_motor": int(peak[1]) + 1,
        "peak_torque_time": float(t[peak[0]]),
        # inf: a torque the motor cannot give at that speed at all (beyond its no-load speed)
        "peak_torque_share": float(share[ipeak_share]) if np.isfinite(share[ipeak_share]) else None,
        "torque_envelope_violated": bool(np.any(share > 1.0)),
        "beyond_no_load_speed": bool(np.any(np.abs(omega) >= sc.robot.no_load_speed)),
        "peak_torque_share_motor": int(ipeak_share[1]) + 1,
        "peak_torque_share_time": float(t[ipeak_share[0]]),
        "min_tension": float(T[imin]),
        "min_tension_cable": int(imin[1]) + 1,
        "min_tension_time": float(t[imin[0]]),
        "max_tension": float(T.max()),
        "slack": {"plant": _first_negative(t, T), "commanded": _first_negative(t, Tc)},
    }
