"""Writing results: ``results.csv``, ``summary.json``, atomic files and output folders."""

import json
import os
import tempfile
from pathlib import Path

try:
    import fcntl
except ImportError:  # Windows: no advisory lock, the atomic writes still hold
    fcntl = None

import numpy as np

_UMASK = os.umask(0o022)
os.umask(_UMASK)

POSE_COLUMNS = ("x", "y", "z", "psi", "theta", "phi")


def csv_columns(result):
    """Column names of ``results.csv``, in order.

    ``t``, the pose, its rate (``dx … dphi``), ``T1..Tn``, ``tau1..taun``, ``omega1..omegan``
    (drum speed, rad/s), then the cable lengths ``q1..qn``, the commanded tensions
    ``Tcmd1..Tcmdn``; with obstacles, per obstacle ``j``: ``clear_ee_oj``, ``clear_ci_oj``
    (signed clearances [m]), ``active_ee_oj``, ``active_ci_oj`` (1 when that avoidance term
    acted) and ``setpoint_{x,y,z}_oj`` (the end-effector's temporary set point, NaN if none);
    then ``target_{x,y,z}``, where the command steered (the goal, or a refuge).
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
    if m:
        cols += [f"target_{c}" for c in "xyz"]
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
    if m:
        parts.append(a["target"])
    return np.hstack(parts)


def write_atomic(path, write):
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
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp's 0600 would make results private
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_csv(result, path):
    """Write ``results.csv`` (header line, then one row per sample), atomically."""
    write_atomic(path, lambda tmp: np.savetxt(
        tmp, result_table(result), delimiter=",", header=",".join(csv_columns(result)),
        comments="", fmt="%.9g",
    ))  # fmt: skip


def write_summary(summary, path):
    """Write a summary dict as indented JSON, atomically."""
    write_text(path, json.dumps(summary, indent=2, allow_nan=False) + "\n")


def csv_text(header, rows):
    """CSV text of a header line and rows of cells (to be written whole, atomically)."""
    import csv
    import io

    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    w.writerows(rows)
    return buf.getvalue()


def write_text(path, text):
    """Write ``text`` to ``path`` atomically (see :func:`write_atomic`)."""
    write_atomic(path, lambda tmp: Path(tmp).write_text(text))


def write_json(obj, path):
    """Write ``obj`` as indented JSON (non-finite floats as ``NaN``), atomically."""
    write_text(path, json.dumps(obj, indent=2, default=float) + "\n")


class OutputFolder:
    """A command's output folder: checked, locked, and holding one run's files only.

    On opening, the folder is created and checked for writing (before any computing), an
    exclusive lock is taken (a second run into the same folder fails at once instead of mixing
    its files with the first's), and the files the previous run wrote there (listed in the
    hidden manifest ``.cablerobot-files``) are removed, so a reused folder never keeps the last
    scenario's figures. Files the user put there are left alone. :meth:`close` lists the files
    this run wrote in the manifest and releases the lock.

    Parameters
    ----------
    path : path-like
        The folder.
    option : str
        The option that named it, for error messages.
    keep : sequence of str
        Names the previous run wrote that this one continues (a resumed sweep's checkpoint):
        not removed.
    """

    MANIFEST = ".cablerobot-files"
    LOCK = ".cablerobot-lock"

    def __init__(self, path, option="--out", keep=()):
        from .errors import ConfigError

        self.path = Path(path)
        try:
            self.path.mkdir(parents=True, exist_ok=True)
            self._lock = open(self.path / self.LOCK, "w")  # held until close()
        except OSError as exc:
            raise ConfigError(f"{option}: {self.path} cannot be used as an output folder: "
                              f"{exc.strerror or exc}") from exc  # fmt: skip
        if fcntl is not None:
            try:
                fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                self._lock.close()
                raise ConfigError(
                    f"{option}: {self.path} is being written by another cablerobot run; "
                    "wait for it or choose another folder"
                ) from None
        for name in self._manifest():
            if name not in keep:
                (self.path / name).unlink(missing_ok=True)
        self._before = self._snapshot()

    def _manifest(self):
        try:
            names = (self.path / self.MANIFEST).read_text().splitlines()
        except OSError:
            return []
        # only plain relative names inside the folder: a tampered manifest cannot reach out
        return [n for n in names if n and not Path(n).is_absolute() and ".." not in Path(n).parts]

    def _snapshot(self):
        return {
            str(p.relative_to(self.path)): p.stat().st_mtime_ns
            for p in self.path.rglob("*")
            if p.is_file() and not p.name.startswith(".")
        }

    def close(self):
        """Record the files this run wrote and release the lock."""
        if self._lock.closed:
            return
        now = self._snapshot()
        mine = sorted(n for n, t in now.items() if self._before.get(n) != t)
        write_text(self.path / self.MANIFEST, "".join(n + "\n" for n in mine))
        self._lock.close()

    def __truediv__(self, name):
        return self.path / name

    def __fspath__(self):
        return str(self.path)

    def __str__(self):
        return str(self.path)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
