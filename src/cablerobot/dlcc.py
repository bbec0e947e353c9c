"""Dynamic Load Carrying Capacity (DLCC), paper Section 4.

DLCC is the largest payload the end-effector can carry along the regulated motion while every
constraint holds throughout (:func:`check_constraints`): motor torque inside the DC-motor
envelope ``−τ_s(1 + β̇/ω_n) ≤ τ ≤ τ_s(1 − β̇/ω_n)``, final accuracy within ``R_e`` of the goal,
positive cable tensions, positive obstacle clearance (when there are obstacles), and a run that
completes. :func:`dlcc` follows the paper's incremental search (raise the load until the first
violation), on a coarse grid run over the cores and refined by bisection; since feasibility
need not be monotone in the payload, the whole grid is scanned and any feasible payload above
the first violation is reported.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from .errors import CableRobotError, ConfigError, WrenchInfeasibleError
from .parallel import pmap
from .scenario import check_scenario
from .simulation import simulate
from .validation import seeded_rng
from .verdict import R_E, Violation, check_constraints

if TYPE_CHECKING:
    from .engine import Engine
    from .scenario import Scenario


@dataclass(frozen=True)
class Evaluation:
    """Constraints at one payload."""

    payload: float
    feasible: bool
    violations: tuple
    margins: dict


def evaluate(
    scenario: Scenario,
    payload: float,
    accuracy: float = R_E,
    torque: str = "eq2",
    model_knows: bool = True,
) -> Evaluation:
    """Simulate ``scenario`` with ``payload`` [kg] and check every constraint.

    A payload that the tension limits cannot hold at rest at the start or the goal is a
    violation of the ``static`` constraint (no run is made).
    """
    try:
        model = None if model_knows else scenario.assumed_payload
        r = simulate(scenario, payload=payload, model_payload=model, warn=False)
    except WrenchInfeasibleError as exc:
        v = Violation("static", None, 0.0, float(payload), str(exc))
        margins = {"torque": None, "tension": None, "accuracy": None, "clearance": None}
        return Evaluation(float(payload), False, (v,), margins)
    v, m = check_constraints(scenario, r, accuracy, torque)
    return Evaluation(float(payload), not v, tuple(v), m)


def _evaluate_args(args):
    return evaluate(*args)


@dataclass(frozen=True)
class DLCCResult:
    """The answer of :func:`dlcc`.

    Attributes
    ----------
    dlcc : float
        Largest payload [kg] below the first violation, to ``resolution`` (0 if the empty
        end-effector already violates a constraint).
    binding : Violation or None
        The first violation just above the answer (None if the search range never failed).
    resolution : float
    scan : list of Evaluation
        The coarse grid, in payload order.
    feasible_above : list of float
        Grid payloads above the first violation that are feasible again (non-monotone).
    runs : int
        Simulations run.
    """

    dlcc: float
    binding: Violation | None
    resolution: float
    scan: list
    feasible_above: list
    runs: int
    lower: Evaluation | None = None
    upper: Evaluation | None = None
    notes: list = field(default_factory=list)

    def describe(self) -> str:
        """A short report for people."""
        lines = [f"DLCC = {self.dlcc:.3f} kg (resolution {self.resolution} kg, {self.runs} runs)"]
        if self.binding is not None:
            lines.append(f"binding just above: {self.binding.describe()}")
        if self.feasible_above:
            lines.append(
                "feasibility is not monotone: feasible again at "
                + ", ".join(f"{p:g}" for p in self.feasible_above)
                + " kg, above an infeasible gap"
            )
        lines += self.notes
        return "\n".join(lines)


def dlcc(
    scenario: Scenario,
    resolution: float = 0.01,
    max_payload: float = 8.0,
    step: float = 0.5,
    accuracy: float = R_E,
    n_workers: int | None = None,
    progress: Callable[[str], None] | None = None,
    torque: str = "eq2",
    model_knows: bool = True,
    engine: Engine | None = None,
) -> DLCCResult:
    """DLCC of a scenario by the paper's incremental search, refined by bisection.

    Parameters
    ----------
    scenario : Scenario
        The motion; the controller knows the payload it carries unless the scenario's
        ``model_payload`` differs from its ``payload``, in which case that model load is kept.
    resolution : float
        Width of the final bracket [kg], > 0.
    max_payload : float
        Upper end of the search [kg].
    step : float
        Coarse grid step [kg].
    accuracy : float
        ``R_e`` [m].
    n_workers : int, optional
        Processes for the grid (default: all cores).
    progress : callable, optional
        Called with a text line after each stage (runs done, current bracket).
    torque : {"eq2", "rT"}
        Which torque the motor line bounds: the whole Eq. (2) torque ``r T + J β̈ + C_v β̇``
        (default), or the cable's share ``r T`` alone (a reading of the paper's Section 4).
    model_knows : bool
        True (default): the controller's model carries the payload being tested; False: it
        keeps the scenario's ``model_payload`` whatever the plant carries.
    engine : Engine, optional
        Where the grid's runs execute (:mod:`cablerobot.engine`; default this machine's
        ``n_workers`` processes).

    Returns
    -------
    DLCCResult

    Raises
    ------
    ConfigError
        Non-positive or non-finite resolution or step, or an empty payload range.
    """
    check_scenario(scenario)
    for name, v in (("resolution", resolution), ("step", step), ("max_payload", max_payload),
                    ("accuracy", accuracy)):  # fmt: skip
        if not (isinstance(v, int | float) and np.isfinite(v) and v > 0):
            raise ConfigError(f"{name}: must be a positive finite number, got {v!r}")
    if step < resolution:
        raise ConfigError(f"step: {step} kg is finer than the resolution {resolution} kg")
    say = progress or (lambda text: None)
    grid = np.round(np.arange(0.0, max_payload + 1e-9, step), 10)
    if grid.size < 2:
        raise ConfigError(f"payload range [0, {max_payload}] kg holds no grid step of {step} kg")
    scan = pmap(_evaluate_args, [(scenario, float(p), accuracy, torque, model_knows) for p in grid],
                n_workers, engine=engine)  # fmt: skip
    runs = len(scan)
    say(f"grid: {runs} runs over 0–{max_payload} kg")
    if not scan[0].feasible:
        v = scan[0].violations[0]
        return DLCCResult(
            0.0,
            v,
            resolution,
            scan,
            [],
            runs,
            None,
            scan[0],
            ["the empty end-effector already violates: DLCC = 0"],
        )
    first_bad = next((k for k, e in enumerate(scan) if not e.feasible), None)
    if first_bad is None:
        return DLCCResult(
            float(grid[-1]),
            None,
            resolution,
            scan,
            [],
            runs,
            scan[-1],
            None,
            [f"no violation up to {max_payload} kg: DLCC ≥ {max_payload} kg"],
        )
    lo, hi = scan[first_bad - 1], scan[first_bad]
    above = [e.payload for e in scan[first_bad + 1 :] if e.feasible]
    while hi.payload - lo.payload > resolution:
        mid = evaluate(scenario, 0.5 * (lo.payload + hi.payload), accuracy, torque, model_knows)
        runs += 1
        lo, hi = (mid, hi) if mid.feasible else (lo, mid)
        say(f"bisection: {runs} runs, bracket [{lo.payload:.4f}, {hi.payload:.4f}] kg")
    return DLCCResult(lo.payload, hi.violations[0], resolution, scan, above, runs, lo, hi)


def print_progress(text: str) -> None:
    """Progress to standard error (used by the command line)."""
    print(f"  … {text}", file=sys.stderr, flush=True)


def static_bound_near_goal(
    scenario: Scenario, accuracy: float = R_E, directions: int = 200, seed: int = 0
) -> float:
    """Largest static torque bound [kg] over end points within ``accuracy`` of the goal.

    A run that ends anywhere inside the error sphere meets the accuracy constraint; the
    static torque there bounds its payload as :func:`static_goal_bound` does at the goal.
    Sampled on the sphere's surface (``directions`` points) and at its centre.
    """
    rng = seeded_rng(seed)
    v = rng.normal(size=(directions, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    best = static_goal_bound(scenario)
    for d in v:
        goal = scenario.goal.copy()
        goal[:3] += accuracy * d
        try:
            best = max(best, static_goal_bound(scenario.with_changes(goal=goal)))
        except CableRobotError:
            continue
    return best


#: the payload [kg] beyond which :func:`static_goal_limit` stops looking on a redundant robot
STATIC_SEARCH_LIMIT = 1e6


class StaticLimit(NamedTuple):
    """The payload a robot can hold at rest at a pose, and what bounds it
    (:func:`static_goal_limit`)."""

    payload: float  #: [kg]
    #: ``"torque"`` (a motor's stall torque), ``"tension"`` (a cable's limits), or ``"none"``
    #: (``payload`` is ``inf``: neither binds)
    cause: str


def static_goal_limit(scenario: Scenario, resolution: float = 1e-6) -> StaticLimit:
    """Payload at which the robot at rest at the goal reaches a motor's stall torque or a
    cable's tension limit, whichever comes first, and which it is.

    At rest ``τ = r T``. With six cables the tensions are unique and proportional to the total
    mass ``m``: the torque bound is ``min_i τ_s,i / (r_i |T_i| / m) − m_ee`` and the tension
    bound ``min_i t_max,i / (T_i / m) − m_ee`` over the cables in tension, with ``T`` the
    static tensions of the empty end-effector (negative where the empty one is already beyond
    it). With more, the scenario's tension distribution shares the weight; its tensions grow
    with the payload only affinely (towards a reference that does not scale) and change law
    where a cable reaches a limit, so the bound is found by bisection on the distribution's
    static tensions, to ``resolution`` [kg]: the payload is 0 where the empty end-effector is
    beyond it and ``inf`` where nothing up to ``STATIC_SEARCH_LIMIT`` reaches it. A motion
    that settles at the goal cannot carry more (one that ends within ``R_e`` of it, short of
    it, may carry slightly more).
    """
    robot = scenario.robot
    if robot.n_cables == 6:
        T = robot.static_tensions(scenario.goal, 0.0)
        with np.errstate(divide="ignore"):
            per_kg = robot.drum_radius * np.abs(T) / robot.mass  # static torque per kg
            torque = np.where(T != 0.0, robot.stall_torque / per_kg, np.inf)
            tension = np.where(T > 0.0, robot.t_max / (T / robot.mass), np.inf)
        bound = min(float(np.min(torque)), float(np.min(tension)))
        cause = "torque" if np.min(torque) <= np.min(tension) else "tension"
        return StaticLimit(bound - robot.mass, cause if np.isfinite(bound) else "none")
    method = scenario.distribution_method()

    def cause_at(payload):
        """What bounds the static load at ``payload``, or None where it holds."""
        try:
            T = robot.inverse_dynamics(scenario.goal, np.zeros(6), np.zeros(6), payload, method)
        except WrenchInfeasibleError:
            return "tension"  # no tensions within the limits hold it (a singular pose raises)
        return None if np.all(robot.drum_radius * np.abs(T) <= robot.stall_torque) else "torque"

    first = cause_at(0.0)
    if first is not None:
        return StaticLimit(0.0, first)
    lo, hi = 0.0, max(robot.mass, 1.0)
    cause = cause_at(hi)
    while cause is None:
        if hi > STATIC_SEARCH_LIMIT:
            return StaticLimit(np.inf, "none")
        lo, hi = hi, 2.0 * hi
        cause = cause_at(hi)
    while hi - lo > resolution:
        mid = 0.5 * (lo + hi)
        at = cause_at(mid)
        if at is None:
            lo = mid
        else:
            hi, cause = mid, at
    return StaticLimit(lo, cause)


def static_goal_bound(scenario: Scenario) -> float:
    """:func:`static_goal_limit`'s payload [kg]."""
    return static_goal_limit(scenario).payload


@dataclass(frozen=True)
class GainSearch:
    """The result of :func:`optimize_gains`: every candidate and the best one."""

    best: object
    best_dlcc: float
    table: list

    def describe(self) -> str:
        lines = ["q_pos(z)  q_pos(other)  q_vel   DLCC [kg]  binding"]
        for row in sorted(self.table, key=lambda r: -r["dlcc"]):
            lines.append(
                f"{row['qz']:8g}  {row['qo']:12g}  {row['qv']:6g}  {row['dlcc']:9.3f}  "
                f"{row['binding']}"
            )
        return "\n".join(lines)


def optimize_gains(
    scenario: Scenario,
    qz: Sequence[float] = (1.0, 5.0, 25.0, 100.0),
    qo: Sequence[float] = (0.2, 1.0, 5.0),
    qv: Sequence[float] = (0.1, 1.0, 10.0),
    resolution: float = 0.05,
    max_payload: float = 8.0,
    step: float = 0.5,
    n_workers: int | None = None,
    progress: Callable[[str], None] | None = None,
    accuracy: float = R_E,
    engine: Engine | None = None,
    **reading,
) -> GainSearch:
    """Grid search of LQR weights (per axis group, ``R = I``) that maximises the DLCC.

    The groups are the vertical position weight ``q_pos(z)``, the position weight of the other
    five DOF ``q_pos(other)`` and one velocity weight ``q_vel``; ``R = I`` since only the ratios
    ``Q/R`` shape the gains. Each candidate's DLCC is computed by :func:`dlcc` at
    ``resolution`` under the same ``reading`` (:func:`dlcc`'s ``torque``, ``model_knows``),
    its runs on ``engine`` (:mod:`cablerobot.engine`; default one pool of this machine's
    ``n_workers`` processes, started once for the whole search and closed at its end).

    Returns
    -------
    GainSearch
    """
    from .regulator import LQRSettings

    check_scenario(scenario)
    say = progress or (lambda text: None)
    table = []
    best, best_d = None, -1.0
    # one pool for the whole search: a pool per candidate paid its workers' start and their
    # loading of the compiled core once per DLCC
    from .engine import LocalEngine

    own = engine is None
    engine = LocalEngine(n_workers) if own else engine
    try:
        for z in qz:
            for o in qo:
                for v in qv:
                    reg = LQRSettings(q_pos=[o, o, z, o, o, o], q_vel=v, r=1.0)
                    res = dlcc(
                        scenario.with_changes(regulator=reg),
                        resolution,
                        max_payload,
                        step,
                        accuracy=accuracy,
                        n_workers=n_workers,
                        engine=engine,
                        **reading,
                    )
                    b = res.binding.constraint if res.binding else "none in range"
                    table.append({"qz": z, "qo": o, "qv": v, "dlcc": res.dlcc, "binding": b})
                    if res.dlcc > best_d:
                        best, best_d = reg, res.dlcc
                    say(f"gains: {len(table)} candidates, best DLCC {best_d:.3f} kg")
    finally:
        if own:
            engine.close()
    return GainSearch(best, best_d, table)
