"""Seeded mutation fuzzing of robot and scenario files and of the command line.

Every mutated input must end in one of two ways: a result, or a :class:`CableRobotError` whose
message names the file or the field. Anything else (an IndexError, a ZeroDivisionError, a
traceback from numpy) is a bug. A run that says ``ok`` must not carry NaN in its logs.
"""

import math
import random
import tomllib

import numpy as np
import pytest

import cablerobot as cr
from cablerobot.cli import EXIT_INTERNAL, main

N_FILES = 520
SEED = 20261214


def _leaves(table, path=()):
    for key, value in table.items():
        if isinstance(value, dict):
            yield from _leaves(value, (*path, key))
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            for i, v in enumerate(value):
                yield from _leaves(v, (*path, key, i))
        else:
            yield (*path, key), value


def _set(table, path, value):
    for key in path[:-1]:
        table = table[key]
    if value is _DELETE:
        del table[path[-1]]
    else:
        table[path[-1]] = value


_DELETE = object()


def _mutate(value, rng):
    """One mutation of a leaf value: wrong type, NaN, inf, sign, size, shape, or deletion."""
    choices = [
        _DELETE, "1_000", True, math.nan, math.inf, -1.0, 0.0, 1e308, 1e-320, [], [1.0],
        [[1.0, 2.0]], "text",
    ]  # fmt: skip
    if isinstance(value, int | float) and not isinstance(value, bool):
        choices += [value * 10.0, -value, value * 1e-6]
    if isinstance(value, list) and value and isinstance(value[0], int | float):
        choices += [value[:-1], [*value, value[-1]], [v * -1.0 for v in value]]
    return rng.choice(choices)


def _dump(data):
    """A small TOML writer for the fuzzer's tables (values as Python reprs TOML accepts)."""
    import io

    out = io.StringIO()

    def val(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, float):
            if math.isnan(v):
                return "nan"
            return "inf" if v == math.inf else ("-inf" if v == -math.inf else repr(v))
        if isinstance(v, str):
            return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
        if isinstance(v, list):
            return "[" + ", ".join(val(x) for x in v) + "]"
        return repr(v)

    def table(t, prefix):
        plain = {k: v for k, v in t.items() if not isinstance(v, dict | list) or (
            isinstance(v, list) and not (v and all(isinstance(x, dict) for x in v)))}  # fmt: skip
        for k, v in plain.items():
            out.write(f"{k} = {val(v)}\n")
        for k, v in t.items():
            if isinstance(v, dict):
                out.write(f"\n[{prefix}{k}]\n")
                table(v, f"{prefix}{k}.")
            elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
                for x in v:
                    out.write(f"\n[[{prefix}{k}]]\n")
                    table(x, f"{prefix}{k}.")

    table(data, "")
    return out.getvalue()


def _mutants(kind, names, n, rng, tmp):
    bases = {name: tomllib.loads(cr.presets.resolve(name, kind).read_text()) for name in names}
    for i in range(n):
        name = rng.choice(names)
        data = tomllib.loads(_dump(bases[name]))
        leaves = list(_leaves(data))
        for _ in range(rng.choice([1, 1, 1, 2, 3])):
            path, value = rng.choice(leaves)
            try:
                _set(data, path, _mutate(value, rng))
            except (KeyError, IndexError, TypeError):
                pass
        if kind == "scenarios":
            data.setdefault("motion", {})
            if isinstance(data["motion"], dict) and rng.random() < 0.9:
                data["motion"]["duration"] = 0.2  # keep the runs short
        p = tmp / f"{kind}-{i}.toml"
        p.write_text(_dump(data))
        yield p


def _check_run(result):
    if result.summary["status"] == "ok":
        for key in ("X", "Xd", "tensions", "torques"):
            assert np.all(np.isfinite(getattr(result, key))), key


def test_mutated_robot_and_scenario_files_never_crash(tmp_path):
    import warnings

    warnings.simplefilter("ignore")
    rng = random.Random(SEED)
    outcomes = {"loaded": 0, "refused": 0}
    robots = ["icasbot", "ipanema1", "robocrane"]
    scenarios = ["sec31-qz50", "sec32-ee-o1", "ipanema1-regulation", "sec5-regulation"]
    for p in _mutants("robots", robots, N_FILES // 2, rng, tmp_path):
        try:
            cr.load_robot(p)
            outcomes["loaded"] += 1
        except cr.CableRobotError as exc:
            assert str(p) in str(exc) or "robot" in str(exc), exc
            outcomes["refused"] += 1
    for p in _mutants("scenarios", scenarios, N_FILES - N_FILES // 2, rng, tmp_path):
        try:
            sc = cr.load_scenario(p)
        except cr.CableRobotError as exc:
            assert str(p) in str(exc), exc
            outcomes["refused"] += 1
            continue
        outcomes["loaded"] += 1
        try:
            _check_run(cr.simulate(sc))
        except cr.CableRobotError:
            outcomes["refused"] += 1
    # the mutations are not all fatal, nor all harmless
    assert outcomes["loaded"] > 50 and outcomes["refused"] > 200, outcomes


CLI_ARGS = [
    ["simulate", "sec31-qz5", "--no-figures"], ["simulate", "nope"], ["simulate", "sec31-qz5",
    "--payload", "-1", "--no-figures"], ["simulate", "sec31-qz5", "--payload", "nan",
    "--no-figures"], ["simulate", "sec31-qz5", "--plant", "motor", "--no-figures"],
    ["dlcc", "sec41-table4", "--resolution", "0"], ["dlcc", "sec41-table4", "--step", "0.001",
    "--resolution", "0.01"], ["dlcc", "sec41-table4", "--max-payload", "-3"],
    ["campaign", "--runs", "0"], ["campaign", "--runs", "1", "--workers", "-2"],
    ["reproduce", "--only", "sec99"], ["reproduce", "--only", ""], ["validate", "nope"],
    ["workspace", "nope"], ["workspace", "icasbot", "--grid", "0", "1", "1"],
    ["workspace", "icasbot", "--box", "1", "0", "0", "1", "0", "1"],
    ["new", "robot", "/nonexistent-folder/x.toml"], ["robots"], ["scenarios"],
]  # fmt: skip


@pytest.mark.parametrize("argv", CLI_ARGS + [
    ["simulate", "sec31-qz5", "--no-figures", "--payload", str(p)]
    for p in (0, 0.5, 3, 1e3, 1e9, 1e-300)
] + [["workspace", "robocrane", "--grid", str(a), str(b), "1", "--payload", str(c)]
     for a, b, c in ((1, 1, 0), (2, 1, 5), (1, 2, -1), (3, 3, 1e6))] + [
    ["dlcc", n, "--resolution", r, "--max-payload", "1", "--step", "0.5", "--no-figures"]
    for n in ("sec41-table4", "robocrane-regulation") for r in ("0.25", "0.5", "-0.1")] + [
    ["simulate", n, "--no-figures"] for n in (
        "robocrane-regulation", "sec32-cable", "sec33-moving", "sec5-regulation")] + [
    ["simulate", "sec32-ee-o1", "--no-avoidance", "--no-figures"],
    ["simulate", "sec31-qz5", "--out", "/dev/null/x", "--no-figures"],
    ["campaign", "--runs", "2", "--workers", "1", "--law", "paper"],
    ["validate", "robocrane-regulation", "--states", "0"],
    ["validate", "robocrane-regulation", "--states", "-1"],
    ["reproduce", "--only", "sec99,sec5"],
    ["new", "scenario", "/dev/null/y.toml"],
    ["workspace", "ipanema1", "--orientation", "0", "0", "1e9", "--grid", "1", "1", "1"],
    ["dlcc", "nope"], ["dlcc", "sec41-table4", "--accuracy", "-1"],
    ["simulate", "sec31-qz5", "--plant", "tension", "--payload", "0.01", "--no-figures"],
    ["campaign", "--runs", "1", "--out", "/dev/null/c.json"],
])  # fmt: skip
def test_cli_invocations_end_in_a_known_exit_code(argv, tmp_path, capsys):
    """At least 50 invocations (counted below), each ending 0, 1 or 2, never a traceback."""
    import warnings

    warnings.simplefilter("ignore")
    if "--out" not in argv and argv[0] in ("simulate", "dlcc", "workspace", "reproduce"):
        argv = [*argv, "--out", str(tmp_path / "out")]
    code = main(argv)
    err = capsys.readouterr().err
    assert code in (0, 1, 2) and code != EXIT_INTERNAL, err
    assert "Traceback" not in err
    if code == 2:
        assert "error:" in err


def test_the_cli_fuzz_covers_fifty_invocations():
    params = test_cli_invocations_end_in_a_known_exit_code.pytestmark[0].args[1]
    assert len(params) >= 50
