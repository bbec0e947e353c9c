"""The ``campaign`` command: the standard, hard and robot campaigns, their failure files."""

import sys
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

from .cli_resources import checked_out_file, open_engine, open_out_dir
from .errors import ConfigError
from .output import write_json, write_text
from .validation import seeded_rng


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
    try:
        robot = load_robot(args.robot)  # a bundled name, a robot file or a CASPR model
    except ConfigError as exc:
        raise ConfigError(f"--robot: {exc}") from exc
    ref = args.robot if args.robot in names("robots") else str(Path(args.robot).resolve())
    # the options given, each the RobotCampaign field of its name; the rest keep its defaults
    options = {o: getattr(args, o) for o in given if o != "robot"}
    settings = campaign_robot.RobotCampaign(robot, **options)
    return _Study(lambda n, seed: campaign_robot.draw_cases(n, settings, seed),
                  lambda cases, eng: campaign_robot.run_campaign(cases, settings, law, engine=eng),
                  campaign_robot.summarize_campaign,
                  lambda case: campaign_robot.case_scenario(case, settings, law), ref,
                  settings)  # fmt: skip


def cmd_campaign(args):
    from .scenario_writer import scenario_toml

    checked_out_file(args.out)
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
    seeded_rng(seed, "--seed")  # a seed the draws would refuse, named as the option
    failures_dir = open_out_dir(args.save_failures, ".") if args.save_failures else None
    cases = study.draw(args.runs, seed=seed)
    rows = study.run(cases, open_engine(args))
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
