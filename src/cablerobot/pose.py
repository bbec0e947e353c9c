"""Checks of a pose ``X = [x, y, z, ψ, θ, φ]`` shared by the typed layer: shape, finiteness,
angles within a turn or two, and the pitch away from the Euler-rate singularity of Eq. (1)."""

import numpy as np
from numpy.typing import ArrayLike

from .errors import ConfigError, PoseError
from .validation import as_array

#: |θ| above this is treated as the Euler-rate singularity θ = ±π/2 [rad]
PITCH_LIMIT = np.pi / 2 - 1e-3
#: largest |ψ|, |φ| accepted in a pose [rad] (two turns)
ANGLE_LIMIT = 4 * np.pi


def check_pose(X: ArrayLike, name: str = "pose") -> np.ndarray:
    """Return ``X`` as a finite (6,) pose away from the Euler-rate singularity.

    Raises
    ------
    ConfigError
        Wrong shape or non-finite entries.
    PoseError
        ``|θ| ≥ π/2 − 10⁻³``, where ``P`` (Eq. (1)) is singular.
    """
    X = as_array(X, name, (6,))
    if np.any(np.abs(X[3:6]) > ANGLE_LIMIT):
        raise ConfigError(
            f"{name}: angles {X[3:6].tolist()} rad lie beyond ±{ANGLE_LIMIT:g} rad; a cable "
            "robot's orientation is meant within a turn or two"
        )
    if abs(X[4]) >= PITCH_LIMIT:
        raise PoseError(f"{name}: pitch θ = {X[4]:.4f} rad is at the Euler-rate singularity ±π/2")
    return X
