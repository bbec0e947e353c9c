"""Randomised obstacle-avoidance campaign on ICaSbot (issue: success rate of the avoidance law).

Each case draws a start and a goal in the robot's workspace, and one obstacle on or near the
straight segment between them whose safety sphere is clear of both ends: static, or crossing the
segment at constant speed at about the time the unobstructed run would pass there. A case
succeeds when the run ends with no collision of the end-effector sphere or any cable
(clearance > 0 throughout) and a final position error below 1 cm.

The controller's model knows the load exactly, so the final error measures the avoidance law,
not the steady-state sag that a payload mismatch leaves (Section 3.1).
"""

from collections import Counter
from dataclasses import dataclass
from functools import cache

import numpy as np

from .batch import simulate_batch
from .core.scene import clearances
from .errors import CableRobotError, ConfigError
from .obstacles import AvoidanceSettings, Obstacle, pack_obstacles
from .parallel import pmap, workers
from .regulator import LQRSettings
from .robot_file import load_robot
from .scenario import Scenario
from .simulation import simulate
from .validation import seeded_rng

#: workspace box of the draws (z down, below the base) [m]
BOX_XY = 0.15
BOX_Z = (0.22, 0.6)


@dataclass(frozen=True)
class Case:
    """One random case (plain data, picklable)."""

    index: int
    start: tuple
    goal: tuple
    center: tuple
    velocity: tuple
    offset: float
    moving: bool
    radius: float = 0.025


@cache
def _icasbot():
    """The ICaSbot preset, loaded once per process (every case of a campaign uses it)."""
    return load_robot("icasbot")


def base_scenario(robot=None, duration=12.0, law="guarded"):
    """The campaign's controller: Table II gains and RR, α(d) = 1·d, known load of 1 kg."""
    robot = robot or _icasbot()
    return Scenario(
        robot=robot,
        start=[0.05, 0.0, 0.45, 0, 0, 0],
        goal=[0.0, 0.0, 0.3, 0, 0, 0],
        duration=duration,
        regulator=LQRSettings(q_pos=[1, 1, 50, 1, 1, 1], q_vel=1.0, r=[1, 1, 0.1, 1, 1, 1]),
        payload=1.0,
        avoidance=AvoidanceSettings(
            safety_radius=0.2, alpha=1.0, weights=LQRSettings(10.0, 1.0, 1.0), law=law
        ),
        name="campaign",
    )


def _segment_time(r, point):
    """Time at which the unobstructed run passes closest to ``point``."""
    k = int(np.argmin(np.linalg.norm(r.X[:, :3] - point, axis=1)))
    return float(r.t[k])


def ends_clear(base, obstacles, a, b, margin):
    """Whether the robot at the start (t = 0) and at the goal (end time) keeps ``margin`` from
    every one of ``obstacles`` (end-effector sphere and cables) [m]."""
    packed = pack_obstacles(obstacles)
    robot = base.robot
    for X, t in (([*a, 0, 0, 0], 0.0), ([*b, 0, 0, 0], base.duration)):
        ee, cab = clearances(np.array(X, float), t, robot.anchors, robot.attachments, packed,
                             robot.ee_radius)  # fmt: skip
        if ee.min() < margin or cab.min() < margin:
            return False
    return True


#: draws in a row that give no case before this campaign's draw gives up. Its draws take a
#: case about once in 861 (seed 1's first 200 cases; most are rejected at once, their path too
#: short for the safety sphere), and the longest runs without one in seeds 1–5 were 3755–6037:
#: 100 000 is 116 times the mean run (were the misses independent, a run that long would come
#: about e⁻¹¹⁶ of the time on a robot the tasks fit)
MAX_MISSES = 100_000


def check_misses(misses, limit, found, n, base, box, clear):
    """Raise once ``limit`` draws in a row gave no case (``found`` of ``n`` drawn).

    The campaigns draw ICaSbot's tasks (its task box, 1.5–3.5 cm obstacles, paths of a few
    tens of centimetres); on a base scenario whose robot they do not fit (an end-effector
    sphere that every such obstacle overlaps, a box outside its workspace) every draw is
    rejected, and the draw would never end.
    """
    if misses >= limit:
        raise ConfigError(
            f"base: no valid case in {limit} draws in a row ({found} of {n} drawn) on "
            f"robot {base.robot.name!r} (end-effector sphere {base.robot.ee_radius:.3g} m): "
            f"every draw in the task box {box} was rejected (a pose the robot cannot hold, "
            f"an obstacle over it, or an end within {clear:g} m of an obstacle)"
        )


def draw_cases(n, seed=20261213, base=None, radius=0.025, margin=0.03):
    """Draw ``n`` cases; half static, half moving; a fifth exactly on the segment.

    The obstacle's safety sphere contains neither end (at the start, and at the goal when the
    run ends), and at both ends the end-effector sphere and every cable keep at least
    ``margin`` from it: a goal closer than the wanted clearance is no task to succeed at.
    Draws whose poses are not statically feasible are redrawn (with the same generator, so the
    set is reproducible).
    """
    rng = seeded_rng(seed)
    base = base or base_scenario()
    RR = base.avoidance.safety_radius
    cases = []
    misses = 0
    while len(cases) < n:
        check_misses(misses, MAX_MISSES, len(cases), n, base, f"±{BOX_XY} m × {BOX_Z} m", margin)
        misses += 1
        i = len(cases)
        a = np.array([*rng.uniform(-BOX_XY, BOX_XY, 2), rng.uniform(*BOX_Z)])
        b = np.array([*rng.uniform(-BOX_XY, BOX_XY, 2), rng.uniform(*BOX_Z)])
        seg = b - a
        L = np.linalg.norm(seg)
        if L < 2 * RR + 0.05:
            continue
        s = rng.uniform(RR / L + 0.02, 1 - RR / L - 0.02)
        on = a + s * seg
        perp = np.cross(seg, rng.normal(size=3))
        perp /= np.linalg.norm(perp)
        offset = 0.0 if i % 5 == 0 else rng.uniform(0.0, 0.06)
        moving = i % 2 == 1
        center = on + offset * perp
        velocity = np.zeros(3)
        try:
            sc = base.with_changes(start=[*a, 0, 0, 0], goal=[*b, 0, 0, 0], obstacles=())
            if moving:
                free = simulate(sc, avoidance=False, warn=False)
                tc = _segment_time(free, center)
                speed = rng.uniform(0.05, 0.3)
                direction = np.cross(seg, rng.normal(size=3))
                velocity = speed * direction / np.linalg.norm(direction)
                center = center - tc * velocity
            ob = Obstacle.moving(center, velocity, radius)
            sc.with_changes(obstacles=(ob,))  # validates the start pose against the obstacle
        except CableRobotError:
            continue
        if np.linalg.norm(center - a) < RR or np.linalg.norm(ob.center(base.duration) - b) < RR:
            continue
        if not ends_clear(base, (ob,), a, b, margin):
            continue
        cases.append(
            Case(i, tuple(a), tuple(b), tuple(center), tuple(velocity), offset, moving, radius)
        )
        misses = 0
    return cases


@cache
def _case_base(law):
    """:func:`base_scenario` of ``law``, built and checked once per process: every case derives
    from it (never handed out, so that no caller can change its arrays)."""
    return base_scenario(law=law)


def case_scenario(case, law="guarded"):
    """The scenario of one standard case (what :func:`run_case` simulates)."""
    return _case_base(law).with_changes(
        start=[*case.start, 0, 0, 0],
        goal=[*case.goal, 0, 0, 0],
        obstacles=(Obstacle.moving(case.center, case.velocity, case.radius),),
        name=f"campaign-case{case.index}",
    )


def outcome(result):
    """A campaign row's fields of one run: status, clearances, collision, final error, slack."""
    s, o = result.summary, result.summary["obstacles"]
    return {
        "status": s["status"],
        "min_ee_clearance": o["min_ee_clearance"],
        "min_cable_clearance": o["min_cable_clearance"],
        "collided": o["collided"],
        "first_collision": o["first_collision"],
        "final_error": s["final_position_error_norm"],
        "min_tension": s["min_tension"],
        "slack": bool(s["min_tension"] < 0),
    }


#: the fields of :func:`outcome`, the columns every campaign row carries
OUTCOME_FIELDS = ("status", "min_ee_clearance", "min_cable_clearance", "collided",
                  "first_collision", "final_error", "min_tension", "slack")  # fmt: skip


def _row(case, o):
    """A standard case's row from its outcome (a :func:`cablerobot.batch.simulate_batch` dict)."""
    row = {"index": case.index, "moving": case.moving, "offset": case.offset}
    row.update((k, o[k]) for k in OUTCOME_FIELDS)
    row["success"] = bool(o["ok"] and not row["collided"] and row["final_error"] < 0.01)
    return row


def run_cases(args):
    """Run a chunk ``(cases, law)`` in one batch; returns plain dicts, in order."""
    cases, law = args
    outcomes = simulate_batch([case_scenario(c, law) for c in cases])
    return [_row(c, o) for c, o in zip(cases, outcomes, strict=True)]


def run_case(args):
    """Run one case ``(case, law)``; returns a plain dict."""
    case, law = args
    return run_cases(([case], law))[0]


def chunks(items, n_workers):
    """``items`` cut into consecutive chunks for a batch each: about four per worker, so that a
    slow chunk does not hold the others up, and at most 50 runs each."""
    size = max(1, min(50, -(-len(items) // (4 * max(1, n_workers)))))
    return [items[i : i + size] for i in range(0, len(items), size)]


def run_chunked(func, cases, law, n_workers=None, engine=None, extra=()):
    """``func((chunk, law, *extra))`` over chunks of ``cases`` on the engine; the rows, in case
    order (``extra``: what else every chunk needs, picklable)."""
    size = engine.n_workers if engine is not None else (n_workers or workers())
    parts = pmap(func, [(c, law, *extra) for c in chunks(list(cases), size)], n_workers,
                 engine=engine)  # fmt: skip
    return [row for part in parts for row in part]


def run_campaign(cases, law="guarded", n_workers=None, engine=None):
    """Run every case on ``engine`` (default: this machine's cores, :mod:`cablerobot.engine`),
    in compiled batches (:func:`cablerobot.batch.simulate_batch`); returns the list of per-case
    dicts, in case order."""
    return run_chunked(run_cases, cases, law, n_workers, engine)


def summarize_campaign(results):
    """Success rate and failure counts of a campaign."""
    n = len(results)
    fails = [r for r in results if not r["success"]]
    return {
        "runs": n,
        "successes": n - len(fails),
        "success_rate": (n - len(fails)) / n if n else float("nan"),
        "collisions": sum(r["collided"] for r in results),
        "final_error_over_1cm": sum(r["final_error"] >= 0.01 for r in results),
        "slack_runs": sum(r["slack"] for r in results),
        "statuses": dict(Counter(r["status"] for r in results)),
        "static": sum(not r["moving"] for r in results),
        "static_successes": sum(r["success"] and not r["moving"] for r in results),
        "moving_successes": sum(r["success"] and r["moving"] for r in results),
        "failures": [
            {k: r[k] for k in ("index", "moving", "first_collision", "final_error")} for r in fails
        ],
    }
