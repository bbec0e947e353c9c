"""What happened in one run with obstacles, sample by sample: the timeline of a failure file.

Run: ``python tools/failure_timeline.py FILE [--every S] [--until T] [--no-free]``. ``FILE``
is a scenario file, such as those ``cablerobot campaign --save-failures DIR`` writes (each
reproduces one failed case). The run is simulated again and printed every ``S`` seconds (0.1 by
default) up to ``T`` (the first collision, or the run's end): the end-effector's position
[m] and speed [m/s], the least clearance [cm] and the part that has it (the end-effector
sphere or a cable, and the obstacle), how many commanded tensions sit at the barrier
filter's tension floor and the largest one [N], and where the command steered (``goal``,
or the refuge or via pose it steered to instead, :mod:`cablerobot.core.refuge`). Below the
table: each change of that target, and the outcome against the campaigns' rule (no
collision, and a final error at most 1 cm above the obstacle-free twin's; ``--no-free``
skips the twin).

This is how the README's collisions were classed (pushed up, chased, squeezed, falls): the
columns show a part held at its barrier, the robot rising to the anchors' plane or running
past the speed limit, and the tension floor binding.
"""

import argparse

import numpy as np

import cablerobot as cr
from cablerobot.campaign_hard import ERROR_MARGIN, succeeds
from cablerobot.scenario_file import load_scenario

#: a commanded tension within this of the floor counts as at the floor [N]
AT_FLOOR = 0.05


def least_clearance(result, k):
    """The least clearance at sample ``k`` [m] and the part that has it, as
    ``(clearance, part, obstacle)``: ``part`` is ``"end-effector"`` or ``"cable i"``,
    ``obstacle`` 1-based (the numbering of the run's summary)."""
    ee = result.avoidance["ee_clearance"][k]
    cab = result.avoidance["cable_clearance"][k]
    je = int(np.argmin(ee))
    jc, ic = np.unravel_index(np.argmin(cab), cab.shape)
    if ee[je] <= cab[jc, ic]:
        return float(ee[je]), "end-effector", je + 1
    return float(cab[jc, ic]), f"cable {ic + 1}", int(jc) + 1


def steered(target, goal):
    """``"goal"`` where the position steered to is the goal's, else ``"refuge/via"``."""
    return "goal" if np.array_equal(target, goal[:3]) else "refuge/via"


def target_changes(result, goal):
    """``(time, target, label)`` at the run's start and at every change of the position the
    command steered to; ``label`` is ``"goal"`` where it is the goal, else ``"refuge/via"``."""
    target = result.avoidance["target"]
    moved = np.flatnonzero(np.any(target[1:] != target[:-1], axis=1)) + 1
    out = []
    for k in (0, *moved.tolist()):
        out.append((float(result.t[k]), target[k].copy(), steered(target[k], goal)))
    return out


def timeline(result, scenario, every=0.1, until=None):
    """Rows of the timeline (dicts, one every ``every`` seconds up to ``until`` [s]; default:
    the first collision, or the run's end, whose sample is always the last row)."""
    if not scenario.obstacles:
        raise ValueError(f"scenario {scenario.name!r} has no obstacle: no timeline to give")
    if not every > 0:
        raise ValueError(f"every must be > 0 s, got {every}")
    t = result.t
    first = result.summary["obstacles"]["first_collision_time"]
    if until is not None:
        end = until
    elif first is not None:
        end = first
    else:
        end = float(t[-1])
    k_end = min(int(np.searchsorted(t, end - 1e-9)), len(t) - 1)
    step = max(1, round(every / scenario.dt))
    floor = scenario.avoidance.tension_floor if scenario.avoidance else 0.0
    rows = []
    for k in sorted({*range(0, k_end + 1, step), k_end}):
        clear, part, obstacle = least_clearance(result, k)
        Tc = result.tensions_cmd[k]
        rows.append({
            "t": float(t[k]),
            "position": result.X[k, :3].copy(),
            "speed": float(np.linalg.norm(result.Xd[k, :3])),
            "clearance": clear,
            "part": part,
            "obstacle": obstacle,
            "at_floor": int(np.sum(Tc <= floor + AT_FLOOR)),
            "max_tension": float(Tc.max()),
            "steered": steered(result.avoidance["target"][k], scenario.goal),
        })  # fmt: skip
    return rows


def outcome(result, free):
    """The hard campaign's verdict on a run (:func:`cablerobot.campaign_hard.succeeds`):
    ``(success, text)``; ``free`` is its obstacle-free twin's result, or None (then only the
    collision and the run's status are judged)."""
    error = result.summary["final_position_error_norm"]
    s = result.summary["obstacles"]
    if s["collided"]:
        return False, f"collision: {s['first_collision']} at {s['first_collision_time']:.3f} s"
    if not result.ok:
        return False, f"the run ended early: {result.summary['status']}"
    if free is None:
        return True, f"no collision; final error {error:.4f} m"
    free_error = free.summary["final_position_error_norm"]
    ok = succeeds(result.ok, False, error, free_error)
    verdict = "success" if ok else "final error too large"
    return ok, f"{verdict}: final error {error:.4f} m (allowed {free_error + ERROR_MARGIN:.4f} m)"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file", help="scenario file (e.g. one written by --save-failures)")
    ap.add_argument("--every", type=float, default=0.1, help="row spacing [s] (default 0.1)")
    ap.add_argument("--until", type=float, default=None, help="last time shown [s]")
    ap.add_argument("--no-free", action="store_true", help="skip the obstacle-free twin")
    args = ap.parse_args()
    if not args.every > 0:
        ap.error(f"--every must be > 0, got {args.every}")
    sc = load_scenario(args.file)
    result = cr.simulate(sc, warn=False)
    print(f"{sc.name}: {sc.description or sc.title}")
    head = "t    x       y       z      speed  clearance  part             floor  T max  steered"
    print("    " + head)
    for r in timeline(result, sc, args.every, args.until):
        x, y, z = r["position"]
        print(f"{r['t']:6.3f} {x:7.3f} {y:7.3f} {z:7.3f}  {r['speed']:5.2f}  "
              f"{100 * r['clearance']:7.2f} cm  {r['part'] + ' / ' + str(r['obstacle']):15s}  "
              f"{r['at_floor']:5d}  {r['max_tension']:5.0f}  {r['steered']}")  # fmt: skip
    print("target:")
    for t, target, label in target_changes(result, sc.goal):
        print(f"  from {t:6.3f} s  {label:10s} {np.round(target, 3).tolist()}")
    free = None if args.no_free else cr.simulate(sc.with_changes(obstacles=()), warn=False)
    print(outcome(result, free)[1])


if __name__ == "__main__":
    main()
