"""The ``cablerobot`` command line.

``cablerobot scenarios`` lists the bundled scenarios; ``cablerobot simulate NAME`` runs one
and writes ``results.csv``, ``summary.json`` and figures.
"""

import os
import sys
import traceback
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import numpy as np

from .compiled_cache import clear_after, clear_cache, is_cache_error
from .errors import CableRobotError, ConfigError, SlackCableWarning
from .output import csv_text, write_json, write_text
from .validation import seeded_rng

#: exit codes: 0 success, 1 a run whose verdict fails, 2 bad input, 3 an internal error
EXIT_RUN_FAILED, EXIT_BAD_INPUT, EXIT_INTERNAL = 1, 2, 3


def _cmd_scenarios(args):
    from .presets import names
    from .scenario_file import load_scenario

    for name in names("scenarios"):
        sc = load_scenario(name)
        print(f"{name:<24} {sc.title}")
    return 0


_OPEN_FOLDERS = []
_OPEN_ENGINES = []


def _engine(args):
    """The engine ``--engine``/``--scheduler``/``--workers`` name (closed by :func:`main`)."""
    from .engine import get_engine

    if args.workers is not None and args.workers < 1:
        raise ConfigError(f"--workers: needs at least one worker, got {args.workers}")
    eng = get_engine(args.engine, args.scheduler, args.workers)
    _OPEN_ENGINES.append(eng)
    return eng


def _out_dir(arg, default, keep=()):
    """The output folder, created, checked and locked before any computing starts.

    Closed (its manifest written, its lock released) by :func:`main` when the command ends.
    """
    from .output import OutputFolder

    out = OutputFolder(arg or default, keep=keep)
    _OPEN_FOLDERS.append(out)
    return out


def _out_file(arg):
    """An output file's folder checked before computing (None passes)."""
    if arg is not None:
        parent = Path(arg).parent
        try:
            parent.mkdir(parents=True, exist_ok=True)
            probe = parent / f".cablerobot-write-test-{os.getpid()}"
            probe.write_text("")
            probe.unlink()
        except OSError as exc:
            raise ConfigError(f"--out: {parent} cannot take the output file: "
                              f"{exc.strerror or exc}") from exc  # fmt: skip
        if Path(arg).is_dir():
            raise ConfigError(f"--out: {arg} is a folder; give a file name")
    return arg


def _cmd_robots(args):
    from .presets import names
    from .robot_file import load_robot

    for name in names("robots"):
        r = load_robot(name)
        print(f"{name:<12} {r.n_cables} cables  {r.description}")
    return 0


def _cmd_clear_cache(args):
    n = clear_cache()
    print(f"removed       {n} cache files of the compiled core (the next run compiles it)")
    return 0


def _cmd_new(args):
    from .templates import TEMPLATES

    path = Path(args.file)
    if path.exists() and not args.force:
        raise ConfigError(f"{path}: exists already (use --force to overwrite)")
    try:
        path.write_text(TEMPLATES[args.kind])
    except OSError as exc:
        raise ConfigError(f"{path}: cannot be written: {exc.strerror}") from exc
    print(f"wrote         {path} (a commented {args.kind} file; see docs/{args.kind}-file.md)")
    return 0


def _default_box(robot):
    """A grid box inside the anchors' bounding box (for a suspended robot, below the anchors)."""
    lo, hi = robot.anchors.min(axis=0), robot.anchors.max(axis=0)
    for k in range(3):
        if hi[k] - lo[k] < 1e-9:  # all anchors in one plane: the workspace hangs below it
            far = 2.0 * robot.home_pose[k] - lo[k]
            lo[k], hi[k] = min(lo[k], far), max(hi[k], far)
    pad = 0.1 * (hi - lo)
    return lo + pad, hi - pad


def _cmd_workspace(args):
    from . import plots
    from .robot_file import load_robot
    from .workspace import dlcc_map, grid_poses, wrench_feasible_workspace

    robot = load_robot(args.robot)
    out = _out_dir(args.out, Path("runs") / f"{robot.name}-workspace")
    lo, hi = _default_box(robot)
    if args.box:
        lo, hi = np.array(args.box[0::2], float), np.array(args.box[1::2], float)
        if np.any(hi < lo):
            raise ConfigError(f"--box: each max must be ≥ its min, got {args.box}")
    nx, ny, nz = args.grid
    if min(args.grid) < 1:
        raise ConfigError(f"--grid: needs at least one point per axis, got {args.grid}")
    axes = [np.linspace(a, b, k) for a, b, k in zip(lo, hi, (nx, ny, nz), strict=True)]
    poses = grid_poses(robot, *axes, orientation=args.orientation)
    eng = _engine(args)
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


def _fmt_pose(X):
    return "[" + ", ".join(f"{v:+.4f}" for v in X) + "]"


def print_summary(s, out=None):
    """Print the short summary of one run (to ``out``, default standard output)."""
    out = sys.stdout if out is None else out
    print(f"scenario      {s['scenario']}  ({s['status']}: {s['message']})", file=out)
    print(f"final pose    {_fmt_pose(s['final_pose'])}", file=out)
    print(f"goal          {_fmt_pose(s['goal'])}", file=out)
    print(f"final error   {s['final_position_error_norm']:.4g} m (position norm)", file=out)
    share = s["peak_torque_share"]
    share = "beyond the no-load speed" if share is None else f"{100 * share:.0f} %"
    print(
        f"peak torque   {s['peak_torque']:.3f} N·m (motor {s['peak_torque_motor']}, "
        f"t = {s['peak_torque_time']:.3f} s); peak share of motor envelope "
        f"{share} (motor {s['peak_torque_share_motor']}, t = {s['peak_torque_share_time']:.3f} s)",
        file=out,
    )
    print(
        f"min tension   {s['min_tension']:.3f} N (cable {s['min_tension_cable']}, "
        f"t = {s['min_tension_time']:.3f} s)",
        file=out,
    )
    for kind in ("plant", "commanded"):
        sl = s["slack"][kind]
        if sl["samples"]:
            print(
                f"SLACK         {kind} tension negative from t = {sl['first_time']:.3f} s "
                f"on cables {sl['cables']} ({sl['samples']} samples; not clamped)",
                file=out,
            )
    for line in s.get("notes", []):
        print(f"note          {line}", file=out)


def _cmd_simulate(args):
    from . import plots
    from .output import write_csv, write_summary
    from .scenario_file import load_scenario
    from .simulation import simulate

    sc = load_scenario(args.scenario)
    out = _out_dir(args.out, Path("runs") / sc.name)
    if args.plant:
        sc = sc.with_changes(plant=args.plant)
    avoid = not args.no_avoidance
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SlackCableWarning)  # printed in the summary instead
        result = simulate(sc, payload=args.payload, avoidance=avoid)
        other = None
        if sc.obstacles and sc.avoidance is not None and not args.no_figures:
            other = simulate(sc, payload=args.payload, avoidance=not avoid)
    write_csv(result, out / "results.csv")
    write_summary(result.summary, out / "summary.json")
    if not args.no_figures:
        runs = [(sc.name, result)]
        plots.plot_pose(runs, out / "pose.png", goal=sc.goal, title=f"{sc.name}: pose")
        plots.plot_speed_accel(runs, out / "fig5_velocity_acceleration.png")
        plots.plot_torques(runs, out / "fig4_motor_torques.png", robot=sc.robot)
        if sc.obstacles:
            labelled = [("avoidance " + ("on" if avoid else "off"), result)]
            if other is not None:
                labelled.append(("avoidance " + ("off" if avoid else "on"), other))
            plots.plot_paths_3d(labelled, out / "fig6_paths_3d.png", sc)
            plots.plot_clearance(labelled, out / "fig9_clearance.png")
            plots.plot_torques(
                labelled, out / "fig7_torques_with_without_avoidance.png", robot=sc.robot, t_max=3.0
            )
    print_summary(result.summary)
    o = result.summary.get("obstacles")
    if o:
        print(
            f"clearance     min {o['min_clearance']:+.4f} m "
            f"(end-effector {o['min_ee_clearance']:+.4f}"
            f", cable {o['min_cable_clearance']:+.4f}, cable {o['min_cable_clearance_cable']}); "
            f"avoidance {o['avoidance']}; "
            + (
                f"COLLISION: {o['first_collision']} at t = {o['first_collision_time']:.3f} s"
                if o["collided"]
                else "no collision"
            )
        )
        if other is not None:
            base = other.summary["peak_torque"] if avoid else result.summary["peak_torque"]
            peak = result.summary["peak_torque"] if avoid else other.summary["peak_torque"]
            print(f"torque        peak with avoidance / without: {peak / base - 1:+.1%}")
    print(f"wrote         {out}/")
    verdict = result.verdict
    print(f"verdict       {verdict['text']}")
    return 0 if verdict["ok"] else EXIT_RUN_FAILED


def _cmd_dlcc(args):
    from . import plots
    from .dlcc import dlcc, optimize_gains, print_progress, static_goal_limit
    from .scenario_file import load_scenario
    from .simulation import simulate

    sc = load_scenario(args.scenario)
    out = _out_dir(args.out, Path("runs") / f"{sc.name}-dlcc")
    report = {"scenario": sc.name, "controller": _gains(sc.regulator)}
    eng = _engine(args)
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


def _cmd_reproduce(args):
    from .reproduce import REPRODUCED, case_keys, reproduce

    only = None if args.only is None else [x.strip() for x in args.only.split(",")]
    case_keys(only)  # checked before the output folder: a refused --only leaves none behind
    out = _out_dir(args.out, Path("runs") / "reproduce")
    cases = reproduce(out, only=only)
    for c in cases:
        ok = sum(r.verdict == REPRODUCED for r in c.rows)
        print(f"{c.key:6s} {ok}/{len(c.rows)} rows reproduced  ({c.seconds:.1f} s)  {c.title}")
    print(f"wrote         {out}/report.html, report.md, reproduce.json and the figures")
    return 0


def _anchor_note(summary):
    """The campaign line's count of collisions where an obstacle covers a cable anchor."""
    k = summary.get("anchor_collisions", 0)
    return f" ({k} where an obstacle reaches over a cable anchor)" if k else ""


#: the campaign options that only the robot campaign (``--kind robot``) takes
_ROBOT_CAMPAIGN_OPTIONS = ("robot", "crossing", "alpha", "alpha_distance", "slide_hand", "duration",
                           "payload", "load_error")  # fmt: skip
#: a robot campaign's payload above this many times the platform's mass gets a note (the
#: default 1 kg suits ICaSbot's 1.09 kg platform, not a platform of a few hundred grams)
HEAVY_PAYLOAD = 2.0
#: each campaign kind's default seed
_CAMPAIGN_SEEDS = {"standard": 20261213, "hard": 20261214, "robot": 1}
#: the law each campaign kind runs unless ``--law`` names another: the one its results were
#: measured with (the guarded law on the standard campaign, the barrier filter on the others)
_CAMPAIGN_LAWS = {"standard": "guarded", "hard": "cbf", "robot": "cbf"}


class _Study(NamedTuple):
    """One campaign kind, as the ``campaign`` command drives it."""

    draw: Callable  #: ``draw(n, seed)``: the cases
    run: Callable  #: ``run(cases, engine)``: their rows
    summarize: Callable  #: ``summarize(rows)``: the summary
    scenario: Callable  #: ``scenario(case)``: the scenario a case runs
    robot: str  #: the robot as a scenario file names it (bundled name or absolute path)
    settings: object = None  #: the robot campaign's settings (its ``RobotCampaign``)


def _campaign_study(args, law):
    """The :class:`_Study` of ``args.kind`` (and, for ``robot``, its options) under ``law``."""
    from . import campaign, campaign_hard, campaign_robot
    from .presets import names
    from .robot_file import load_robot

    given = [o for o in _ROBOT_CAMPAIGN_OPTIONS if getattr(args, o) is not None]
    if args.kind != "robot":
        if given:
            flag = "--" + given[0].replace("_", "-")
            raise ConfigError(f"{flag}: only the robot campaign (--kind robot) takes it; the "
                              f"{args.kind} campaign draws ICaSbot's tasks")  # fmt: skip
        kind = campaign_hard if args.kind == "hard" else campaign
        return _Study(kind.draw_cases, lambda cases, eng: kind.run_campaign(cases, law, engine=eng),
                      kind.summarize_campaign, lambda case: kind.case_scenario(case, law),
                      "icasbot")  # fmt: skip
    if args.robot is None:
        raise ConfigError("--robot: the robot campaign needs a robot (a bundled name or a "
                          "robot file)")  # fmt: skip
    robot = load_robot(args.robot)  # a bundled name, a robot file or a CASPR model
    ref = args.robot if args.robot in names("robots") else str(Path(args.robot).resolve())
    # the options given, each the RobotCampaign field of its name; the rest keep its defaults
    options = {o: getattr(args, o) for o in given if o != "robot"}
    settings = campaign_robot.RobotCampaign(robot, **options)
    return _Study(lambda n, seed: campaign_robot.draw_cases(n, settings, seed),
                  lambda cases, eng: campaign_robot.run_campaign(cases, settings, law, engine=eng),
                  campaign_robot.summarize_campaign,
                  lambda case: campaign_robot.case_scenario(case, settings, law), ref,
                  settings)  # fmt: skip


def _cmd_campaign(args):
    from .scenario_writer import scenario_toml

    _out_file(args.out)
    if args.runs < 1:
        raise ConfigError(f"--runs: needs at least one case, got {args.runs}")
    law = args.law or _CAMPAIGN_LAWS[args.kind]
    study = _campaign_study(args, law)
    st = study.settings
    if st is not None and st.payload > HEAVY_PAYLOAD * st.robot.mass:
        print(f"cablerobot: note: the campaign's payload ({st.payload:g} kg for the model) is "
              f"{st.payload / st.robot.mass:.3g} times the platform's mass "
              f"({st.robot.mass:g} kg); --payload sets it", file=sys.stderr)  # fmt: skip
    seed = args.seed if args.seed is not None else _CAMPAIGN_SEEDS[args.kind]
    if seed < 0:
        raise ConfigError(f"--seed: expected a non-negative integer, got {seed}")
    failures_dir = _out_dir(args.save_failures, ".") if args.save_failures else None
    cases = study.draw(args.runs, seed=seed)
    rows = study.run(cases, _engine(args))
    s = study.summarize(rows)
    bound = "the obstacle-free run's + 1 cm" if args.kind != "standard" else "1 cm"
    print(
        f"{s['successes']} / {s['runs']} successful ({100 * s['success_rate']:.1f} %): "
        f"{s['collisions']} collisions{_anchor_note(s)}, "
        f"{s['runs'] - s['successes'] - s['collisions']} final "
        f"errors above {bound}, {s['slack_runs']} run{'' if s['slack_runs'] == 1 else 's'} "
        "with a slack cable; run status: "
        + ", ".join(f"{k} {v}" for k, v in sorted(s["statuses"].items()))
    )
    for f in s["failures"]:
        what = "moving" if f["moving"] else "static"
        why = f["first_collision"] or f"final error {f['final_error']:.3f} m"
        if f.get("at_anchor"):  # the hard campaign's summary marks these
            why += (f" (its obstacle reaches over a cable anchor by "
                    f"{-1e3 * f['anchor_clearance']:.1f} mm: no pose avoids it)")  # fmt: skip
        print(f"  case {f['index']:4d} ({what}): {why}")
        if failures_dir is not None:
            row = rows[f["index"]]
            sc = study.scenario(cases[f["index"]])
            text = scenario_toml(
                sc,
                study.robot,
                description=(
                    f"{args.kind} campaign, seed {seed}, case {f['index']}, law {law}: "
                    f"{why}; collided {row['collided']}, final error {row['final_error']!r} m"
                ),
            )
            write_text(failures_dir / f"{args.kind}-seed{seed}-case{f['index']}.toml", text)
    if failures_dir is not None:
        print(f"wrote         {len(s['failures'])} failure scenarios into {failures_dir}/")
    if args.out:
        from dataclasses import asdict, fields

        s.update(kind=args.kind, seed=seed, law=law, cases=[asdict(c) for c in cases],
                 per_case=rows)  # fmt: skip
        if st is not None:
            # every RobotCampaign setting, by its field name (a field added there is recorded
            # without a change here), the robot as its file or bundled name
            s.update({f.name: getattr(st, f.name) for f in fields(st) if f.name != "robot"})
            s.update(robot=study.robot)
        write_json(s, args.out)
    return 0


def _cmd_sweep(args):
    from . import sweep as sw
    from .sweep_spec import load_spec

    spec = load_spec(args.spec)
    keep = (sw.CHECKPOINT, sw.SPEC_RECORD) if args.resume else ()
    out = _out_dir(args.out, Path("runs") / f"sweep-{Path(args.spec).stem}", keep=keep)
    eng = _engine(args)
    print(f"sweep         {len(spec.runs)} runs of {spec.base} on {eng!r}", flush=True)
    rows = sw.run_sweep(spec, out, engine=eng, resume=args.resume,
                        progress=not args.no_progress)  # fmt: skip
    if not args.no_figures:
        sw.plot_sweep(spec, rows, out)
    failed = sum(bool(r["error"]) for r in rows)
    print(f"runs          {len(rows)} ({failed} could not run)")
    print(f"wrote         {out}/sweep.csv" + (", sweep.parquet" if (out / "sweep.parquet").exists()
                                              else "") + " and figures")  # fmt: skip
    return 0


def _cmd_validate(args):
    from . import mujoco_validation as mv
    from .scenario_file import load_scenario

    sc = load_scenario(args.scenario)
    _out_file(args.out)
    if args.states < 1:
        raise ConfigError(f"--states: needs at least one random state, got {args.states}")
    robot = sc.robot
    plant = mv.MujocoPlant(robot, sc.payload)  # one MuJoCo model serves every state
    rng = seeded_rng(args.seed, "--seed")
    dq = dx = 0.0
    for _ in range(args.states):
        # random states around the start pose, random positive tensions
        X = sc.start + np.concatenate([rng.uniform(-0.05, 0.05, 3), rng.uniform(-0.3, 0.3, 3)])
        Xd = rng.normal(scale=0.5, size=6)
        T = rng.uniform(1.0, 30.0, robot.n_cables)
        plant.set_state(X, Xd)
        dq = max(dq, float(np.abs(plant.data.ten_length - robot.cable_lengths(X)).max()))
        a_mj = plant.acceleration(T)
        a = robot.forward_dynamics(X, Xd, T, sc.payload)
        dx = max(dx, float(np.abs(a_mj - a).max() / (1.0 + np.abs(a).max())))
    out = {"random_states": args.states, "max_length_diff": dq, "max_rel_acceleration_diff": dx}
    out.update(mv.compare(sc))
    print(f"MuJoCo against cablerobot, {sc.name}:")
    print(f"  cable lengths, {args.states} random poses:  max |Δq| = {dq:.2e} m")
    print(f"  Eq. (1) accelerations, same states:      max rel. |ΔẌ| = {dx:.2e}")
    print(
        f"  closed loop, {out['duration']:.1f} s:  max |Δp| = {out['max_position_diff']:.2e} m, "
        f"max |Δo| = {out['max_angle_diff']:.2e} rad, max |ΔT| = {out['max_tension_diff']:.2e} N"
    )
    if args.out:
        write_json(out, args.out)
    return 0


def build_parser():
    """The argument parser, each command bound to its function here."""
    from .cli_parser import build_parser as _build

    return _build(
        {
            "scenarios": _cmd_scenarios,
            "robots": _cmd_robots,
            "clear-cache": _cmd_clear_cache,
            "new": _cmd_new,
            "workspace": _cmd_workspace,
            "simulate": _cmd_simulate,
            "dlcc": _cmd_dlcc,
            "reproduce": _cmd_reproduce,
            "campaign": _cmd_campaign,
            "sweep": _cmd_sweep,
            "validate": _cmd_validate,
        }
    )


def _compile_notice():
    """One line on standard error when the compiled core is not in numba's cache yet."""
    try:
        from .core.integrator import run_closed_loop_into

        cached = Path(run_closed_loop_into._cache._cache_file._index_path).exists()
    except Exception:
        return
    if not cached:
        print("cablerobot: compiling the numerical core on first use (30-120 s; cached for "
              "later runs) ...", file=sys.stderr, flush=True)  # fmt: skip


def main(argv=None, _retry=False):
    """Entry point of the ``cablerobot`` console script."""
    import matplotlib

    if "matplotlib.pyplot" not in sys.modules:
        matplotlib.use("Agg")  # files only: no window, whatever the machine offers
    args = build_parser().parse_args(argv)
    try:
        if args.command not in ("scenarios", "robots", "new", "clear-cache"):
            _compile_notice()
        return args.func(args)
    except CableRobotError as exc:
        print(f"cablerobot: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:
        # the reader went away (``cablerobot scenarios | head``): not an error of ours
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except Exception as exc:
        if is_cache_error(exc) and not _retry:
            while _OPEN_FOLDERS:
                _OPEN_FOLDERS.pop().close()
            while _OPEN_ENGINES:
                _OPEN_ENGINES.pop().close()
            clear_after(exc)
            return main(argv, _retry=True)
        traceback.print_exc()
        print("cablerobot: internal error (a bug: please report it with the traceback above)",
              file=sys.stderr)  # fmt: skip
        return EXIT_INTERNAL
    finally:
        while _OPEN_FOLDERS:
            _OPEN_FOLDERS.pop().close()
        while _OPEN_ENGINES:
            _OPEN_ENGINES.pop().close()


if __name__ == "__main__":
    sys.exit(main())
