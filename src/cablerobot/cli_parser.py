"""The ``cablerobot`` command line's parser: every command, option and help text.

The commands themselves are in :mod:`cablerobot.cli`, which binds them by name.
"""

import argparse

from . import __version__


def _add_engine_options(s):
    s.add_argument("--workers", type=int, help="worker processes (default: all cores)")
    s.add_argument("--engine", choices=["local", "dask"], default="local",
                   help="where the runs execute: this machine's processes (local, default) or "
                   "a Dask LocalCluster started for the command (dask; extra 'dask')")  # fmt: skip
    s.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on an existing Dask cluster, e.g. tcp://10.0.0.5:8786")  # fmt: skip


def build_parser(commands):
    """The argument parser (exposed for tests and documentation)."""
    p = argparse.ArgumentParser(
        prog="cablerobot",
        description="Cable-suspended parallel robots: model, optimal regulation, avoidance, DLCC.",
    )
    p.add_argument("--version", action="version", version=f"cablerobot {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    s = sub.add_parser("scenarios", help="list the bundled scenarios")
    s.set_defaults(func=commands["scenarios"])

    s = sub.add_parser("robots", help="list the bundled robots")
    s.set_defaults(func=commands["robots"])

    s = sub.add_parser("clear-cache", help="delete numba's cache of the compiled core")
    s.set_defaults(func=commands["clear-cache"])

    s = sub.add_parser("new", help="write a commented template robot or scenario file")
    s.add_argument("kind", choices=["robot", "scenario"])
    s.add_argument("file", help="the file to write")
    s.add_argument("--force", action="store_true", help="overwrite an existing file")
    s.set_defaults(func=commands["new"])

    s = sub.add_parser(
        "workspace",
        help="wrench-feasible workspace of a robot on a grid (and a DLCC map)",
        description="Poses of a grid where the static wrench (gravity + payload) is feasible "
        "within the tension limits, with each pose's tension margin (how far every cable can "
        "stay from its limits, N); workspace.csv, workspace.png (slices), workspace_3d.png. "
        "With --dlcc-map SCENARIO: the DLCC of a short move (--move) from every feasible pose "
        "with that scenario's controller (dlcc_map.csv, dlcc_map.png).",
    )
    s.add_argument("robot", help="bundled robot name, robot TOML, or CASPR model")
    s.add_argument(
        "--grid",
        type=int,
        nargs=3,
        default=[9, 9, 4],
        metavar=("NX", "NY", "NZ"),
        help="grid points per axis, spanning the box (one point: the box's middle on that axis)",
    )
    s.add_argument(
        "--box",
        type=float,
        nargs=6,
        metavar=("XMIN", "XMAX", "YMIN", "YMAX", "ZMIN", "ZMAX"),
        help="grid box [m] (default: inside the anchors' bounding box)",
    )
    s.add_argument(
        "--orientation",
        type=float,
        nargs=3,
        default=[0.0, 0.0, 0.0],
        metavar=("PSI", "THETA", "PHI"),
        help="orientation of every pose [rad]",
    )
    s.add_argument("--payload", type=float, default=0.0, help="carried payload [kg]")
    s.add_argument("--dlcc-map", metavar="SCENARIO", help="also map the DLCC of a short move")
    s.add_argument(
        "--move",
        type=float,
        nargs=6,
        default=[0.05, 0, 0, 0, 0, 0],
        help="pose change of the DLCC map's move [m, rad]",
    )
    s.add_argument("--resolution", type=float, default=0.05, help="DLCC map resolution, kg")
    s.add_argument("--max-payload", type=float, default=8.0, help="DLCC map search ceiling, kg")
    _add_engine_options(s)
    s.add_argument("--out", help="output folder (default runs/ROBOT-workspace)")
    s.set_defaults(func=commands["workspace"])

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
    s.add_argument(
        "--no-avoidance",
        action="store_true",
        help="run the plain regulator past the obstacles (they are still monitored)",
    )
    s.set_defaults(func=commands["simulate"])

    s = sub.add_parser(
        "dlcc",
        help="Dynamic Load Carrying Capacity of a scenario (paper Section 4)",
        description="Largest payload that keeps the torque envelope, the final accuracy R_e, "
        "positive tensions and (with obstacles) positive clearance along the motion: a "
        "coarse scan over the cores, then bisection.",
    )
    s.add_argument("scenario", help="bundled scenario name or path")
    s.add_argument("--resolution", type=float, default=0.01, help="kg (default 0.01)")
    s.add_argument("--max-payload", type=float, default=8.0, help="kg (default 8)")
    s.add_argument("--step", type=float, default=0.5, help="coarse scan step, kg (default 0.5)")
    s.add_argument("--accuracy", type=float, default=0.01, help="R_e, m (default 0.01)")
    s.add_argument(
        "--search-resolution",
        type=float,
        default=0.05,
        help="with --optimize: DLCC resolution of each candidate, kg (default 0.05)",
    )
    s.add_argument(
        "--optimize",
        action="store_true",
        help="first search the LQR weights that maximise the DLCC",
    )
    s.add_argument("--out", help="output folder (default runs/NAME-dlcc)")
    s.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    _add_engine_options(s)
    s.set_defaults(func=commands["dlcc"])

    s = sub.add_parser(
        "reproduce",
        help="rerun every implemented case of the paper and write a report",
        description="Rerun the paper's cases (Sections 3.1, 3.2, 3.3, 4.1, 4.2, and Section 5 "
        "as experiment-like runs of the digital two-rate loop) and write report.md, a "
        "self-contained report.html, reproduce.json, the figures (named after the paper's) and "
        "GIF animations.",
    )
    s.add_argument("--out", help="output folder (default runs/reproduce)")
    s.add_argument("--only", help="comma-separated cases: sec31,sec32,sec33,sec41,sec42,sec5")
    s.set_defaults(func=commands["reproduce"])

    s = sub.add_parser(
        "campaign",
        help="randomised obstacle-avoidance campaign (success rate)",
        description="standard: random start/goal poses with one static or crossing obstacle "
        "on or near the straight segment; success = no collision and final error below 1 cm. "
        "hard: two or three obstacles (on the path, beside a cable's sweep, one wandering "
        "through timed waypoints), Table III gains, 0.1 kg of unknown load; success = no "
        "collision and a final error at most 1 cm above the obstacle-free run's. Both draw "
        "ICaSbot's tasks. robot: any robot (--robot): 0.3 m moves from its home pose, one "
        "2-5 cm sphere beside the path's midpoint (static, or crossing with --crossing), the "
        "hard campaign's controller without its ceiling, 16 s runs, the hard campaign's rule.",
    )
    s.add_argument("--kind", choices=["standard", "hard", "robot"], default="standard",
                   help="which campaign (default standard)")  # fmt: skip
    s.add_argument("--runs", type=int, default=200, help="number of cases (default 200)")
    s.add_argument("--seed", type=int,
                   help="random seed (default 20261213, hard 20261214, robot 1)")  # fmt: skip
    s.add_argument("--robot", help="robot campaign: a bundled robot's name or a robot file")
    s.add_argument("--crossing", type=float, metavar="V",
                   help="robot campaign: the sphere crosses the path at up to V m/s "
                   "(default 0: static)")  # fmt: skip
    alpha_help = "robot campaign: c_alpha of the set points' distance (default 1)"
    s.add_argument("--alpha", type=float, help=alpha_help)
    s.add_argument("--alpha-distance", choices=["centre", "sphere"],
                   help="robot campaign: alpha(d)'s d from the end-effector's centre "
                   "(default) or its sphere")  # fmt: skip
    hand_help = "robot campaign: a slide round an obstacle keeps its side (slide_hand)"
    s.add_argument("--slide-hand", action="store_true", default=None, help=hand_help)
    s.add_argument("--duration", type=float, metavar="S",
                   help="robot campaign: each run's length (default 16 s)")  # fmt: skip
    s.add_argument("--payload", type=float, metavar="KG",
                   help="robot campaign: the payload the model knows (default 1 kg)")  # fmt: skip
    s.add_argument("--load-error", type=float, metavar="KG",
                   help="robot campaign: the plant's load beyond it (default 0.1 kg)")  # fmt: skip
    s.add_argument("--save-failures", metavar="DIR",
                   help="write each failed case as a scenario file that reproduces it")  # fmt: skip
    s.add_argument("--law", choices=["guarded", "paper", "cbf"],
                   help="the avoidance law (default: guarded for the standard campaign, cbf "
                   "for the hard and robot campaigns)")  # fmt: skip
    _add_engine_options(s)
    s.add_argument("--out", help="write the summary, the seed, the law, every case and every "
                   "case's outcome as JSON to this file")  # fmt: skip
    s.set_defaults(func=commands["campaign"])

    s = sub.add_parser(
        "sweep",
        help="a parameter study from a spec file: a tidy table (CSV, Parquet) and figures",
        description="Vary fields of a base scenario (a grid, random draws, or both) as the "
        "spec file says and keep the metrics it names: sweep.csv, sweep.parquet (with pyarrow) "
        "and one figure per metric in --out. Each finished run is checkpointed; --resume "
        "continues an interrupted sweep. See docs/sweep-file.md.",
    )
    s.add_argument("spec", help="the sweep spec (TOML)")
    s.add_argument("--out", help="output folder (default runs/sweep-SPEC)")
    s.add_argument("--resume", action="store_true",
                   help="continue the interrupted sweep whose checkpoint is in --out")  # fmt: skip
    s.add_argument("--no-progress", action="store_true", help="no progress bar")
    s.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    _add_engine_options(s)
    s.set_defaults(func=commands["sweep"])

    s = sub.add_parser(
        "validate",
        help="check kinematics, dynamics and a closed-loop run against MuJoCo",
        description="Cable lengths and Eq. (1) accelerations at random states, and the "
        "scenario's regulator (no avoidance) run on a MuJoCo plant beside cablerobot's own run. "
        "Needs the optional 'mujoco' package (pip install 'cablerobot[validation]').",
    )
    s.add_argument("scenario", nargs="?", default="sec31-qz50", help="scenario name or file")
    s.add_argument("--states", type=int, default=50, help="random states to compare (default 50)")
    s.add_argument("--seed", type=int, default=0, help="random seed of the states")
    s.add_argument("--out", help="write the numbers as JSON to this file")
    s.set_defaults(func=commands["validate"])
    return p
