"""Argument checks shared by the typed layer: shapes, finiteness, signs.

Each check raises :class:`~cablerobot.errors.ConfigError` (a ``ValueError``) whose message
starts with the field's name, so a user can find the offending entry.
"""

import dataclasses
import difflib

import numpy as np

from .errors import ConfigError


def as_array(value, name, shape, *, positive=False, nonnegative=False):
    """Return ``value`` as a float64 array of ``shape``, finite, optionally positive.

    Parameters
    ----------
    value : array_like
        The value to check.
    name : str
        Field name used in error messages.
    shape : tuple of int
        Required shape; ``-1`` matches any length on that axis.
    positive, nonnegative : bool
        Require every entry ``> 0`` (``≥ 0``).

    Returns
    -------
    ndarray
        A new float64 array.

    Raises
    ------
    ConfigError
        If the value is not numeric, has the wrong shape, is not finite, or has the wrong sign.
    """
    bad = _not_a_number(value)
    if bad is not None:
        raise ConfigError(f"{name}: expected numbers of shape {_fmt(shape)}, got {bad!r}")
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ConfigError(
            f"{name}: expected numbers of shape {_fmt(shape)}, got {value!r}"
        ) from exc
    if arr.ndim != len(shape) or any(
        s != -1 and s != d for s, d in zip(shape, arr.shape, strict=False)
    ):
        raise ConfigError(f"{name}: expected shape {_fmt(shape)}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ConfigError(f"{name}: contains a non-finite value (NaN or inf): {arr.tolist()}")
    if positive and np.any(arr <= 0):
        raise ConfigError(f"{name}: must be positive, got {arr.tolist()}")
    if nonnegative and np.any(arr < 0):
        raise ConfigError(f"{name}: must be non-negative, got {arr.tolist()}")
    return arr


def as_float(value, name, *, positive=False, nonnegative=False):
    """Return ``value`` as a finite float, optionally positive (non-negative)."""
    if isinstance(value, bool):
        raise ConfigError(f"{name}: expected a number, got {value!r}")
    return float(as_array(value, name, (), positive=positive, nonnegative=nonnegative))


def per_item(value, name, n, *, positive=False, nonnegative=False):
    """A per-cable (or per-DOF) parameter: one number for all ``n`` items, or ``n`` numbers."""
    arr = np.array(value, dtype=object)
    if arr.ndim == 0:
        x = as_float(value, name, positive=positive, nonnegative=nonnegative)
        return np.full(n, x)
    return as_array(value, name, (n,), positive=positive, nonnegative=nonnegative)


def _not_a_number(value):
    """The first entry of ``value`` that is a string or a boolean (None if there is none):
    numpy would read ``"1_000"`` as 1000 and ``true`` as 1, which a file never means."""
    if isinstance(value, str | bytes | bool | np.bool_):
        return value
    if isinstance(value, list | tuple):
        for v in value:
            bad = _not_a_number(v)
            if bad is not None:
                return bad
    return None


def _fmt(shape):
    return (
        "("
        + ", ".join("n" if s == -1 else str(s) for s in shape)
        + ("," if len(shape) == 1 else "")
        + ")"
    )


def seeded_rng(seed, name="seed"):
    """``numpy.random.default_rng(seed)``, with a seed numpy refuses (a negative integer, a
    float, a string) reported as a :class:`~cablerobot.errors.ConfigError` naming ``name``."""
    if isinstance(seed, bool):
        raise ConfigError(f"{name}: expected a non-negative integer, got {seed!r}")
    try:
        return np.random.default_rng(seed)
    except (TypeError, ValueError) as e:
        raise ConfigError(f"{name}: expected a non-negative integer, got {seed!r}") from e


def with_hints(unknown, known):
    """``'mas' (did you mean 'mass'?), 'x'``: each unknown key with its nearest known one."""
    out = []
    for key in unknown:
        near = difflib.get_close_matches(key, sorted(known), 1)
        out.append(f"{key!r}" + (f" (did you mean {near[0]!r}?)" if near else ""))
    return ", ".join(out)


def replaced(obj, changes):
    """``dataclasses.replace(obj, **changes)`` (the copy checks itself again), with an unknown
    field refused as a :class:`~cablerobot.errors.ConfigError` that names it and the nearest
    known one, instead of ``replace``'s ``TypeError``."""
    known = [f.name for f in dataclasses.fields(obj) if f.init]
    unknown = [k for k in changes if k not in known]
    if unknown:
        raise ConfigError(f"{type(obj).__name__}.with_changes: unknown field(s) "
                          f"{with_hints(unknown, known)}")  # fmt: skip
    return dataclasses.replace(obj, **changes)
