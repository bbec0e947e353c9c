"""Sensor models of the experiment-like loop: camera and lasers, encoders, load cells.

The outer loop never reads the simulator's state: it reads a *measured pose* (the camera gives
x, y and the yaw φ, the three lasers z and the tilts ψ, θ; one sample period, a latency, a bias
and Gaussian noise per coordinate) and estimates the pose rate by filtered differentiation of
successive measurements. The inner loop reads *encoders* (a whole number of counts per
revolution of the drum shaft: the reading is ``floor(β / step)·step``) and estimates the drum
speed the same way. Load cells read the tensions with Gaussian noise. The noise is drawn from
numba's generator, seeded at the start of each run, so a run is reproducible from its seed.

With ``kind = SENSORS_IDEAL`` every reading is the true value (the oracle case).
"""

from typing import NamedTuple

import numpy as np
from numba import njit

SENSORS_IDEAL = 0
SENSORS_MODELLED = 1


class Sensors(NamedTuple):
    """Sensor settings as the core sees them (built by ``cablerobot.digital.SensorSettings``)."""

    kind: int  #: SENSORS_IDEAL or SENSORS_MODELLED
    seed: int  #: seed of the noise
    pose_every: int  #: pose sample period in integration steps
    pose_delay: int  #: pose latency in integration steps (≥ 0)
    pose_noise: np.ndarray  #: (6,) standard deviation of [x, y, z, ψ, θ, φ] [m, rad]
    pose_bias: np.ndarray  #: (6,) bias of the same [m, rad]
    rate_filter: float  #: weight of a new difference in the rate estimates, in (0, 1]
    encoder_counts: int  #: counts per drum revolution (0: exact angle)
    tension_noise: float  #: load-cell standard deviation [N]


@njit(cache=True)
def seed(value):
    """Seed numba's generator (the noise of one run).

    Inside compiled code numba keeps its own generator (one per thread) behind the legacy
    ``np.random`` calls; seeding it at the start of a run makes the run reproducible.
    """
    np.random.seed(value)  # noqa: NPY002


@njit(cache=True)
def encoder_reading(angle, counts):
    """An incremental encoder's angle [rad]: whole counts of ``2π/counts`` (floor)."""
    if counts <= 0:
        return angle
    step = 2.0 * np.pi / counts
    return np.floor(angle / step) * step


@njit(cache=True)
def measure_pose(X_true, sensors, out):
    """Camera and laser reading of ``X_true`` (already delayed by the caller) into ``out``."""
    for k in range(6):
        out[k] = X_true[k] + sensors.pose_bias[k]
        if sensors.pose_noise[k] > 0.0:
            out[k] += sensors.pose_noise[k] * np.random.normal()  # noqa: NPY002


@njit(cache=True)
def measure_tensions(T_true, sensors, out):
    """Load-cell readings [N] into ``out``."""
    for i in range(T_true.shape[0]):
        out[i] = T_true[i]
        if sensors.tension_noise > 0.0:
            out[i] += sensors.tension_noise * np.random.normal()  # noqa: NPY002


@njit(cache=True, inline="always")
def filtered_rate(new_value, old_value, period, old_rate, weight):
    """Rate estimate by differentiation, low-pass filtered: ``w·Δ/period + (1 − w)·old``."""
    return weight * (new_value - old_value) / period + (1.0 - weight) * old_rate
