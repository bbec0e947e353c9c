"""Bundled robot and scenario files, looked up by name."""

import os
from importlib import resources
from pathlib import Path

from .errors import ConfigError


def _folder(kind):
    return resources.files("cablerobot") / "data" / kind


def names(kind):
    """Sorted names of the bundled ``kind`` files (``"robots"`` or ``"scenarios"``)."""
    return sorted(
        p.name.removesuffix(".toml") for p in _folder(kind).iterdir() if p.name.endswith(".toml")
    )


def check_name_or_path(name_or_path, what):
    """Raise a ConfigError unless ``name_or_path`` is a string or a path (``what``: "robot",
    "scenario"); a number or None is neither a bundled name nor a file."""
    if not isinstance(name_or_path, str | os.PathLike):
        raise ConfigError(f"{what}: expected a bundled name or a path, got {name_or_path!r}")


def resolve(name_or_path, kind):
    """Path of a bundled file called ``name_or_path``, or ``name_or_path`` itself as a path.

    Raises
    ------
    ConfigError
        Neither a bundled name nor an existing file.
    """
    check_name_or_path(name_or_path, kind[:-1])
    text = str(name_or_path)
    bundled = _folder(kind) / f"{text}.toml"
    if bundled.is_file():
        return Path(str(bundled))
    path = Path(text)
    if path.is_file():
        return path
    raise ConfigError(
        f"{text!r}: neither a bundled {kind[:-1]} ({', '.join(names(kind))}) nor an existing file"
    )
