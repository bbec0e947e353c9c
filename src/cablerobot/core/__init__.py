"""Compiled numerical core: plain functions on float64 arrays, no Python objects.

Every numerical function here is a ``numba.njit(cache=True)`` function so that the closed-loop
integrator (:mod:`cablerobot.core.integrator`) runs without touching the interpreter.
The typed layer (:mod:`cablerobot.robot`, :mod:`cablerobot.scenario`) wraps them.
The core never imports anything outside this package. :mod:`.cache_stamp` keeps numba's
cache of it in step with its sources.
"""

from .cache_stamp import ensure_fresh

# before any compiled function loads from numba's cache: one compiled from other sources of
# the core would otherwise run stale code (numba checks only the function's own file)
ensure_fresh()
