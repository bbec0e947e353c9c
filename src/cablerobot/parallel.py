"""Spread independent runs over the machine's cores (processes; numba's cache is shared)."""

import os
from concurrent.futures import ProcessPoolExecutor


def workers(requested=None):
    """Number of worker processes: ``requested``, else the usable cores."""
    if requested is not None:
        return max(1, int(requested))
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def pmap(func, items, n_workers=None, chunksize=1):
    """``list(map(func, items))`` over worker processes (in order); serial for one worker.

    ``func`` and the items must be picklable (module-level functions and plain data).
    """
    items = list(items)
    n = min(workers(n_workers), len(items))
    if n <= 1:
        return [func(x) for x in items]
    with ProcessPoolExecutor(max_workers=n) as pool:
        return list(pool.map(func, items, chunksize=chunksize))
