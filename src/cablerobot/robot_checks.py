"""What makes a robot's fields valid: inertia, tension limits, the Jacobian's rank.

:class:`cablerobot.robot.Robot` checks its fields with these when it is made;
:class:`cablerobot.scenario.Scenario` and :mod:`cablerobot.workspace` use the rank tests for
their poses.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .errors import ConfigError
from .validation import as_array

if TYPE_CHECKING:
    from .robot import Robot

#: reciprocal condition number below which a Jacobian counts as singular
SINGULAR_RCOND = 1e-9
#: how far, as a share of the trace, the principal moments may break I_a + I_b >= I_c
TRIANGLE_TOLERANCE = 1e-9


def checked_inertia(value: ArrayLike) -> np.ndarray:
    """``value`` as a (3, 3) inertia [kg·m²] that a rigid body can have: symmetric, positive
    definite, its principal moments obeying ``I_a + I_b ≥ I_c`` (a flat plate: equality); a
    ConfigError naming ``inertia`` otherwise."""
    inertia = as_array(value, "inertia", (3, 3))
    if not np.allclose(inertia, inertia.T, rtol=1e-9, atol=1e-12):
        raise ConfigError(f"inertia: must be symmetric, got {inertia.tolist()}")
    eig = np.linalg.eigvalsh(inertia)
    if eig.min() <= 0:
        raise ConfigError(f"inertia: must be positive definite, eigenvalues {eig.tolist()}")
    # round-off in eigvalsh is far below this tolerance
    if eig[0] + eig[1] < eig[2] - TRIANGLE_TOLERANCE * eig.sum():
        raise ConfigError(
            f"inertia: principal moments {eig.tolist()} break the triangle inequality "
            f"({eig[0]:g} + {eig[1]:g} < {eig[2]:g}): no rigid body has this inertia"
        )
    return inertia


def tension_limits(t_min: ArrayLike, t_max: ArrayLike, n: int) -> dict:
    """Checked ``t_min``, ``t_max`` as (n,) arrays (one value for all cables, or one each)."""
    lo = np.broadcast_to(np.asarray(t_min, float), (n,)) if np.ndim(t_min) == 0 else t_min
    hi = np.broadcast_to(np.asarray(t_max, float), (n,)) if np.ndim(t_max) == 0 else t_max
    lo = as_array(lo, "t_min", (n,), nonnegative=True)
    hi = np.array(hi, dtype=float)
    if hi.shape != (n,):
        raise ConfigError(f"t_max: expected shape ({n},), got {hi.shape}")
    if np.any(np.isnan(hi)) or np.any(hi <= 0):
        raise ConfigError(f"t_max: must be positive (inf for no limit), got {hi.tolist()}")
    bad = np.flatnonzero(lo > hi)
    if bad.size:
        i = int(bad[0])
        raise ConfigError(f"t_min: {lo[i]:g} N is above t_max {hi[i]:g} N for cable {i + 1}")
    lo, hi = lo.copy(), hi.copy()
    lo.setflags(write=False)
    hi.setflags(write=False)
    return {"t_min": lo, "t_max": hi}


def reference_tensions(
    t_ref: ArrayLike | None, lo: np.ndarray, hi: np.ndarray, n: int
) -> np.ndarray | None:
    """Checked ``t_ref`` as an (n,) read-only array within ``[lo, hi]``, or None."""
    if t_ref is None:
        return None
    ref = np.broadcast_to(np.asarray(t_ref, float), (n,)) if np.ndim(t_ref) == 0 else t_ref
    ref = as_array(ref, "t_ref", (n,), nonnegative=True).copy()
    bad = np.flatnonzero((ref < lo) | (ref > hi))
    if bad.size:
        i = int(bad[0])
        raise ConfigError(f"t_ref: {ref[i]:g} N lies outside cable {i + 1}'s limits "
                          f"[{lo[i]:g}, {hi[i]:g}] N")  # fmt: skip
    ref.setflags(write=False)
    return ref


def controllability(robot: Robot, X: ArrayLike) -> str | None:
    """Why a 6-DOF regulator cannot control ``robot`` at ``X``, or None if it can.

    A cable robot controls every DOF of its end-effector where ``S_J`` has rank 6; with fewer
    than six cables, or a rank-deficient Jacobian, some directions of motion get no cable force.

    Parameters
    ----------
    robot : Robot
    X : array_like, shape (6,)
        Pose [m, rad].

    Returns
    -------
    str or None
        The reason, naming the rank and the uncontrolled directions (unit vectors of pose
        rates), or None.
    """
    S = robot.jacobian(X)
    _, sv, Vt = np.linalg.svd(S, full_matrices=True)
    rank = int(np.sum(sv > SINGULAR_RCOND * max(sv[0], 1e-300)))
    if rank >= 6:
        return None
    names = ["x", "y", "z", "ψ", "θ", "φ"]
    desc = []
    for v in Vt[rank:]:  # the null space of S_J: pose rates no cable length responds to
        k = int(np.argmax(np.abs(v)))
        desc.append(f"{names[k]} ({', '.join(f'{x:+.2f}' for x in v)})")
    return (
        f"{robot.n_cables} cables give S_J rank {rank} < 6 at {np.round(X, 4).tolist()}: "
        f"the regulator cannot control {6 - rank} DOF, mainly " + "; ".join(desc)
    )


def rcond(S: ArrayLike) -> float:
    """Reciprocal condition number of ``S`` (its smallest over its largest singular value; 0
    where it is zero)."""
    s = np.linalg.svd(S, compute_uv=False)
    return 0.0 if s[0] == 0 else s[-1] / s[0]
