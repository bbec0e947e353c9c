"""A parameter study described in a file: ``cablerobot sweep SPEC.toml``.

A spec names a base scenario, the fields to vary (a grid, random draws, or both: every grid
point with every draw) and the summary metrics to keep::

    base = "sec31-qz50"              # a bundled scenario, or a file relative to the spec
    metrics = ["final_position_error_norm", "peak_torque_share", "verdict_ok"]

    [grid]                           # every combination, in this order
    payload = [0.5, 1.0, 2.0]
    q_vel = [0.5, 1.0]

    [random]                         # n draws per grid point, from one seeded generator
    n = 10
    seed = 7
    model_payload = {uniform = [0.5, 2.5]}
    goal = {normal = [[0, 0, 0.1, 0, 0, 0], [0.01, 0.01, 0.01, 0, 0, 0]]}

Fields (:data:`FIELDS`): ``payload``, ``model_payload`` [kg]; ``start``, ``goal`` (6-poses
[m, rad]); the LQR weights ``q_pos``, ``q_vel``, ``r`` (a number for every DOF or six);
``duration`` [s]; ``seed`` (the sensors' noise seed, integers); ``obstacle_center`` [m] and
``obstacle_radius`` [m] of the scenario's first obstacle. Draws: ``uniform = [lo, hi]``,
``normal = [mean, std]`` (arrays broadcast to the field's shape; for a weight, numbers draw one
value for every DOF), ``integers = [lo, hi)``.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import ConfigError
from .tomlfields import read_toml
from .validation import with_hints

#: field → shape of one value (() a number)
FIELDS = {
    "payload": (),
    "model_payload": (),
    "start": (6,),
    "goal": (6,),
    "q_pos": (6,),
    "q_vel": (6,),
    "r": (6,),
    "duration": (),
    "seed": (),
    "obstacle_center": (3,),
    "obstacle_radius": (),
}

#: metrics a sweep may keep: summary numbers, and a few derived ones
METRICS = (
    "final_position_error_norm",
    "final_error_norm",
    "final_speed",
    "peak_torque",
    "peak_torque_share",
    "min_tension",
    "max_tension",
    "min_clearance",
    "collided",
    "verdict_ok",
    "verdict",
    "status",
)
DRAWS = ("uniform", "normal", "integers")


@dataclass(frozen=True)
class SweepSpec:
    """A parsed spec: the base scenario, the runs' field values, the metrics."""

    path: Path
    base: str
    metrics: tuple
    fields: tuple  #: names of the varied fields, in column order
    runs: tuple  #: one dict field → value per run

    @property
    def digest(self) -> str:
        """A fingerprint of the runs and metrics (a checkpoint belongs to one spec)."""
        text = json.dumps([self.base, self.metrics, self.fields,
                           [{k: np.asarray(v).tolist() for k, v in r.items()} for r in self.runs]],
                          sort_keys=True)  # fmt: skip
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def _value(field, v, where):
    shape = FIELDS[field]
    if isinstance(v, bool) or isinstance(v, str | dict):
        raise ConfigError(f"{where}: expected numbers, got {v!r}")
    try:
        a = np.asarray(v, float)
    except (TypeError, ValueError):
        raise ConfigError(f"{where}: expected numbers, got {v!r}") from None
    if field in ("q_pos", "q_vel", "r") and a.ndim == 0:
        a = np.full(6, float(a))
    if a.shape != shape:
        want = "a number" if shape == () else f"{shape[0]} numbers"
        raise ConfigError(f"{where}: expected {want}, got {v!r}")
    if not np.all(np.isfinite(a)):
        raise ConfigError(f"{where}: values must be finite, got {v!r}")
    if field == "seed":
        if a != np.round(a) or not 0 <= a < 2**32:
            raise ConfigError(f"{where}: a seed is an integer in [0, 2³²), got {v!r}")
        return int(a)
    return float(a) if shape == () else a


def _check_keys(table, known, where):
    unknown = sorted(set(table) - set(known))
    if unknown:
        raise ConfigError(f"{where}: unknown field(s) {with_hints(unknown, known)}")


def _draw(rng, field, rule, where):
    if not isinstance(rule, dict) or len(rule) != 1:
        raise ConfigError(f"{where}: a draw is one of {{uniform = [lo, hi]}}, {{normal = "
                          f"[mean, std]}}, {{integers = [lo, hi]}}; got {rule!r}")  # fmt: skip
    ((kind, args),) = rule.items()
    if kind not in DRAWS:
        raise ConfigError(f"{where}: unknown draw {with_hints([kind], DRAWS)}")
    if not isinstance(args, list) or len(args) != 2:
        raise ConfigError(f"{where}.{kind}: expected [a, b], got {args!r}")
    shape = FIELDS[field]
    try:
        if field in ("q_pos", "q_vel", "r"):
            # scalar bounds draw one weight for every DOF; six bounds draw each DOF's own
            shape = np.broadcast_shapes(np.shape(args[0]), np.shape(args[1]))
        a, b = (np.broadcast_to(np.asarray(x, float), shape) for x in args)
    except (TypeError, ValueError):
        raise ConfigError(f"{where}.{kind}: bounds must be numbers of shape {shape}, "
                          f"got {args!r}") from None  # fmt: skip
    if kind == "uniform":
        if np.any(b < a):
            raise ConfigError(f"{where}.uniform: hi < lo in {args!r}")
        x = rng.uniform(a, b)
    elif kind == "normal":
        if np.any(b < 0):
            raise ConfigError(f"{where}.normal: a negative standard deviation in {args!r}")
        x = rng.normal(a, b)
    else:
        if np.any(b <= a):
            raise ConfigError(f"{where}.integers: needs hi > lo, got {args!r}")
        x = rng.integers(a.astype(int), b.astype(int))
    return _value(field, x.tolist() if np.ndim(x) else float(x), where)


def base_source(base, spec_path):
    """Where a spec's ``base`` scenario comes from: the bundled name itself, or the file it
    names (relative to the spec's folder ``spec_path.parent`` unless absolute); a
    ConfigError naming the spec and its ``base`` where it is neither."""
    from .presets import names

    bundled = names("scenarios")
    if base in bundled:
        return base
    file = Path(base) if Path(base).is_absolute() else Path(spec_path).parent / base
    if not file.is_file():
        raise ConfigError(f"{spec_path}: base: {base!r} is neither a bundled scenario "
                          f"({', '.join(bundled)}) nor a file ({file} not found)")  # fmt: skip
    return file


def load_spec(path) -> SweepSpec:
    """Read and check a sweep spec; every error names the file and the field.

    Raises
    ------
    ConfigError
        Unknown fields (with the nearest known one), an empty grid or no field to vary, values
        of the wrong type or shape, a bad draw, a base that does not exist or cannot take a
        field (:func:`check_fields`).
    """
    path = Path(path)
    data = read_toml(path)
    f = str(path)
    _check_keys(data, ("base", "metrics", "grid", "random"), f)
    if not isinstance(data.get("base"), str) or not data["base"]:
        raise ConfigError(f"{f}: base: the scenario to vary (a bundled name or a file)")
    base_source(data["base"], path)  # before any run is set up
    metrics = data.get("metrics", ["final_position_error_norm", "peak_torque_share",
                                   "verdict_ok"])  # fmt: skip
    if not isinstance(metrics, list) or not metrics or not all(isinstance(m, str) for m in metrics):
        raise ConfigError(f"{f}: metrics: a non-empty list of names, got {metrics!r}")
    _check_keys(metrics, METRICS, f"{f}: metrics")
    grid = data.get("grid", {})
    rand = data.get("random", {})
    for name, t in (("grid", grid), ("random", rand)):
        if not isinstance(t, dict):
            raise ConfigError(f"{f}: [{name}] must be a table")
    _check_keys(grid, FIELDS, f"{f}: [grid]")
    _check_keys(rand, (*FIELDS, "n", "seed"), f"{f}: [random]")
    axes = []
    for field, values in grid.items():
        where = f"{f}: grid.{field}"
        if not isinstance(values, list):
            raise ConfigError(f"{where}: a list of values, got {values!r}")
        if not values:
            raise ConfigError(f"{where}: empty grid (no value to run)")
        axes.append((field, [_value(field, v, f"{where}[{k}]") for k, v in enumerate(values)]))
    drawn = [k for k in rand if k not in ("n", "seed")]
    n = rand.get("n", 0 if not drawn else None)
    if drawn or "n" in rand:
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise ConfigError(f"{f}: random.n: a positive number of draws, got {n!r}")
        seed = rand.get("seed", 0)
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ConfigError(f"{f}: random.seed: a non-negative integer, got {seed!r}")
        if not drawn:
            raise ConfigError(f"{f}: [random] has n but no field to draw")
    if not axes and not drawn:
        raise ConfigError(f"{f}: nothing to vary: give [grid] or [random] fields")
    clash = sorted(set(grid) & set(drawn))
    if clash:
        raise ConfigError(f"{f}: {clash[0]} is both in [grid] and [random]")
    names = [a for a, _ in axes]
    points = [dict(zip(names, combo, strict=True))
              for combo in itertools.product(*(v for _, v in axes))]  # fmt: skip
    runs = []
    rng = np.random.default_rng(rand.get("seed", 0))
    for point in points:
        for _ in range(n or 1):
            run = dict(point)
            for field in drawn:
                run[field] = _draw(rng, field, rand[field], f"{f}: random.{field}")
            runs.append(run)
    spec = SweepSpec(path, data["base"], tuple(metrics), tuple(names + drawn), tuple(runs))
    checked_base(spec)
    return spec


def checked_base(spec):
    """The spec's base scenario, loaded, once :func:`check_fields` holds for its fields (a
    ConfigError naming the spec otherwise)."""
    from .scenario_file import load_scenario

    base = load_scenario(base_source(spec.base, spec.path))
    try:
        check_fields(base, spec.fields)
    except ConfigError as exc:
        raise ConfigError(f"{spec.path}: {exc}") from exc
    return base


def check_fields(scenario, fields):
    """Raise a ConfigError where the base ``scenario`` cannot take one of ``fields`` whatever its
    value: a weight where its controller is not LQR, an obstacle field where it has no obstacle
    (the rule of :func:`apply`, which :func:`cablerobot.sweep.run_sweep` checks once, before any
    run, so that a spec of such runs is refused instead of giving a table of failed runs)."""
    from .regulator import LQRSettings

    weights = [k for k in ("q_pos", "q_vel", "r") if k in fields]
    if weights and not isinstance(scenario.regulator, LQRSettings):
        raise ConfigError(f"{', '.join(weights)}: the base scenario's controller is not LQR")
    if ("obstacle_center" in fields or "obstacle_radius" in fields) and not scenario.obstacles:
        raise ConfigError("obstacle_center/obstacle_radius: the base scenario has no obstacle")


def apply(scenario, run: dict):
    """The scenario with one run's field values (:data:`FIELDS`).

    Raises
    ------
    ConfigError
        A weight on a scenario without an LQR controller, an obstacle field on one without
        obstacles, or a value the scenario rejects.
    """
    check_fields(scenario, run)
    changes = {}
    weights = {k: run[k] for k in ("q_pos", "q_vel", "r") if k in run}
    if weights:
        changes["regulator"] = dataclasses.replace(scenario.regulator, **weights)
    for k in ("payload", "model_payload", "start", "goal", "duration"):
        if k in run:
            changes[k] = run[k]
    if "seed" in run:
        changes["sensors"] = dataclasses.replace(scenario.sensors, seed=run["seed"])
    if "obstacle_center" in run or "obstacle_radius" in run:
        ob = scenario.obstacles[0]
        kw = {}
        if "obstacle_center" in run:
            kw["points"] = ob.points + (np.asarray(run["obstacle_center"]) - ob.points[0])
        if "obstacle_radius" in run:
            kw["radius"] = run["obstacle_radius"]
        changes["obstacles"] = (dataclasses.replace(ob, **kw), *scenario.obstacles[1:])
    return scenario.with_changes(**changes)
