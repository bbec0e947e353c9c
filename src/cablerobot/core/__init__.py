"""Compiled numerical core: plain functions on float64 arrays, no Python objects.

Every function here is a ``numba.njit(cache=True)`` function so that the closed-loop
integrator (:mod:`cablerobot.core.integrator`) runs without touching the interpreter.
The typed layer (:mod:`cablerobot.robot`, :mod:`cablerobot.scenario`) wraps them.
The core never imports anything outside this package.
"""
