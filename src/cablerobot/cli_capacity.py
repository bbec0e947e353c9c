"""The ``workspace`` and ``dlcc`` commands: what a robot can hold, where, and with which gains."""

import sys
from pathlib import Path

import numpy as np

from .cli_resources import open_engine, open_out_dir
from .errors import ConfigError
from .output import csv_text, write_json, write_text


def _default_box(robot):
    """A grid box inside the anchors' bounding box (for a suspended robot, below the anchors)."""
    lo, hi = robot.anchors.min(axis=0), robot.anchors.max(axis=0)
    for k in range(3):
        if hi[k] - lo[k] < 1e-9:  # all anchors in one plane: the workspace hangs below it
            far = 2.0 * robot.home_pose[k] - lo[k]
            lo[k], hi[k] = min(lo[k], far), max(hi[k], far)
    pad = 0.1 * (hi - lo)
    return lo + pad, hi - pad


def cmd_workspace(args):
    from . import plots
    from .robot_file import load_robot
    from .workspace import dlcc_map, grid_poses, wrench_feasible_workspace

    robot = load_robot(args.robot)
    out = open_out_dir(args.out, Path("runs") / f"{robot.name}-workspace")
    lo, hi = _default_box(robot)
    if args.box:
        lo, hi = np.array(args.box[0::2], float), np.array(args.box[1::2], float)
        if np.any(hi < lo):
            raise ConfigError(f"--box: each max must be ≥ its min, got {args.box}")
    nx, ny, nz = args.grid
    if min(args.grid) < 1:
        raise ConfigError(f"--grid: needs at least one point per axis, got {args.grid}")
    # one point on an axis is the box's middle there (linspace would give its min)
    axes = [np.linspace(a, b, k) if k > 1 else np.array([0.5 * (a + b)])
            for a, b, k in zip(lo, hi, (nx, ny, nz), strict=True)]  # fmt: skip
    poses = grid_poses(robot, *axes, orientation=args.orientation)
    eng = open_engine(args)
    wmap = wrench_feasible_workspace(robot, poses, payload=args.payload, engine=eng)
    rows = wmap.rows()
    write_text(out / "workspace.csv", csv_text(list(rows[0]), [list(r.values()) for r in rows]))
    plots.plot_workspace(wmap, robot, out / "workspace.png")
    plots.plot_workspace_3d(wmap, robot, out / "workspace_3d.png")
    print(f"workspace     {int(wmap.feasible.sum())} of {len(rows)} poses wrench-feasible "
          f"(payload {args.payload:g} kg)")  # fmt: skip
    if args.dlcc_map:
        from .scenario_file import load_scenario

        sc = load_scenario(args.dlcc_map)
        starts = wmap.poses[wmap.feasible]
        res = dlcc_map(sc, starts, args.move, resolution=args.resolution,
                       max_payload=args.max_payload, engine=eng)  # fmt: skip
        header = ["x", "y", "z", "psi", "theta", "phi", "dlcc", "binding"]
        table = [[*map(float, X), r["dlcc"], r["binding"]]
                 for X, r in zip(starts, res, strict=True)]  # fmt: skip
        write_text(out / "dlcc_map.csv", csv_text(header, table))
        plots.plot_dlcc_map(starts, [r["dlcc"] for r in res], robot, out / "dlcc_map.png",
                            title=f"{robot.name}: DLCC of a move by {args.move[:3]} m "
                            f"({sc.name}'s controller)")  # fmt: skip
        vals = np.array([r["dlcc"] for r in res])
        fin = vals[np.isfinite(vals)]
        if fin.size:
            print(f"DLCC map      {fin.size} poses, {fin.min():.3g}–{fin.max():.3g} kg")
    print(f"wrote         {out}/")
    return 0


def cmd_dlcc(args):
    from . import plots
    from .dlcc import dlcc, optimize_gains, print_progress, static_goal_limit
    from .scenario_file import load_scenario
    from .simulation import simulate

    sc = load_scenario(args.scenario)
    out = open_out_dir(args.out, Path("runs") / f"{sc.name}-dlcc")
    report = {"scenario": sc.name, "controller": _gains(sc.regulator)}
    eng = open_engine(args)
    if args.optimize:
        g = optimize_gains(sc, progress=print_progress, resolution=args.search_resolution,
                           max_payload=args.max_payload, step=args.step,
                           accuracy=args.accuracy, engine=eng)  # fmt: skip
        print(g.describe())
        ties = [r for r in g.table if r["dlcc"] >= g.best_dlcc - args.search_resolution]
        if len(ties) > 1:
            print(f"warning: {len(ties)} weight sets reach the best DLCC within the search "
                  f"resolution ({args.search_resolution} kg); the first is taken",
                  file=sys.stderr)  # fmt: skip
        if g.best_dlcc >= args.max_payload:
            print(f"warning: the best DLCC reaches the search ceiling --max-payload "
                  f"{args.max_payload} kg: raise it to rank the candidates",
                  file=sys.stderr)  # fmt: skip
        sc = sc.with_changes(regulator=g.best)
        report["gain_search"] = g.table
        report["optimized_controller"] = _gains(g.best)
        write_text(out / "optimized-scenario.toml", _optimized_toml(args.scenario, g.best))
    res = dlcc(
        sc,
        resolution=args.resolution,
        max_payload=args.max_payload,
        step=args.step,
        accuracy=args.accuracy,
        progress=print_progress,
        engine=eng,
    )
    print(res.describe())
    limit = static_goal_limit(sc)
    bound = limit.payload
    if limit.cause == "none":
        print("at rest at the goal no stall torque or tension limit binds")
    else:
        what = "a motor's stall torque" if limit.cause == "torque" else "a cable's tension limit"
        print(f"at rest at the goal the robot reaches {what} at {bound:.3f} kg")
    report.update(
        dlcc=res.dlcc,
        resolution=res.resolution,
        runs=res.runs,
        binding=None if res.binding is None else res.binding.describe(),
        binding_constraint=None if res.binding is None else res.binding.constraint,
        feasible_above=res.feasible_above,
        static_goal_bound=bound,
        static_goal_bound_cause=limit.cause,
        notes=res.notes,
        scan=[
            {
                "payload": e.payload,
                "feasible": e.feasible,
                "margins": e.margins,
                "violations": [v.describe() for v in e.violations],
            }
            for e in res.scan
        ],
    )
    write_json(report, out / "dlcc.json")
    if not args.no_figures:
        at = simulate(sc, payload=res.dlcc, warn=False)
        plots.plot_torque_envelope(
            at,
            sc.robot,
            out / "fig12_torque_envelope.png",
            title=f"{sc.name}: torques at the DLCC, {res.dlcc:.2f} kg",
        )
        plots.plot_error_bound(at, sc.goal, args.accuracy, out / "fig11_error_bound.png")
        plots.plot_margins(res.scan, out / "dlcc_margins.png")
    print(f"wrote         {out}/")
    return 0


def _gains(reg):
    """The regulator's weights or gains as numbers (for JSON)."""
    if hasattr(reg, "q_pos"):
        return {"type": "lqr", "q_pos": reg.q_pos.tolist(), "q_vel": reg.q_vel.tolist(),
                "r": reg.r.tolist()}  # fmt: skip
    return {"type": "pd", "kp": reg.kp.tolist(), "kd": reg.kd.tolist()}


def _optimized_toml(scenario, reg):
    """A scenario file that is ``scenario`` with the searched weights (its [controller] only)."""
    from .presets import resolve

    text = resolve(scenario, "scenarios").read_text()
    i = text.index("[controller]")
    j = text.find("\n[", i + 1)
    rest = "" if j < 0 else text[j:]
    f = lambda v: "[" + ", ".join(f"{x:g}" for x in v) + "]"  # noqa: E731
    block = (f"[controller]\ntype = \"lqr\"\nq_pos = {f(reg.q_pos)}\nq_vel = {f(reg.q_vel)}\n"
             f"r = {f(reg.r)}\n")  # fmt: skip
    return text[:i] + block + rest
