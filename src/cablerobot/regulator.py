"""Regulator settings and gains: LQR from the Riccati equation (Eq. (4)–(5)) and plain PD.

Feedback linearization (Eq. (3)) leaves the error dynamics ``ë = u`` per DOF, i.e.
``ė_r = A e_r + B u`` with ``A = [[0, I₆], [0, 0]]``, ``B = [0; I₆]`` and
``e_r = [X − X_f; Ẋ]``. With ``Q = blockdiag(Q_pos, Q_vel)`` and diagonal ``R`` the
optimal input is ``u* = −R⁻¹ Bᵀ S e_r`` where ``S`` solves the continuous algebraic Riccati
equation. There is no integral term (``K_i = 0``; see the notes on Eq. (3)–(4)).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike

from .errors import ControllerError
from .validation import per_item

DOF_NAMES = ("x", "y", "z", "psi", "theta", "phi")


def lqr_gain(
    A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike, *, full: bool = False
) -> np.ndarray | tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Continuous-time LQR gain ``K = R⁻¹ Bᵀ S`` with ``AᵀS + SA − SBR⁻¹BᵀS + Q = 0``.

    Parameters
    ----------
    A : ndarray, shape (s, s)
    B : ndarray, shape (s, m)
    Q : ndarray, shape (s, s)
        Symmetric positive semi-definite state weight.
    R : ndarray, shape (m, m)
        Symmetric positive definite input weight.
    full : bool
        Also return the Riccati solution and the closed-loop eigenvalues, as python-control's
        ``lqr`` does.

    Returns
    -------
    K : ndarray, shape (m, s)
    S : ndarray, shape (s, s)
        With ``full``: the stabilising solution of the Riccati equation.
    E : ndarray, shape (s,)
        With ``full``: the eigenvalues of ``A − B K``.

    Raises
    ------
    ControllerError
        If the Riccati equation has no stabilising solution.
    """
    try:
        S = scipy.linalg.solve_continuous_are(A, B, Q, R)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise ControllerError(
            f"LQR: the Riccati equation has no stabilising solution ({exc})"
        ) from exc
    K = np.linalg.solve(R, B.T @ S)
    if not full:
        return K
    return K, S, np.linalg.eigvals(A - B @ K)


def error_system() -> tuple[np.ndarray, np.ndarray]:
    """``(A, B)`` of the linearised 6-DOF error system ``ë = u`` (12 states, 6 inputs)."""
    A = np.zeros((12, 12))
    A[:6, 6:] = np.eye(6)
    B = np.zeros((12, 6))
    B[6:, :] = np.eye(6)
    return A, B


@lru_cache(maxsize=256)
def _lqr_error_gain(q_pos: bytes, q_vel: bytes, r: bytes) -> np.ndarray:
    """LQR gain of the error system for weights given as the bytes of float64 arrays.

    Cached: a campaign or a sweep builds thousands of scenarios with the same weights, and
    each Riccati solve costs about 2 ms (ten times the Python work of a scenario).
    """
    A, B = error_system()
    Q = np.diag(np.frombuffer(q_pos + q_vel))
    return lqr_gain(A, B, Q, np.diag(np.frombuffer(r)))


def per_dof(value, name, *, positive=False, nonnegative=False):
    """A per-DOF weight or gain: one number for all six DOF, or six numbers."""
    return per_item(value, name, 6, positive=positive, nonnegative=nonnegative)


@dataclass(frozen=True)
class LQRSettings:
    """LQR weights of Eq. (4) for the error system of one set point.

    Parameters
    ----------
    q_pos : array_like, shape (6,)
        Position-error weights (diagonal of ``Q_pos``), > 0.
    q_vel : array_like, shape (6,)
        Velocity-error weights (diagonal of ``Q_vel``), ≥ 0; the notes take 1 where a table
        gives none.
    r : array_like, shape (6,)
        Input weights (diagonal of ``R``), > 0.

    Examples
    --------
    >>> K = LQRSettings(q_pos=4.0, q_vel=0.0, r=1.0).gain()
    >>> round(float(K[0, 0]), 9), round(float(K[0, 6]), 9)   # k_p = √(q/r), k_d = √(2 k_p)
    (2.0, 2.0)
    """

    q_pos: np.ndarray
    q_vel: np.ndarray
    r: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "q_pos", per_dof(self.q_pos, "q_pos", positive=True))
        object.__setattr__(self, "q_vel", per_dof(self.q_vel, "q_vel", nonnegative=True))
        object.__setattr__(self, "r", per_dof(self.r, "r", positive=True))

    kind = "lqr"

    def gain(self) -> np.ndarray:
        """Gain matrix ``K``, shape (6, 12), of ``u* = −K e_r`` (Eq. (5)); a fresh array."""
        return _lqr_error_gain(self.q_pos.tobytes(), self.q_vel.tobytes(), self.r.tobytes()).copy()

    def describe(self) -> str:
        """Plain-text statement of the weights."""
        return f"LQR q_pos={self.q_pos.tolist()} q_vel={self.q_vel.tolist()} r={self.r.tolist()}"


@dataclass(frozen=True)
class PDSettings:
    """A plain PD law ``u = −K_p e − K_d ė`` with given (non-optimised) gains.

    Parameters
    ----------
    kp : array_like, shape (6,)
        Position gains [1/s²], > 0.
    kd : array_like, shape (6,)
        Velocity gains [1/s], > 0.
    """

    kp: np.ndarray
    kd: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "kp", per_dof(self.kp, "kp", positive=True))
        object.__setattr__(self, "kd", per_dof(self.kd, "kd", positive=True))

    kind = "pd"

    def gain(self) -> np.ndarray:
        """Gain matrix ``[diag(K_p), diag(K_d)]``, shape (6, 12)."""
        return np.hstack([np.diag(self.kp), np.diag(self.kd)])

    def describe(self) -> str:
        """Plain-text statement of the gains."""
        return f"PD kp={self.kp.tolist()} kd={self.kd.tolist()}"
