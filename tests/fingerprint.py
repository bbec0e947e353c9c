"""Fingerprints of the library's outputs, to prove that a refactoring changes no behaviour.

``python tests/fingerprint.py write`` stores, in ``tests/data/``, the logs of a few bundled
scenarios (every signal, every 10th sample), the per-case results of the standard avoidance
campaign, and the numbers of ``cablerobot reproduce``. ``tests/test_fingerprint.py`` recomputes
them and compares to 1e-12 (relative to the signal's scale): an intended change of behaviour
rewrites the stored files in the same commit, with the reason in its message.
"""

import json
import sys
import warnings
from pathlib import Path

import numpy as np

DATA = Path(__file__).parent / "data"
#: scenarios whose logs are kept: the plain regulator, the paper's law's signals with an
#: end-effector obstacle, a cable obstacle and a moving one (the guarded law's branches)
SCENARIOS = ("sec31-qz50", "sec32-ee-o1", "sec32-cable", "sec33-moving")
EVERY = 50
CAMPAIGN_RUNS = 200


def scenario_logs(name):
    """Every logged signal of one bundled scenario, as a dict of arrays."""
    import cablerobot as cr

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = cr.simulate(cr.load_scenario(name))
    out = {
        "t": r.t, "X": r.X, "Xd": r.Xd, "Xdd": r.Xdd, "lengths": r.lengths,
        "tensions": r.tensions, "tensions_cmd": r.tensions_cmd, "torques": r.torques,
        "omega": r.omega,
    }  # fmt: skip
    for key, a in r.avoidance.items():
        out["avoidance_" + key] = a
    return {k: np.asarray(v, float)[::EVERY] for k, v in out.items()}


def campaign_rows(runs=CAMPAIGN_RUNS):
    """Per-case results of the standard campaign (its default seed)."""
    from cablerobot.campaign import draw_cases, run_campaign

    return run_campaign(draw_cases(runs))


def reproduce_numbers(out):
    """``reproduce.json`` of a full ``cablerobot reproduce`` run into ``out``, less timings."""
    from cablerobot.reproduce import reproduce

    reproduce(out, progress=False)
    data = json.loads((Path(out) / "reproduce.json").read_text())
    for c in data["cases"]:
        c.pop("seconds", None)
    return data


def close(a, b, rtol=1e-12, path="", errors=None):
    """Compare nested JSON-like values; floats to ``rtol`` of their scale. Returns the errors."""
    errors = [] if errors is None else errors
    if isinstance(a, dict) and isinstance(b, dict):
        if set(a) != set(b):
            errors.append(f"{path}: keys {sorted(set(a) ^ set(b))} differ")
        for k in set(a) & set(b):
            close(a[k], b[k], rtol, f"{path}/{k}", errors)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            errors.append(f"{path}: lengths {len(a)} and {len(b)}")
        for i, (x, y) in enumerate(zip(a, b, strict=False)):
            close(x, y, rtol, f"{path}[{i}]", errors)
    elif isinstance(a, bool) or isinstance(b, bool) or isinstance(a, str) or a is None:
        if a != b:
            errors.append(f"{path}: {a!r} != {b!r}")
    elif isinstance(a, (int, float)) and isinstance(b, (int, float)):
        if not (a == b or (np.isnan(a) and np.isnan(b)) or abs(a - b) <= rtol * max(abs(a), 1.0)):
            errors.append(f"{path}: {a!r} != {b!r}")
    elif a != b:
        errors.append(f"{path}: {a!r} != {b!r}")
    return errors


def arrays_close(stored, now, rtol=1e-12):
    """Errors between two dicts of arrays, each compared to ``rtol`` of its largest entry."""
    errors = []
    if set(stored) != set(now):
        errors.append(f"signals {sorted(set(stored) ^ set(now))} differ")
    for k in set(stored) & set(now):
        a, b = stored[k], now[k]
        if a.shape != b.shape:
            errors.append(f"{k}: shape {a.shape} != {b.shape}")
            continue
        if a.size == 0:
            continue
        fin = np.isfinite(a)
        if not np.array_equal(fin, np.isfinite(b)):
            errors.append(f"{k}: finite entries differ")
            continue
        scale = max(float(np.abs(a[fin]).max(initial=0.0)), 1.0)
        d = float(np.abs(a[fin] - b[fin]).max(initial=0.0))
        if d > rtol * scale:
            errors.append(f"{k}: max difference {d:.3e} (scale {scale:.3g})")
    return errors


def write():
    """Store every fingerprint (run by hand before a refactoring)."""
    import tempfile

    DATA.mkdir(exist_ok=True)
    for name in SCENARIOS:
        np.savez_compressed(DATA / f"logs-{name}.npz", **scenario_logs(name))
    (DATA / "campaign.json").write_text(json.dumps(campaign_rows(), indent=1))
    with tempfile.TemporaryDirectory() as d:
        (DATA / "reproduce.json").write_text(json.dumps(reproduce_numbers(d), indent=1))


if __name__ == "__main__":
    if sys.argv[1:] != ["write"]:
        sys.exit("usage: python tests/fingerprint.py write")
    write()
