"""The harder avoidance campaign: two or three obstacles, a turning one, cables in the way,
and a payload the controller does not know exactly.

Each case draws a start and a goal in ICaSbot's workspace and

1. an obstacle on or near the straight path (up to 4 cm off it), static or crossing the path
   at up to 0.35 m/s when the unobstructed run would pass;
2. a static obstacle beside the sweep of a cable: next to a random cable, part-way along it,
   at a random moment of the unobstructed run, 1–5 cm clear of it then;
3. in half the cases, one wandering through three timed waypoints (turning at each, at up to
   0.35 m/s) near the path, resting after the last;

radii 1.5–3.5 cm. The controller has Section 3.3's weights (Table III, its RR, α and Q_o); the
plant carries 0.1 kg more than the model assumes. A case is a task only where both ends keep
at least 4 cm from every obstacle (end-effector sphere and cables, at the start and at the end
of the run). It succeeds with no collision of the end-effector sphere or any cable and a final
position error at most 1 cm above the same run's without obstacles (the load error leaves one).

Under the barrier filter (``law = "cbf"``) the campaign sets a speed limit (``SPEED_LIMIT``),
a ceiling below the anchors' plane (``CEILING_GAP``) and the refuges' horizon
(``REFUGE_HORIZON``, :mod:`cablerobot.core.refuge`).

Each case's row also carries ``anchor_clearance`` (:func:`anchor_clearance`): how near an
obstacle passes a cable anchor during the run, the one clearance no controller can change. The
rule above does not use it; it tells the cases where an obstacle flies into an anchor.
"""

from dataclasses import dataclass
from functools import cache

import numpy as np

from .batch import simulate_batch
from .campaign import OUTCOME_FIELDS, _icasbot, check_misses, ends_clear, run_chunked
from .campaign import summarize_campaign as _summarize
from .core.rotation import rotation_matrix
from .core.scene import segment_distance
from .errors import CableRobotError
from .obstacles import AvoidanceSettings, Obstacle
from .regulator import LQRSettings
from .scenario import Scenario
from .simulation import simulate
from .validation import seeded_rng

BOX_XY = 0.15
BOX_Z = (0.22, 0.6)
RADII = (0.015, 0.035)
MAX_SPEED = 0.35
#: what both ends keep from every obstacle for a case to count [m]
END_CLEARANCE = 0.04
#: payload the controller's model assumes [kg]
PAYLOAD = 1.0
#: payload the plant carries beyond the model's [kg]
LOAD_ERROR = 0.1
#: a run succeeds with a final position error at most this above its obstacle-free twin's [m]
ERROR_MARGIN = 0.01
#: the barrier filter's speed limit here [m/s]: about 1.3 times the fastest obstacle-free run of
#: these tasks (0.56 m/s over 60 of them), so that a fall the barriers ask for stays slow; chosen
#: over 1.5 m/s on seeds 3, 4-11 and 18-27 (two fewer collisions, not at an anchor, in 3800 cases)
SPEED_LIMIT = 0.75
#: the barrier filter's ceiling here: the end-effector kept this far below the anchors' plane
#: near obstacles [m] (the top of the task box lies 0.22 m below it); taken on seeds 3, 4-11,
#: 18-27 and 31-33 after the flown-up collisions of seeds 31-33 (see the README)
CEILING_GAP = 0.08
#: draws in a row that give no case before the draw gives up (most cost an obstacle-free run).
#: Seed 15's draws take a case about once in 24, and the longest runs without one in seeds 1–5
#: and 15 were 82–216: 2000 is 83 times the mean run, and on a robot the tasks do not fit the
#: draw ends in about a minute instead of never (CoGiRo: 59 s)
MAX_MISSES = 2000
#: the barrier filter's refuge horizon here [s] (an obstacle at the campaign's top speed sweeps
#: 1 m in it); chosen on the tuning seeds among 3 s, 2 s (4–11) and 1 s (4–7)
REFUGE_HORIZON = 3.0


@dataclass(frozen=True)
class HardCase:
    """One random case (plain data, picklable); obstacles as ``(radius, times, points,
    velocity, role)`` with ``role`` one of ``path``, ``cable``, ``wander``."""

    index: int
    start: tuple
    goal: tuple
    obstacles: tuple


def base_scenario(law="guarded", duration=12.0):
    """Table III's controller and avoidance weights, RR and α; model 1 kg, plant 1.1 kg."""
    return Scenario(
        robot=_icasbot(),
        start=[0.05, 0.0, 0.45, 0, 0, 0],
        goal=[0.0, 0.0, 0.3, 0, 0, 0],
        duration=duration,
        regulator=LQRSettings(
            q_pos=[1, 1, 200, 1, 1, 1], q_vel=[0.11, 0.11, 20, 0.11, 0.11, 0.11], r=1.0
        ),
        payload=PAYLOAD + LOAD_ERROR,
        model_payload=PAYLOAD,
        avoidance=AvoidanceSettings(
            safety_radius=0.25,
            alpha=1.0,
            weights=LQRSettings(10.0, 30.0, 1.0),
            law=law,
            speed_limit=SPEED_LIMIT,
            ceiling_gap=CEILING_GAP if law == "cbf" else None,
            refuge_horizon=REFUGE_HORIZON if law == "cbf" else 0.0,
        ),
        name="campaign-hard",
    )


def obstacles_of(case):
    """The case's :class:`Obstacle` objects."""
    return tuple(Obstacle(r, list(t), [list(p) for p in pts], list(v), role)
                 for r, t, pts, v, role in case.obstacles)  # fmt: skip


@cache
def _case_base(law):
    """:func:`base_scenario` of ``law``, built and checked once per process (never handed out)."""
    return base_scenario(law)


def case_scenario(case, law="guarded"):
    """The scenario of one hard case (what :func:`run_case` simulates)."""
    return _case_base(law).with_changes(
        start=[*case.start, 0, 0, 0], goal=[*case.goal, 0, 0, 0], obstacles=obstacles_of(case),
        name=f"campaign-hard-case{case.index}",
    )  # fmt: skip


def _unit(rng):
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def _perp(rng, axis):
    v = np.cross(axis, _unit(rng))
    return v / np.linalg.norm(v)


def _path_obstacle(rng, a, b, free, radius):
    seg = b - a
    center = a + rng.uniform(0.3, 0.7) * seg + rng.uniform(0.0, 0.04) * _perp(rng, seg)
    if rng.uniform() < 0.5:
        return (radius, (0.0,), (tuple(center),), (0.0, 0.0, 0.0), "path")
    k = int(np.argmin(np.linalg.norm(free.X[:, :3] - center, axis=1)))
    v = rng.uniform(0.05, MAX_SPEED) * _perp(rng, seg)
    start = center - free.t[k] * v
    return (radius, (0.0,), (tuple(start),), tuple(v), "path")


def _cable_obstacle(rng, robot, free, radius):
    k = int(rng.integers(int(0.1 * len(free.t)), int(0.6 * len(free.t))))
    X = free.X[k]
    i = int(rng.integers(robot.n_cables))
    tip = X[:3] + rotation_matrix(X[3:6]) @ robot.attachments[i]
    u = rng.uniform(0.3, 0.8)
    point = robot.anchors[i] + u * (tip - robot.anchors[i])
    side = _perp(rng, tip - robot.anchors[i])
    center = point + (radius + rng.uniform(0.01, 0.05)) * side
    return (radius, (0.0,), (tuple(center),), (0.0, 0.0, 0.0), "cable")


def _wander_obstacle(rng, a, b, radius):
    p = a + rng.uniform(0.2, 0.8) * (b - a) + rng.uniform(0.05, 0.12) * _perp(rng, b - a)
    t = rng.uniform(0.0, 2.0)
    times, points = [t], [p]
    for _ in range(2):  # two turns
        leg = rng.uniform(0.05, 0.2)
        p = p + leg * _unit(rng)
        t = t + leg / rng.uniform(0.05, MAX_SPEED)
        times.append(t)
        points.append(p)
    return (radius, tuple(times), tuple(map(tuple, points)), (0.0, 0.0, 0.0), "wander")


def draw_cases(n, seed=20261214, base=None, clear=END_CLEARANCE):
    """Draw ``n`` hard cases (see the module docstring); reproducible for a seed.

    Draws that cannot be set up (an infeasible start, an obstacle over an end) or whose ends
    keep less than ``clear`` from an obstacle are redrawn with the same generator.
    """
    rng = seeded_rng(seed)
    base = base or base_scenario()
    robot = base.robot
    cases = []
    misses = 0
    while len(cases) < n:
        check_misses(misses, MAX_MISSES, len(cases), n, base, f"±{BOX_XY} m × {BOX_Z} m", clear)
        misses += 1
        a = np.array([*rng.uniform(-BOX_XY, BOX_XY, 2), rng.uniform(*BOX_Z)])
        b = np.array([*rng.uniform(-BOX_XY, BOX_XY, 2), rng.uniform(*BOX_Z)])
        if np.linalg.norm(b - a) < 0.15:
            continue
        wander = rng.uniform() < 0.5
        try:
            sc = base.with_changes(start=[*a, 0, 0, 0], goal=[*b, 0, 0, 0], obstacles=())
            free = simulate(sc, avoidance=False, warn=False)
            obs = [_path_obstacle(rng, a, b, free, rng.uniform(*RADII)),
                   _cable_obstacle(rng, robot, free, rng.uniform(*RADII))]  # fmt: skip
            case = _valid(len(cases), a, b, obs, sc, base, clear)
            if wander and case is not None:
                # the wanderer is drawn again until it fits (dropping the whole case instead
                # would leave the three-obstacle cases rare); twenty misses drop the case
                case = None
                for _ in range(20):
                    third = _wander_obstacle(rng, a, b, rng.uniform(*RADII))
                    case = _valid(len(cases), a, b, [*obs, third], sc, base, clear)
                    if case is not None:
                        break
        except CableRobotError:
            continue
        if case is not None:
            cases.append(case)
            misses = 0
    return cases


def _valid(index, a, b, obs, sc, base, clear):
    """The case, or None where its start overlaps an obstacle or an end keeps < ``clear``."""
    case = HardCase(index, tuple(a), tuple(b), tuple(obs))
    objects = obstacles_of(case)
    try:
        sc.with_changes(obstacles=objects)  # validates the start against the obstacles
    except CableRobotError:
        return None
    return case if ends_clear(base, objects, a, b, clear) else None


def anchor_clearance(obstacles, anchors, duration):
    """Least clearance of any obstacle to any cable anchor over ``[0, duration]`` [m].

    Every cable from an anchor starts there, whatever the pose: at an obstacle's nearest pass of
    an anchor no motion of the robot keeps that anchor's cables clearer than this (and the
    barrier filter leaves a cable's stretch next to its anchor unguarded, ``t_min``). It is the
    one clearance of a case that the controller cannot change.

    Parameters
    ----------
    obstacles : sequence of Obstacle
        Spheres on piecewise-linear paths (at rest before the first waypoint, on at the final
        velocity after the last).
    anchors : ndarray, shape (n, 3)
        Cable anchors, world frame [m].
    duration : float
        The run's length [s].
    """
    anchors = np.asarray(anchors, float)
    least = np.inf
    for ob in obstacles:
        t, pts = np.asarray(ob.times, float), np.asarray(ob.points, float)
        legs = [(pts[0], pts[0])]  # at rest until the first waypoint
        for k in range(len(t) - 1):
            if t[k] >= duration:
                break
            s = min(1.0, (duration - t[k]) / (t[k + 1] - t[k]))
            legs.append((pts[k], pts[k] + s * (pts[k + 1] - pts[k])))
        if t[-1] < duration:
            legs.append((pts[-1], pts[-1] + (duration - t[-1]) * np.asarray(ob.velocity, float)))
        for p, q in legs:
            for a in anchors:
                least = min(least, segment_distance(p, q, a) - ob.radius)
    return float(least)


def _head(case):
    """A hard case's own fields, the first of its row."""
    base = _case_base("guarded")  # the robot and the run's length, whatever the law
    return {
        "index": case.index,
        "moving": any(
            role != "cable" and (len(t) > 1 or any(v)) for _, t, _, v, role in case.obstacles
        ),
        "obstacles": len(case.obstacles),
        "anchor_clearance": anchor_clearance(obstacles_of(case), base.robot.anchors, base.duration),
    }


def judged_rows(heads, scenarios):
    """Each of ``scenarios`` and its obstacle-free twin run in compiled batches, and judged by
    :func:`succeeds`: row ``i`` is ``heads[i]`` (the case's own fields), then the run's
    outcome fields, its twin's final error (``free_final_error``) and ``success``."""
    scenarios = list(scenarios)
    outcomes = simulate_batch(scenarios + [sc.with_changes(obstacles=()) for sc in scenarios])
    k = len(scenarios)
    rows = []
    for i, head in enumerate(heads):
        o, free = outcomes[i], outcomes[k + i]
        row = dict(head)
        row.update((f, o[f]) for f in OUTCOME_FIELDS)
        row["free_final_error"] = free["final_error"]
        row["success"] = succeeds(o["ok"], row["collided"], row["final_error"],
                                  free["final_error"])  # fmt: skip
        rows.append(row)
    return rows


def succeeds(completed, collided, final_error, free_final_error):
    """The hard campaign's rule for one run: it completed, nothing collided, and its final
    position error [m] is at most ``ERROR_MARGIN`` above its obstacle-free twin's."""
    return bool(completed and not collided and final_error <= free_final_error + ERROR_MARGIN)


def run_cases(args):
    """Run a chunk ``(cases, law)`` and the cases' obstacle-free twins in compiled batches;
    returns plain dicts, in order."""
    cases, law = args
    return judged_rows([_head(c) for c in cases], [case_scenario(c, law) for c in cases])


def run_case(args):
    """Run one case ``(case, law)`` and its obstacle-free twin; returns a plain dict."""
    case, law = args
    return run_cases(([case], law))[0]


def summarize_campaign(results):
    """:func:`cablerobot.campaign.summarize_campaign` of hard-campaign rows, and its anchor
    fly-ins: each failure carries its ``anchor_clearance``, and ``anchor_collisions`` counts the
    collisions at which an obstacle's sphere reaches over a cable anchor (``anchor_clearance ≤
    0``). Every cable starts at its anchor, whatever the pose, so no controller avoids those;
    they are counted as the task rule counts them, as collisions, and named so that a reader
    can tell them apart."""
    summary = _summarize(results)
    by_index = {r["index"]: r for r in results}
    for f in summary["failures"]:
        row = by_index[f["index"]]
        f["anchor_clearance"] = row["anchor_clearance"]
        f["at_anchor"] = collided_at_anchor(row)
    summary["anchor_collisions"] = sum(collided_at_anchor(r) for r in results)
    return summary


def collided_at_anchor(row):
    """Whether a case's row collided with an obstacle whose sphere reaches over a cable anchor
    (``anchor_clearance ≤ 0``): the rule :func:`summarize_campaign` counts and marks."""
    return bool(row["collided"] and row["anchor_clearance"] <= 0.0)


def run_campaign(cases, law="guarded", n_workers=None, engine=None):
    """Run every case on ``engine`` (default this machine's cores), in compiled batches;
    per-case dicts in order."""
    return run_chunked(run_cases, cases, law, n_workers, engine)
