"""The avoidance laws on robots other than ICaSbot: one obstacle beside random moves.

Run: ``python tools/other_robots_probe.py ROBOT [--runs N] [--seed S] [--law cbf|guarded]
[--duration T] [--alpha A] [--alpha-distance centre|sphere] [--crossing V]``. The campaigns
(``cablerobot campaign``) draw ICaSbot's tasks, which do not fit a larger platform; this probe
draws tasks scaled to the robot instead. Each case moves the end-effector 0.3 m from the
robot's home pose in a random direction, with one sphere (radius 2–5 cm) beside the straight
path's midpoint, 0–5 cm outside the end-effector sphere's sweep there: static, or with
``--crossing V`` crossing the path at up to V m/s and stopping beyond it. A case counts only
where both ends keep 4 cm from the sphere (end-effector sphere and cables), and it succeeds, as
in the hard campaign, with no collision and a final position error at most 1 cm above its
obstacle-free twin's.

The controller is the hard campaign's: Table III's weights, a model 0.1 kg short of the
plant's payload, and under ``law = "cbf"`` its 0.75 m/s speed limit and 3 s refuges (no
ceiling: a fully constrained robot has anchors below the workspace). The safety sphere is
the end-effector sphere's radius plus 0.25 m (ICaSbot's RR), since the laws measure it from
the end-effector's centre.
"""

import argparse
import dataclasses
import time

import numpy as np

import cablerobot as cr
from cablerobot import campaign_hard as ch
from cablerobot.campaign import ends_clear
from cablerobot.obstacles import ALPHA_DISTANCES, Obstacle

MOVE = 0.3  # [m]
END_CLEARANCE = ch.END_CLEARANCE  # [m], the hard campaign's


def base_scenario(robot, law, duration, alpha, alpha_distance="centre"):
    """The probe's scenario on ``robot``, at rest at its home pose: the hard campaign's
    (:func:`cablerobot.campaign_hard.base_scenario`) without its ceiling, with the safety
    sphere grown by the end-effector sphere's radius, ``alpha`` as ``c_α`` and
    ``alpha_distance`` as the avoidance settings'."""
    hard = ch.base_scenario(law, duration)
    avoidance = dataclasses.replace(hard.avoidance, safety_radius=robot.ee_radius + 0.25,
                                    alpha=alpha, alpha_distance=alpha_distance,
                                    ceiling_gap=None)  # fmt: skip
    home = np.asarray(robot.home_pose, float)
    return hard.with_changes(robot=robot, start=home, goal=home, avoidance=avoidance,
                             name="other-robots-probe")  # fmt: skip


def draw_case(rng, base, crossing=0.0):
    """One case's scenario, or None where it is no task (an end too near the sphere, or a
    pose the robot cannot hold).

    ``crossing`` > 0: the sphere is not static but crosses the path, at a speed drawn in
    [0.2, 1] × ``crossing`` [m/s], across the side it lies on: it passes its static place at
    a moment drawn in [0.5, 2] s, goes on through the path's midpoint and stops at the mirror
    of that place (the draws of a static case are not changed by it)."""
    robot = base.robot
    home = base.start
    way = rng.normal(size=3)
    way /= np.linalg.norm(way)
    goal = home.copy()
    goal[:3] += MOVE * way
    side = np.cross(way, rng.normal(size=3))
    side /= np.linalg.norm(side)
    radius = rng.uniform(0.02, 0.05)
    mid = 0.5 * (home[:3] + goal[:3])
    beside = mid + (robot.ee_radius + radius + rng.uniform(0.0, 0.05)) * side
    if crossing <= 0.0:
        ob = Obstacle.moving(beside, np.zeros(3), radius)
    else:
        # at rest from where it stops, the mirror of its static place across the path: moving
        # on, it would sweep a large robot's other cables for the rest of the run
        speed = rng.uniform(0.2, 1.0) * crossing
        t_pass = rng.uniform(0.5, 2.0)
        mirror = 2.0 * mid - beside
        t_stop = t_pass + np.linalg.norm(beside - mirror) / speed
        ob = Obstacle.path([0.0, t_stop], [beside + speed * t_pass * side, mirror], radius)
    try:
        sc = base.with_changes(goal=goal, obstacles=(ob,))
    except cr.CableRobotError:
        return None
    return sc if ends_clear(sc, (ob,), home[:3], goal[:3], END_CLEARANCE) else None


def run_probe(robot, runs, seed, law="cbf", duration=16.0, alpha=1.0, alpha_distance="centre",
              crossing=0.0):  # fmt: skip
    """Run ``runs`` cases (``crossing`` as in :func:`draw_case`); returns a dict of counts and
    the failures' final errors [m]."""
    rng = np.random.default_rng(seed)
    base = base_scenario(robot, law, duration, alpha, alpha_distance)
    out = {"cases": 0, "successes": 0, "collisions": 0, "failures": []}
    while out["cases"] < runs:
        sc = draw_case(rng, base, crossing)
        if sc is None:
            continue
        try:
            free = cr.simulate(sc, avoidance=False, warn=False)
            run = cr.simulate(sc, warn=False)
        except cr.CableRobotError:
            continue  # a start the controller cannot hold: no task
        out["cases"] += 1
        s = run.summary
        collided = bool(s["obstacles"].get("collided", False))
        error = s["final_position_error_norm"]
        if ch.succeeds(s["completed"], collided, error, free.summary["final_position_error_norm"]):
            out["successes"] += 1
        else:
            out["collisions"] += collided
            out["failures"].append(round(error, 4))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("robot", help="a bundled robot's name or a robot file")
    ap.add_argument("--runs", type=int, default=100, help="cases (default 100)")
    ap.add_argument("--seed", type=int, default=1, help="random seed (default 1)")
    ap.add_argument("--law", choices=("cbf", "guarded"), default="cbf")
    ap.add_argument("--duration", type=float, default=16.0, help="run length [s] (default 16)")
    ap.add_argument("--alpha", type=float, default=1.0, help="c_α of α(d) (default 1, Table III)")
    where_help = "the d of α(d): from the end-effector's centre (default) or its sphere"
    ap.add_argument("--alpha-distance", choices=ALPHA_DISTANCES, default="centre", help=where_help)
    cross_help = "the sphere crosses the path at up to this speed [m/s] (default 0: static)"
    ap.add_argument("--crossing", type=float, default=0.0, help=cross_help)
    args = ap.parse_args()
    if not args.crossing >= 0.0:
        ap.error(f"--crossing: must be a speed of 0 or more [m/s], got {args.crossing}")
    t0 = time.perf_counter()
    out = run_probe(cr.load_robot(args.robot), args.runs, args.seed, args.law, args.duration,
                    args.alpha, args.alpha_distance, args.crossing)  # fmt: skip
    sphere = f"crossing at up to {args.crossing:g} m/s" if args.crossing else "static"
    print(f"{args.robot}, law {args.law}, alpha {args.alpha:g} from the {args.alpha_distance}, "
          f"seed {args.seed}, {sphere}, {args.duration:g} s: {out['successes']} / "
          f"{out['cases']} successes, {out['collisions']} collisions "
          f"({time.perf_counter() - t0:.0f} s)")  # fmt: skip
    if out["failures"]:
        print("failures' final errors [m]:", sorted(out["failures"]))


if __name__ == "__main__":
    main()
