"""What a command opens and the command line closes when it ends: output folders and engines.

:func:`cablerobot.cli.main` calls :func:`close_opened` whichever way a command ends, so that an
output folder's manifest is written and its lock released, and a Dask cluster started for the
command is shut down.
"""

import os
from pathlib import Path

from .errors import ConfigError

_OPEN_FOLDERS = []
_OPEN_ENGINES = []


def open_engine(args):
    """The engine ``--engine``/``--scheduler``/``--workers`` name (:func:`close_opened` closes
    it)."""
    from .engine import get_engine

    if args.workers is not None and args.workers < 1:
        raise ConfigError(f"--workers: needs at least one worker, got {args.workers}")
    eng = get_engine(args.engine, args.scheduler, args.workers)
    _OPEN_ENGINES.append(eng)
    return eng


def open_out_dir(arg, default, keep=()):
    """The output folder, created, checked and locked before any computing starts.

    Closed (its manifest written, its lock released) by :func:`close_opened`.
    """
    from .output import OutputFolder

    out = OutputFolder(arg or default, keep=keep)
    _OPEN_FOLDERS.append(out)
    return out


def checked_out_file(arg):
    """An output file's folder checked before computing (None passes)."""
    if arg is not None:
        parent = Path(arg).parent
        try:
            parent.mkdir(parents=True, exist_ok=True)
            probe = parent / f".cablerobot-write-test-{os.getpid()}"
            probe.write_text("")
            probe.unlink()
        except OSError as exc:
            raise ConfigError(f"--out: {parent} cannot take the output file: "
                              f"{exc.strerror or exc}") from exc  # fmt: skip
        if Path(arg).is_dir():
            raise ConfigError(f"--out: {arg} is a folder; give a file name")
    return arg


def close_opened():
    """Close every output folder and engine a command opened (the latest first)."""
    while _OPEN_FOLDERS:
        _OPEN_FOLDERS.pop().close()
    while _OPEN_ENGINES:
        _OPEN_ENGINES.pop().close()
