"""Writing results: ``results.csv`` and ``summary.json``."""

import json
import os
import tempfile
from pathlib import Path

import numpy as np

POSE_COLUMNS = ("x", "y", "z", "psi", "theta", "phi")


def csv_columns(result):
    """Column names of ``results.csv``, in order.

    ``t``, the pose, its rate (``dx … dphi``), ``T1..Tn``, ``tau1..taun``, ``omega1..omegan``
    (drum speed, rad/s), then the cable lengths ``q1..qn``, the commanded tensions
    ``Tcmd1..Tcmdn``; with obstacles, per obstacle ``j``: ``clear_ee_oj``, ``clear_ci_oj``
    (signed clearances [m]), ``active_ee_oj``, ``active_ci_oj`` (1 when that avoidance term
    acted) and ``setpoint_{x,y,z}_oj`` (the end-effector's temporary set point, NaN if none).
    """
    n = result.tensions.shape[1]
    cols = ["t", *POSE_COLUMNS, *("d" + c for c in POSE_COLUMNS)]
    for prefix in ("T", "tau", "omega", "q", "Tcmd"):
        cols += [f"{prefix}{i + 1}" for i in range(n)]
    m = result.avoidance["ee_clearance"].shape[1] if result.avoidance else 0
    for j in range(1, m + 1):
        cols.append(f"clear_ee_o{j}")
        cols += [f"clear_c{i + 1}_o{j}" for i in range(n)]
        cols.append(f"active_ee_o{j}")
        cols += [f"active_c{i + 1}_o{j}" for i in range(n)]
        cols += [f"setpoint_{c}_o{j}" for c in "xyz"]
    return cols


def result_table(result):
    """All logged signals as one (k, columns) array, columns as :func:`csv_columns`."""
    parts = [
        result.t[:, None],
        result.X,
        result.Xd,
        result.tensions,
        result.torques,
        result.omega,
        result.lengths,
        result.tensions_cmd,
    ]
    a = result.avoidance
    m = a["ee_clearance"].shape[1] if a else 0
    for j in range(m):
        parts += [
            a["ee_clearance"][:, j, None],
            a["cable_clearance"][:, j],
            a["ee_active"][:, j, None],
            a["cable_active"][:, j],
            a["setpoints"][:, j],
        ]
    return np.hstack(parts)


def _atomic(path, write):
    """Call ``write(tmp)`` on a temporary file beside ``path``, then move it into place.

    An interrupted or concurrent run therefore never leaves a file that looks complete: the
    name appears only when the whole content is there (``os.replace`` is atomic on one file
    system), and two writers each replace the file whole.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_csv(result, path):
    """Write ``results.csv`` (header line, then one row per sample), atomically."""
    _atomic(path, lambda tmp: np.savetxt(
        tmp, result_table(result), delimiter=",", header=",".join(csv_columns(result)),
        comments="", fmt="%.9g",
    ))  # fmt: skip


def write_summary(summary, path):
    """Write a summary dict as indented JSON, atomically."""
    text = json.dumps(summary, indent=2, allow_nan=False) + "\n"
    _atomic(path, lambda tmp: Path(tmp).write_text(text))
