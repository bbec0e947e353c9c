"""Writing results: ``results.csv`` and ``summary.json``."""

import json
from pathlib import Path

import numpy as np

POSE_COLUMNS = ("x", "y", "z", "psi", "theta", "phi")


def csv_columns(result):
    """Column names of ``results.csv``, in order.

    ``t``, the pose, its rate (``dx … dphi``), ``T1..Tn``, ``tau1..taun``, ``omega1..omegan``
    (drum speed, rad/s), then the cable lengths ``q1..qn``, the commanded tensions
    ``Tcmd1..Tcmdn`` and any extension signals.
    """
    n = result.tensions.shape[1]
    cols = ["t", *POSE_COLUMNS, *("d" + c for c in POSE_COLUMNS)]
    for prefix in ("T", "tau", "omega", "q", "Tcmd"):
        cols += [f"{prefix}{i + 1}" for i in range(n)]
    for key, value in result.extra.items():
        value = np.asarray(value)
        if value.ndim == 1:
            cols.append(key)
        else:
            cols += [f"{key}{j + 1}" for j in range(value.shape[1])]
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
    for value in result.extra.values():
        value = np.asarray(value, dtype=float)
        parts.append(value[:, None] if value.ndim == 1 else value)
    return np.hstack(parts)


def write_csv(result, path):
    """Write ``results.csv`` (header line, then one row per sample)."""
    np.savetxt(
        path, result_table(result), delimiter=",", header=",".join(csv_columns(result)),
        comments="", fmt="%.9g",
    )  # fmt: skip


def write_summary(summary, path):
    """Write a summary dict as indented JSON."""
    Path(path).write_text(json.dumps(summary, indent=2, allow_nan=False) + "\n")
