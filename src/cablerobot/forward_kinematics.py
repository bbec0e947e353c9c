"""Forward kinematics: the pose from measured cable lengths (Gauss–Newton on ``q(X) = q_meas``)."""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .core import kinematics
from .core.rotation import euler_from_matrix, rotation_matrix
from .errors import KinematicsWarning, PoseError
from .pose import PITCH_LIMIT, check_pose
from .validation import as_array

if TYPE_CHECKING:
    from .robot import Robot


def forward_kinematics(
    robot: Robot,
    q: ArrayLike,
    X_guess: ArrayLike | None = None,
    *,
    tol: float = 1e-12,
    max_iter: int = 50,
    max_jump: float | None = None,
) -> np.ndarray:
    """Pose from measured cable lengths, by Gauss–Newton on ``q(X) = q_meas``.

    The angles returned are the canonical ones of the rotation found: ψ, φ in (−π, π],
    θ in [−π/2, π/2]. Cable lengths may be shared by several poses (assembly modes); the
    iteration finds the one its guess leads to, and a :class:`KinematicsWarning` says so
    when that pose lies farther than ``max_jump`` from the guess.

    Parameters
    ----------
    robot : Robot
        Its anchors, attachments and (default guess) home pose.
    q : array_like, shape (n,)
        Measured cable lengths [m]; ``n ≥ 6``.
    X_guess : array_like, shape (6,), optional
        Starting pose; default the robot's ``home_pose``.
    tol : float
        Stop when the length residual's norm is below this [m].
    max_iter : int
        Iteration limit.
    max_jump : float, optional
        Distance [m] from the guess beyond which the result is suspected to be another
        branch; default a quarter of the anchors' bounding-box diagonal.

    Returns
    -------
    ndarray, shape (6,)
        The pose.

    Raises
    ------
    PoseError
        If fewer than six cables, or the iteration does not converge (lengths not reachable
        from the guess, or a singular Jacobian on the way).
    """
    n = robot.n_cables
    q = as_array(q, "q", (n,), positive=True)
    if n < 6:
        raise PoseError(f"q: {n} cable lengths cannot fix the 6 DOF of the pose")
    X = check_pose(robot.home_pose if X_guess is None else X_guess, "X_guess").copy()
    res = kinematics.cable_lengths(X, robot.anchors, robot.attachments) - q
    guess = X.copy()
    for _ in range(max_iter):
        if np.linalg.norm(res) < tol:
            return _result(robot, X, guess, res, max_jump)
        S = kinematics.jacobian(X, robot.anchors, robot.attachments)
        step = np.linalg.lstsq(S, -res, rcond=None)[0]
        lam = 1.0
        while lam > 1e-6:
            Xn = X + lam * step
            if abs(Xn[4]) < PITCH_LIMIT:
                rn = kinematics.cable_lengths(Xn, robot.anchors, robot.attachments) - q
                if np.linalg.norm(rn) < np.linalg.norm(res):
                    break
            lam *= 0.5
        else:
            break
        X, res = Xn, rn
    if np.linalg.norm(res) < max(tol, 1e-9):
        return _result(robot, X, guess, res, max_jump)
    raise PoseError(
        "q: forward kinematics did not converge "
        f"(length residual {np.linalg.norm(res):.3e} m); "
        "the lengths may not be reachable, or the guess is too far"
    )


def _result(robot, X, guess, res, max_jump):
    """Canonical angles, and a warning when the pose lies far from the guess."""
    out = X.copy()
    out[3:6] = euler_from_matrix(rotation_matrix(X[3:6]))
    jump = float(np.linalg.norm(out[:3] - guess[:3]))
    if max_jump is None:
        max_jump = 0.25 * float(np.linalg.norm(np.ptp(robot.anchors, axis=0)))
    if jump > max_jump:
        warnings.warn(
            f"forward kinematics: the pose found lies {jump:.3g} m from the guess (length "
            f"residual {np.linalg.norm(res):.1e} m); these lengths may belong to another "
            "assembly mode than the one meant: give a closer X_guess",
            KinematicsWarning,
            stacklevel=4,
        )
    return out
