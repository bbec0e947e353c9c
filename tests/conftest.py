import os
import platform

# OpenBLAS picks its kernels by CPU (AVX2 "Haswell", AVX-512 "SkylakeX", ...), and they round
# differently: the LQR gains that scipy solves for differ in their last bits, and so does every
# run after them (up to 5e-12 of the sec33-moving log's scale; a chaotic campaign run by 2e-5
# in its final error). The fingerprints in tests/data hold bit for bit only under one kernel,
# so the tests pin the one they were written with, before numpy loads OpenBLAS.
if platform.machine().lower() in ("x86_64", "amd64"):
    os.environ.setdefault("OPENBLAS_CORETYPE", "Haswell")

import numpy as np
import pytest
from hypothesis import settings
from hypothesis import strategies as st

import cablerobot as cr

# numba compiles on first call (seconds), so no per-example deadline; on CI the examples are
# derandomised so that a red run can be reproduced exactly.
settings.register_profile("default", deadline=None, max_examples=60)
settings.register_profile("ci", deadline=None, max_examples=60, derandomize=True)
settings.load_profile("ci" if os.environ.get("CI") else "default")


@pytest.fixture(scope="session")
def icasbot():
    return cr.load_robot("icasbot")


def poses(z=(0.15, 0.6), xy=0.1, ang=0.3):
    """Hypothesis strategy: poses inside ICaSbot's workspace (z down, below the base)."""
    f = st.floats
    return st.tuples(f(-xy, xy), f(-xy, xy), f(*z), f(-ang, ang), f(-ang, ang), f(-ang, ang)).map(
        np.array
    )


def rates(scale=1.0):
    f = st.floats(-scale, scale)
    return st.tuples(f, f, f, f, f, f).map(np.array)


@pytest.fixture(scope="session")
def campaign_cases():
    """The standard campaign's 200 cases (default seed), drawn once per test session."""
    from cablerobot.campaign import draw_cases

    return draw_cases(200)


@pytest.fixture(scope="session")
def campaign_results(campaign_cases):
    """Per-case results of the standard campaign with the guarded law, run once per session."""
    from cablerobot.campaign import run_campaign

    return run_campaign(campaign_cases)
