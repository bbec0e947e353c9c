"""The avoidance campaign on any robot: one obstacle beside short moves from the home pose.

The standard and hard campaigns (:mod:`cablerobot.campaign`, :mod:`cablerobot.campaign_hard`)
draw ICaSbot's tasks: its task box, obstacles of a few centimetres, paths of a few tens of
centimetres. A larger platform does not fit them (on CoGiRo, whose end-effector sphere has a
radius of 0.98 m, every such obstacle overlaps the sphere at an end). This campaign draws
tasks scaled to the robot instead. Each case

1. moves the end-effector ``MOVE`` (0.3 m) from the robot's home pose in a random direction,
   at the home orientation;
2. puts one sphere of radius ``RADII`` (2–5 cm) beside the straight path's midpoint, 0–5 cm
   outside the end-effector sphere's sweep there, on a random side;
3. with a crossing speed ``V`` > 0 (:class:`RobotCampaign`), lets that sphere cross the path
   instead, at a speed drawn in [0.2, 1] × ``V``: it passes its static place at a moment drawn
   in [0.5, 2] s, goes on through the path's midpoint and rests at the mirror of its static
   place, as far outside the sweep on the other side (moving on, it would sweep a large
   robot's other cables for the rest of the run).

A case is a task only where both ends keep ``END_CLEARANCE`` (4 cm, the hard campaign's) from
the sphere (end-effector sphere and cables). The controller is the hard campaign's
(:func:`cablerobot.campaign_hard.base_scenario`): Table III's weights, a payload of 1 kg as
the model knows it and 0.1 kg more on the plant (both settings of :class:`RobotCampaign`, as a
1 kg payload suits ICaSbot but not every robot) and, under ``law = "cbf"``, its speed limit
and refuges, but no ceiling (a fully constrained robot has anchors below its workspace).
The safety sphere is the end-effector sphere's radius plus ``SENSING`` (0.25 m, ICaSbot's
RR), since the laws measure it from the end-effector's centre. A run succeeds as in the hard
campaign (:func:`cablerobot.campaign_hard.succeeds`): it completes, nothing collides, and its
final position error is at most 1 cm above its obstacle-free twin's.
"""

import math
from dataclasses import dataclass, replace

import numpy as np

from . import campaign_hard as ch
from .campaign import ends_clear, run_chunked
from .errors import CableRobotError, ConfigError, WrenchInfeasibleError
from .obstacles import Obstacle
from .robot import Robot
from .validation import seeded_rng

#: how far each case moves the end-effector from the home pose [m]
MOVE = 0.3
#: radii of the drawn spheres [m]
RADII = (0.02, 0.05)
#: how far outside the end-effector sphere's sweep the sphere lies at the midpoint [m]
BESIDE = (0.0, 0.05)
#: the safety sphere's reach beyond the end-effector sphere [m] (ICaSbot's RR)
SENSING = 0.25
#: what both ends keep from the sphere for a case to count [m]
END_CLEARANCE = ch.END_CLEARANCE
#: a run's length [s]
DURATION = 16.0
#: a crossing sphere's speed, as a share of the campaign's crossing speed
SPEED_SHARE = (0.2, 1.0)
#: when a crossing sphere passes its static place [s]
PASS_TIME = (0.5, 2.0)
#: draws in a row that give no case before the draw gives up (the hard campaign's)
MAX_MISSES = ch.MAX_MISSES


@dataclass(frozen=True)
class RobotCampaign:
    """What a robot campaign draws on and runs with (picklable: its chunks carry it).

    Parameters
    ----------
    robot : Robot
    crossing : float
        0: the sphere is static; > 0: it crosses the path at up to this speed [m/s].
    alpha : float
        ``c_α`` of the temporary set points' distance α(d) (Table III: 1).
    alpha_distance : {"centre", "sphere"}
        Where α(d)'s ``d`` is measured from (:class:`cablerobot.obstacles.AvoidanceSettings`).
    duration : float
        Each run's length [s].
    slide_hand : bool
        The avoidance setting of that name
        (:class:`cablerobot.obstacles.AvoidanceSettings`; off, as by default).
    payload : float
        The payload the controller's model assumes [kg] (the hard campaign's 1 kg).
    load_error : float
        How much more the plant carries [kg] (the hard campaign's 0.1 kg).
    """

    robot: Robot
    crossing: float = 0.0
    alpha: float = 1.0
    alpha_distance: str = "centre"
    duration: float = DURATION
    slide_hand: bool = False
    payload: float = ch.PAYLOAD
    load_error: float = ch.LOAD_ERROR

    def __post_init__(self):
        if not isinstance(self.robot, Robot):
            raise ConfigError(f"robot campaign: robot must be a Robot, got {type(self.robot)}")
        if not (math.isfinite(self.crossing) and self.crossing >= 0.0):
            raise ConfigError(f"crossing: must be a speed of 0 or more [m/s], got {self.crossing}")
        if not (math.isfinite(self.duration) and self.duration > 0.0):
            raise ConfigError(f"duration: must be a positive time [s], got {self.duration}")
        for key in ("payload", "load_error"):
            value = getattr(self, key)
            if not (math.isfinite(value) and value >= 0.0):
                raise ConfigError(f"{key}: must be a mass of 0 or more [kg], got {value}")
        # the avoidance settings (alpha, alpha_distance, slide_hand) are checked where they
        # are used, and the home pose against the payload: here, not at the first draw
        base_scenario(self)


@dataclass(frozen=True)
class RobotCase:
    """One random case (plain data): the goal's position [m] and the sphere as
    ``(radius, times, points, velocity, role)``, as :class:`cablerobot.campaign_hard.HardCase`
    stores its obstacles (``role`` ``"beside"`` or ``"crossing"``)."""

    index: int
    goal: tuple
    obstacles: tuple


def base_scenario(settings, law="cbf"):
    """The campaign's scenario on ``settings.robot``, at rest at its home pose (see the module
    docstring)."""
    robot = settings.robot
    hard = ch.base_scenario(law, settings.duration)
    avoidance = replace(hard.avoidance, safety_radius=robot.ee_radius + SENSING,
                        alpha=settings.alpha, alpha_distance=settings.alpha_distance,
                        ceiling_gap=None, slide_hand=settings.slide_hand)  # fmt: skip
    home = np.asarray(robot.home_pose, float)
    try:
        return hard.with_changes(robot=robot, start=home, goal=home, avoidance=avoidance,
                                 payload=settings.payload + settings.load_error,
                                 model_payload=settings.payload,
                                 name="campaign-robot")  # fmt: skip
    except WrenchInfeasibleError as exc:
        raise WrenchInfeasibleError(
            f"robot campaign: every case starts at the home_pose of robot {robot.name!r}, "
            f"which cannot hold the campaign's payload ({settings.payload:g} kg for the model, "
            f"{settings.payload + settings.load_error:g} kg for the plant; --payload and "
            f"--load-error set them): {exc}"
        ) from exc


#: the case's :class:`Obstacle` objects (stored as the hard campaign's)
obstacles_of = ch.obstacles_of


def _packed(ob, role):
    return (ob.radius, tuple(ob.times), tuple(map(tuple, ob.points)), tuple(ob.velocity), role)


def draw_case(rng, index, base, crossing=0.0):
    """One case drawn with ``rng`` on ``base`` (:func:`base_scenario`), or None where it is no
    task (an end too near the sphere, or a goal the robot cannot hold)."""
    robot = base.robot
    home = base.start
    way = rng.normal(size=3)
    way /= np.linalg.norm(way)
    goal = home.copy()
    goal[:3] += MOVE * way
    side = np.cross(way, rng.normal(size=3))
    side /= np.linalg.norm(side)
    radius = rng.uniform(*RADII)
    mid = 0.5 * (home[:3] + goal[:3])
    beside = mid + (robot.ee_radius + radius + rng.uniform(*BESIDE)) * side
    if crossing <= 0.0:
        ob, role = Obstacle.moving(beside, np.zeros(3), radius), "beside"
    else:
        speed = rng.uniform(*SPEED_SHARE) * crossing
        t_pass = rng.uniform(*PASS_TIME)
        mirror = 2.0 * mid - beside
        t_stop = t_pass + np.linalg.norm(beside - mirror) / speed
        ob = Obstacle.path([0.0, t_stop], [beside + speed * t_pass * side, mirror], radius)
        role = "crossing"
    try:
        base.with_changes(goal=goal, obstacles=(ob,))  # validates the goal and the start
    except CableRobotError:
        return None
    if not ends_clear(base, (ob,), home[:3], goal[:3], END_CLEARANCE):
        return None
    return RobotCase(index, tuple(goal[:3]), (_packed(ob, role),))


def draw_cases(n, settings, seed=1):
    """Draw ``n`` cases for ``settings`` (a :class:`RobotCampaign`); reproducible for a seed.

    Raises
    ------
    ConfigError
        ``MAX_MISSES`` draws in a row gave no task (the robot's home pose too near every
        sphere drawn, or no move from it the robot can hold).
    """
    rng = seeded_rng(seed)
    base = base_scenario(settings)  # the draw does not depend on the law
    cases, misses = [], 0
    while len(cases) < n:
        if misses >= MAX_MISSES:
            raise ConfigError(
                f"robot campaign: no valid case in {MAX_MISSES} draws in a row ({len(cases)} "
                f"of {n} drawn) on robot {settings.robot.name!r}: every {MOVE} m move from its "
                "home pose was a pose it cannot hold, or an end (the start at t = 0, the goal at "
                f"the run's end) was within {END_CLEARANCE:g} m of the sphere"
            )
        case = draw_case(rng, len(cases), base, settings.crossing)
        misses = 0 if case is not None else misses + 1
        if case is not None:
            cases.append(case)
    return cases


def case_scenario(case, settings, law="cbf", base=None):
    """The scenario of one case (what :func:`run_cases` simulates); ``base``, if given, is
    :func:`base_scenario` of ``settings`` and ``law``, built once for many cases."""
    base = base or base_scenario(settings, law)
    return base.with_changes(goal=[*case.goal, *base.start[3:]], obstacles=obstacles_of(case),
                             name=f"campaign-robot-case{case.index}")  # fmt: skip


def _head(case, settings):
    """A case's own fields, the first of its row."""
    return {"index": case.index, "moving": case.obstacles[0][4] == "crossing", "obstacles": 1,
            "anchor_clearance": ch.anchor_clearance(obstacles_of(case), settings.robot.anchors,
                                                    settings.duration)}  # fmt: skip


def run_cases(args):
    """Run a chunk ``(cases, law, settings)`` and the cases' obstacle-free twins in compiled
    batches; returns plain dicts, in order."""
    cases, law, settings = args
    base = base_scenario(settings, law)
    return ch.judged_rows([_head(c, settings) for c in cases],
                          [case_scenario(c, settings, law, base) for c in cases])  # fmt: skip


def run_campaign(cases, settings, law="cbf", n_workers=None, engine=None):
    """Run every case on ``engine`` (default this machine's cores), in compiled batches;
    per-case dicts in order (summarise them with
    :func:`cablerobot.campaign_hard.summarize_campaign`)."""
    return run_chunked(run_cases, cases, law, n_workers, engine, (settings,))


summarize_campaign = ch.summarize_campaign
