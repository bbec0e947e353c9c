"""Strict reading of TOML tables: every key is either used or reported as unknown.

Files are read with :mod:`tomllib`; a :class:`Table` wraps one table, hands out its values
by name, and :meth:`Table.finish` raises on any key nobody asked for (a typo must not be
silently ignored). Error messages carry the file and the dotted key path.
"""

import difflib
import tomllib
from pathlib import Path

from .errors import ConfigError
from .validation import with_hints

_MISSING = object()


def read_toml(path):
    """Parse a TOML file, turning syntax errors into :class:`ConfigError` naming the file."""
    path = Path(path)
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError as exc:
        raise ConfigError(f"{path}: file not found") from exc
    except IsADirectoryError as exc:
        raise ConfigError(f"{path}: is a folder, not a TOML file") from exc
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{path}: not UTF-8 text (TOML files are UTF-8): {exc.reason} at "
                          f"byte {exc.start}") from exc  # fmt: skip
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from exc
    except OSError as exc:
        raise ConfigError(f"{path}: cannot be read: {exc.strerror}") from exc


class Table:
    """A TOML table whose keys must all be consumed.

    Parameters
    ----------
    data : dict
        The parsed table.
    file : str
        The file, for messages.
    path : tuple of str
        Keys leading to this table from the top of the file.
    """

    def __init__(self, data, file, path=()):
        self.file = file
        self.path = tuple(path)
        self.where = f"{file}: [{'.'.join(self.path)}]" if self.path else str(file)
        if not isinstance(data, dict):
            raise ConfigError(f"{self.where}: expected a table, got {type(data).__name__}")
        self.data = data
        self.used = set()

    def name(self, key=None):
        """``file: dotted.key`` for messages (the table itself without ``key``)."""
        return f"{self.file}: {'.'.join((*self.path, key) if key else self.path)}"

    def get(self, key, default=_MISSING):
        """The value of ``key``; required unless a default is given."""
        self.used.add(key)
        if key in self.data:
            return self.data[key]
        if default is _MISSING:
            near = difflib.get_close_matches(key, [k for k in self.data if k not in self.used], 1)
            hint = f" (the table has {near[0]!r}: a typo?)" if near else ""
            raise ConfigError(f"{self.name(key)}: required field is missing{hint}")
        return default

    def has(self, key):
        """Whether ``key`` is present (does not mark it used)."""
        return key in self.data

    def table(self, key, required=True):
        """A sub-table as a :class:`Table` (an empty one if optional and absent)."""
        value = self.get(key, _MISSING if required else {})
        return Table(value, self.file, (*self.path, key))

    def tables(self, key):
        """An array of tables (``[[key]]``) as a list of :class:`Table`; empty if absent."""
        value = self.get(key, [])
        if not isinstance(value, list):
            raise ConfigError(f"{self.name(key)}: expected an array of tables ([[{key}]])")
        return [Table(v, self.file, (*self.path, f"{key}[{i}]")) for i, v in enumerate(value)]

    def string(self, key, default=_MISSING, choices=None):
        """A string value, optionally one of ``choices``."""
        value = self.get(key, default)
        if not isinstance(value, str):
            raise ConfigError(f"{self.name(key)}: expected a string, got {value!r}")
        if choices is not None and value not in choices:
            raise ConfigError(f"{self.name(key)}: must be one of {sorted(choices)}, got {value!r}")
        return value

    def boolean(self, key, default=_MISSING):
        """A boolean value."""
        value = self.get(key, default)
        if not isinstance(value, bool):
            raise ConfigError(f"{self.name(key)}: expected true or false, got {value!r}")
        return value

    def only(self, *keys):
        """Raise :class:`ConfigError` now if the table holds a key outside ``keys``.

        Called before reading, so that a misspelt key is reported as such rather than as the
        required key it was meant to be.
        """
        unknown = sorted(set(self.data) - set(keys))
        if unknown:
            raise ConfigError(
                f"{self.where}: unknown field(s) {with_hints(unknown, keys)}; "
                f"expected some of {', '.join(keys)}"
            )

    def wrap(self, exc):
        """``exc`` as a :class:`ConfigError` that names this table (once)."""
        text = str(exc)
        if text.startswith(str(self.file)):
            return ConfigError(text)
        head = text.split(":", 1)[0]
        sep = "." if head.isidentifier() else ": "  # "q_pos: …" becomes "controller.q_pos: …"
        return ConfigError(f"{self.name()}{sep}{text}")

    def finish(self):
        """Raise :class:`ConfigError` if the table holds keys nobody read."""
        unknown = sorted(set(self.data) - self.used)
        if unknown:
            raise ConfigError(f"{self.where}: unknown field(s) {with_hints(unknown, self.used)}")
