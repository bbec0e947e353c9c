"""Running a sweep (:mod:`cablerobot.sweep_spec`): runs on an engine, checkpointed, resumable.

Each finished run is appended to ``sweep.checkpoint.csv`` at once (numbers written exactly, as
``repr``), so an interrupted sweep loses nothing: ``--resume`` reads the checkpoint, runs only
what is missing and writes the same table an uninterrupted sweep writes (``sweep.csv``, and
``sweep.parquet`` with pyarrow), sorted by run. A run that cannot be set up or simulated is a
row with its error, not the end of the sweep.
"""

from __future__ import annotations

import csv
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from .errors import CableRobotError, ConfigError
from .output import csv_text, write_json, write_text
from .sweep_spec import FIELDS, SweepSpec, apply, checked_base

CHECKPOINT = "sweep.checkpoint.csv"
SPEC_RECORD = "sweep.spec.json"
_POSE = ("x", "y", "z", "psi", "theta", "phi")
_TEXT_METRICS = ("verdict", "status")
_BOOL_METRICS = ("verdict_ok", "collided")


def field_columns(field: str) -> list[str]:
    """Table columns of one varied field (vectors get one column per component)."""
    shape = FIELDS[field]
    if shape == ():
        return [field]
    if field in ("start", "goal"):
        return [f"{field}_{c}" for c in _POSE]
    if field == "obstacle_center":
        return [f"{field}_{c}" for c in "xyz"]
    return [f"{field}_{k + 1}" for k in range(shape[0])]


def columns(spec: SweepSpec) -> list[str]:
    """Every column of the sweep's table, in order."""
    cols = ["run"]
    for f in spec.fields:
        cols += field_columns(f)
    return [*cols, *spec.metrics, "error"]


def _metric(summary, name):
    o = summary.get("obstacles") or {}
    if name == "verdict_ok":
        return bool(summary["verdict"]["ok"])
    if name == "verdict":
        return summary["verdict"]["text"]
    if name == "min_clearance":
        return float(o["min_clearance"]) if o else math.nan
    if name == "collided":
        return bool(o.get("collided", False))
    v = summary[name]
    if v is None:
        # the summary's None share: a torque demanded beyond the motor's no-load speed
        return math.inf if name == "peak_torque_share" else math.nan
    return v if isinstance(v, str) else float(v)


def run_one(args) -> dict:
    """One run ``(base scenario, index, field values, metrics)`` → one table row (a dict)."""
    from .simulation import simulate

    base, index, run, metrics = args
    row = {"run": index}
    for f in run:
        vals = np.atleast_1d(np.asarray(run[f], float))
        row.update(zip(field_columns(f), (int(v) if f == "seed" else float(v) for v in vals),
                       strict=True))  # fmt: skip
    try:
        s = simulate(apply(base, run), warn=False).summary
        row.update({m: _metric(s, m) for m in metrics})
        row["error"] = ""
    except CableRobotError as exc:
        row.update({m: ("" if m in _TEXT_METRICS else math.nan) for m in metrics})
        row["error"] = f"{type(exc).__name__}: {exc}"
    return row


def _cell(v):
    if isinstance(v, bool):
        return "True" if v else "False"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def _parse(col, text):
    if col == "run" or col == "seed":
        return int(text)
    if col in _BOOL_METRICS:
        return {"True": True, "False": False}.get(text, math.nan)
    if col in (*_TEXT_METRICS, "error"):
        return text
    return float(text)


def _read_checkpoint(path, cols):
    with open(path, newline="") as fh:
        reader = csv.reader(fh)
        header = next(reader, None)
        if header != cols:
            raise ConfigError(f"{path}: its columns are not this sweep's; remove it to start over")
        rows = []
        for line in reader:
            if len(line) != len(cols):  # a row cut by the interruption: run it again
                continue
            rows.append({c: _parse(c, t) for c, t in zip(cols, line, strict=True)})
    return rows


class _Progress:
    """Runs done, rate and time left: tqdm's bar when installed, else a line now and then."""

    def __init__(self, total, done, enabled):
        self.total, self.done, self.t0, self.last = total, done, time.perf_counter(), 0.0
        self.bar = None
        self.enabled = enabled
        if enabled:
            try:
                from tqdm import tqdm

                self.bar = tqdm(total=total, initial=done, unit="run", desc="sweep",
                                file=sys.stderr)  # fmt: skip
            except ImportError:
                pass

    def update(self):
        self.done += 1
        if self.bar is not None:
            self.bar.update(1)
            return
        now = time.perf_counter()
        if self.enabled and (now - self.last > 2.0 or self.done == self.total):
            self.last = now
            rate = self.done / max(now - self.t0, 1e-9)
            left = (self.total - self.done) / rate if rate > 0 else math.inf
            print(f"sweep: {self.done}/{self.total} runs, {rate:.2f} runs/s, "
                  f"{left:.0f} s left", file=sys.stderr, flush=True)  # fmt: skip

    def close(self):
        if self.bar is not None:
            self.bar.close()


def run_sweep(spec: SweepSpec, out, engine=None, resume=False, progress=True) -> list[dict]:
    """Run a sweep into the folder ``out``; returns its rows sorted by run.

    Parameters
    ----------
    spec : SweepSpec
    out : path-like
        Folder for ``sweep.csv``, ``sweep.parquet``, the checkpoint and the figures.
    engine : Engine, optional
        Where the runs execute (:mod:`cablerobot.engine`; default this machine's processes).
    resume : bool
        Continue from the checkpoint an interrupted sweep left (it must be this spec's).
    progress : bool
        Show runs done, rate and time left on standard error.

    Raises
    ------
    ConfigError
        A checkpoint is there but ``resume`` is False (or it belongs to another spec), or
        ``resume`` is True and there is nothing to resume.
    """
    from .engine import LocalEngine

    base = checked_base(spec)  # a spec built in Python, not by load_spec, is checked here
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cols = columns(spec)
    ckpt = out / CHECKPOINT
    record = out / SPEC_RECORD
    rows = []
    if ckpt.exists() and not resume:
        raise ConfigError(f"{ckpt}: an interrupted sweep's checkpoint is there: --resume to "
                          "continue it, or remove it to start over")  # fmt: skip
    if resume:
        if not ckpt.exists():
            raise ConfigError(f"--resume: {ckpt} does not exist (nothing to resume)")
        old = json.loads(record.read_text()) if record.exists() else {}
        if old.get("digest") != spec.digest:
            raise ConfigError(f"--resume: {ckpt} belongs to another spec (or another version "
                              f"of {spec.path.name}); remove it to start over")  # fmt: skip
        rows = _read_checkpoint(ckpt, cols)
    write_json({"digest": spec.digest, "spec": str(spec.path), "runs": len(spec.runs)}, record)
    done = {r["run"] for r in rows}
    todo = [(base, i, run, spec.metrics) for i, run in enumerate(spec.runs) if i not in done]
    engine = engine or LocalEngine()
    bar = _Progress(len(spec.runs), len(done), progress)
    new = not ckpt.exists() or ckpt.stat().st_size == 0
    if not new and rows:
        # drop a row cut by the interruption (it is run again): rewrite the whole rows
        write_text(ckpt, _table_text(cols, rows))
    try:
        with open(ckpt, "a", newline="") as fh:
            w = csv.writer(fh)
            if new:
                w.writerow(cols)
                fh.flush()
            for _, row in engine.imap_unordered(run_one, todo):
                w.writerow([_cell(row.get(c, "")) for c in cols])
                fh.flush()
                rows.append(row)
                bar.update()
    finally:
        bar.close()
    rows.sort(key=lambda r: r["run"])
    write_table(rows, cols, out)
    ckpt.unlink()
    return rows


def _table_text(cols, rows):
    return csv_text(cols, ([_cell(r.get(c, "")) for c in cols] for r in rows))


def write_table(rows, cols, out) -> list[Path]:
    """``sweep.csv`` always, ``sweep.parquet`` when pandas and pyarrow are installed."""
    out = Path(out)
    write_text(out / "sweep.csv", _table_text(cols, rows))
    written = [out / "sweep.csv"]
    try:
        import pandas as pd
        import pyarrow  # noqa: F401
    except ImportError:
        return written
    from .output import write_atomic

    df = pd.DataFrame(rows, columns=cols)
    write_atomic(out / "sweep.parquet", lambda tmp: df.to_parquet(tmp, index=False))
    written.append(out / "sweep.parquet")
    return written


def plot_sweep(spec: SweepSpec, rows, out) -> list[Path]:
    """One figure per numeric metric against the first varied number (or the run index)."""
    from matplotlib.figure import Figure

    from .output import write_atomic

    scalar = [f for f in spec.fields if FIELDS[f] == ()]
    xname = scalar[0] if scalar else "run"
    x = np.array([r[xname] for r in rows], float)
    paths = []
    for m in spec.metrics:
        if m in _TEXT_METRICS:
            continue
        y = np.array([float(r[m]) for r in rows], float)
        fig = Figure(figsize=(6.0, 3.6), layout="constrained")
        ax = fig.add_subplot()
        ax.plot(x, y, "o", ms=4)
        ax.set_xlabel(xname)
        ax.set_ylabel(m)
        ax.grid(alpha=0.3)
        ax.set_title(f"{spec.path.stem}: {m}", fontsize=10)
        path = Path(out) / f"sweep_{m}.png"
        write_atomic(path, lambda tmp, fig=fig: fig.savefig(tmp, dpi=110, format="png"))
        paths.append(path)
    return paths
