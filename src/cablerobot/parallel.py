"""Spread independent runs over an engine (:mod:`cablerobot.engine`; processes by default)."""

from .engine import LocalEngine, workers

__all__ = ["pmap", "workers"]


def pmap(func, items, n_workers=None, chunksize=1, engine=None):
    """``list(map(func, items))`` on ``engine`` (default: this machine's processes), in order.

    ``func`` and the items must be picklable (module-level functions and plain data).
    """
    if engine is not None:
        return engine.map(func, items, chunksize)
    with LocalEngine(n_workers) as own:
        return own.map(func, items, chunksize)
