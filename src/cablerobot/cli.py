"""The ``cablerobot`` command line.

``cablerobot scenarios`` lists the bundled scenarios; ``cablerobot simulate NAME`` runs one
and writes ``results.csv``, ``summary.json`` and figures.
"""

import argparse
import sys
import warnings
from pathlib import Path

from . import __version__
from .errors import CableRobotError, SlackCableWarning


def _cmd_scenarios(args):
    from .presets import names
    from .scenario_file import load_scenario

    for name in names("scenarios"):
        sc = load_scenario(name)
        print(f"{name:<24} {sc.title}")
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
    print(
        f"peak torque   {s['peak_torque']:.3f} N·m (motor {s['peak_torque_motor']}, "
        f"t = {s['peak_torque_time']:.3f} s); peak share of motor envelope "
        f"{100 * s['peak_torque_share']:.0f} % (motor {s['peak_torque_share_motor']}, "
        f"t = {s['peak_torque_share_time']:.3f} s)",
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
    if args.plant:
        sc = sc.with_changes(plant=args.plant)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SlackCableWarning)  # printed in the summary instead
        result = simulate(sc, payload=args.payload)
    out = Path(args.out or Path("runs") / sc.name)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(result, out / "results.csv")
    write_summary(result.summary, out / "summary.json")
    if not args.no_figures:
        runs = [(sc.name, result)]
        plots.plot_pose(runs, out / "pose.png", goal=sc.goal, title=f"{sc.name}: pose")
        plots.plot_speed_accel(runs, out / "fig5_velocity_acceleration.png")
        plots.plot_torques(runs, out / "fig4_motor_torques.png", robot=sc.robot)
    print_summary(result.summary)
    print(f"wrote         {out}/")
    return 0 if result.ok else 1


def build_parser():
    """The argument parser (exposed for tests and documentation)."""
    p = argparse.ArgumentParser(
        prog="cablerobot",
        description="Cable-suspended parallel robots: model, optimal regulation, avoidance, DLCC.",
    )
    p.add_argument("--version", action="version", version=f"cablerobot {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    s = sub.add_parser("scenarios", help="list the bundled scenarios")
    s.set_defaults(func=_cmd_scenarios)

    s = sub.add_parser(
        "simulate",
        help="simulate a scenario and write results.csv, summary.json and figures",
        description="Simulate a scenario (a bundled name or a TOML path) and write "
        "results.csv, summary.json and figures into --out.",
    )
    s.add_argument("scenario", help="bundled scenario name (see `cablerobot scenarios`) or path")
    s.add_argument("--out", help="output folder (default runs/NAME)")
    s.add_argument("--payload", type=float, help="override the carried payload [kg]")
    s.add_argument("--plant", choices=["tension", "motor"], help="override the plant model")
    s.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    s.set_defaults(func=_cmd_simulate)
    return p


def main(argv=None):
    """Entry point of the ``cablerobot`` console script."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except CableRobotError as exc:
        print(f"cablerobot: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
