"""The ``cablerobot`` command line: its entry point :func:`main` and the smaller commands.

``cablerobot scenarios`` lists the bundled scenarios; ``cablerobot simulate NAME`` runs one
and writes ``results.csv``, ``summary.json`` and figures. The arguments of every command are
in :mod:`cablerobot.cli_parser`; the campaign command in :mod:`cablerobot.cli_campaign`, the
workspace and DLCC commands in :mod:`cablerobot.cli_capacity`; what a command opens (output
folders, engines), and :func:`main` closes, in :mod:`cablerobot.cli_resources`.
"""

import os
import sys
import traceback
import warnings
from pathlib import Path

import numpy as np

from .cli_resources import checked_out_file, close_opened, open_engine, open_out_dir
from .compiled_cache import clear_after, clear_cache, is_cache_error
from .errors import CableRobotError, ConfigError, SlackCableWarning
from .output import write_json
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
    out = open_out_dir(args.out, Path("runs") / sc.name)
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


def _cmd_reproduce(args):
    from .reproduce import REPRODUCED, case_keys, reproduce

    only = None if args.only is None else [x.strip() for x in args.only.split(",")]
    case_keys(only)  # checked before the output folder: a refused --only leaves none behind
    out = open_out_dir(args.out, Path("runs") / "reproduce")
    cases = reproduce(out, only=only)
    for c in cases:
        ok = sum(r.verdict == REPRODUCED for r in c.rows)
        print(f"{c.key:6s} {ok}/{len(c.rows)} rows reproduced  ({c.seconds:.1f} s)  {c.title}")
    print(f"wrote         {out}/report.html, report.md, reproduce.json and the figures")
    return 0


def _cmd_sweep(args):
    from . import sweep as sw
    from .sweep_spec import load_spec

    spec = load_spec(args.spec)
    keep = (sw.CHECKPOINT, sw.SPEC_RECORD) if args.resume else ()
    out = open_out_dir(args.out, Path("runs") / f"sweep-{Path(args.spec).stem}", keep=keep)
    eng = open_engine(args)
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
    checked_out_file(args.out)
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
    from .cli_campaign import cmd_campaign
    from .cli_capacity import cmd_dlcc, cmd_workspace
    from .cli_parser import build_parser as _build

    return _build(
        {
            "scenarios": _cmd_scenarios,
            "robots": _cmd_robots,
            "clear-cache": _cmd_clear_cache,
            "new": _cmd_new,
            "workspace": cmd_workspace,
            "simulate": _cmd_simulate,
            "dlcc": cmd_dlcc,
            "reproduce": _cmd_reproduce,
            "campaign": cmd_campaign,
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
            close_opened()
            clear_after(exc)
            return main(argv, _retry=True)
        traceback.print_exc()
        print("cablerobot: internal error (a bug: please report it with the traceback above)",
              file=sys.stderr)  # fmt: skip
        return EXIT_INTERNAL
    finally:
        close_opened()


if __name__ == "__main__":
    sys.exit(main())
