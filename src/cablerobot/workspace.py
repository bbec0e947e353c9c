"""Wrench-feasible workspace and DLCC maps over a grid of poses.

A pose is *wrench feasible* when some tensions within ``[t_min, t_max]`` hold the end-effector
and its payload at rest there: ``S_Jᵀ T = −ĝ`` (Eq. (1) at rest). Its *tension margin* is the
largest ``s`` such that tensions with ``t_min + s ≤ T ≤ t_max − s`` still hold it (a linear
programme; for ``t_max = ∞`` only the lower side counts): how far, in newtons, every cable can
stay from its limits. It is negative where the pose is infeasible (by how much the limits
would have to widen), and it is what the workspace figure colours.

The *DLCC map* runs :func:`cablerobot.dlcc.dlcc` for a short move from every feasible grid
pose, so that a user sees where the robot can carry most.
"""

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog

from .errors import CableRobotError, ConfigError
from .parallel import pmap
from .pose import check_pose
from .robot_checks import SINGULAR_RCOND, rcond


@dataclass(frozen=True)
class WorkspaceMap:
    """Grid poses with their static feasibility and tension margin."""

    poses: np.ndarray  #: (k, 6) centre-of-mass poses [m, rad]
    feasible: np.ndarray  #: (k,) bool
    margin: np.ndarray  #: (k,) tension margin [N] (negative: infeasible by that much)
    payload: float  #: carried payload [kg]

    def rows(self):
        """Dicts with ``x, y, z, psi, theta, phi, feasible, margin`` (one per pose)."""
        keys = ("x", "y", "z", "psi", "theta", "phi")
        return [
            {**dict(zip(keys, map(float, X), strict=True)), "feasible": bool(f), "margin": float(m)}
            for X, f, m in zip(self.poses, self.feasible, self.margin, strict=True)
        ]


def tension_margin(robot, X, payload=0.0):
    """Tension margin [N] of the static pose ``X`` (see the module docstring).

    Returns ``-inf`` where ``S_J`` is singular.
    """
    X = check_pose(X, "X")
    S = robot.jacobian(X)
    if robot.n_cables < 6 or rcond(S) < SINGULAR_RCOND:
        return -np.inf
    n = robot.n_cables
    b = -robot.gravity_force(payload)
    finite_hi = np.isfinite(robot.t_max)
    # variables [T, s]: maximise s with t_min + s ≤ T, T + s ≤ t_max (finite limits), S_Jᵀ T = b
    c = np.r_[np.zeros(n), -1.0]
    A_ub = [np.r_[-np.eye(n)[i], 1.0] for i in range(n)]
    b_ub = list(-robot.t_min)
    for i in np.flatnonzero(finite_hi):
        A_ub.append(np.r_[np.eye(n)[i], 1.0])
        b_ub.append(robot.t_max[i])
    A_eq = np.c_[S.T, np.zeros(6)]
    res = linprog(c, A_ub=np.array(A_ub), b_ub=np.array(b_ub), A_eq=A_eq, b_eq=b,
                  bounds=[(None, None)] * (n + 1), method="highs")  # fmt: skip
    if res.status == 0:
        return float(res.x[-1])
    if res.status == 3:  # unbounded: no finite upper limit binds and internal forces grow
        return np.inf
    return -np.inf


def grid_poses(robot, x, y, z, orientation=(0.0, 0.0, 0.0)):
    """Poses of a Cartesian grid (``x``, ``y``, ``z`` sequences [m]) at one orientation [rad]."""
    o = np.asarray(orientation, float)
    if o.shape != (3,) or not np.all(np.isfinite(o)):
        raise ConfigError(f"orientation: expected three finite angles [rad], got {orientation!r}")
    check_pose(np.r_[0.0, 0.0, 0.0, o], "orientation")  # the pitch, before every pose fails on it
    axes = [np.asarray(a, float).ravel() for a in (x, y, z)]
    for name, a in zip("xyz", axes, strict=True):
        if a.size == 0 or not np.all(np.isfinite(a)):
            raise ConfigError(f"grid {name}: expected at least one finite value, got {a.tolist()}")
    P = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    return np.c_[P, np.tile(o, (P.shape[0], 1))]


def _margin_job(args):
    robot, X, payload = args
    return tension_margin(robot, X, payload)


def wrench_feasible_workspace(robot, poses, payload=0.0, n_workers=None, engine=None):
    """Static feasibility and tension margin at each of ``poses`` (k, 6).

    Margins are computed on ``engine`` (default this machine's cores, :mod:`cablerobot.engine`).
    """
    poses = np.atleast_2d(np.asarray(poses, float))
    jobs = [(robot, X, payload) for X in poses]
    margins = np.array(pmap(_margin_job, jobs, n_workers, 8, engine=engine))
    # a pose is feasible when some tensions within the limits hold it (margin ≥ 0)
    return WorkspaceMap(poses, margins >= 0.0, margins, float(payload))


def _dlcc_job(args):
    from .dlcc import dlcc

    scenario, resolution, max_payload = args
    try:
        res = dlcc(scenario, resolution=resolution, max_payload=max_payload, n_workers=1)
    except CableRobotError as exc:  # a pose the move cannot start from: reported, not fatal
        return {"dlcc": float("nan"), "binding": f"{type(exc).__name__}: {exc}"}
    return {"dlcc": float(res.dlcc), "binding": res.binding.describe() if res.binding else ""}


def dlcc_map(scenario, starts, move, resolution=0.05, max_payload=None, n_workers=None,
             engine=None):  # fmt: skip
    """DLCC of a short move from each start pose: ``start → start + move`` in the scenario's time.

    Parameters
    ----------
    scenario : Scenario
        The controller, duration and limits to use (its start and goal are replaced).
    starts : array_like, shape (k, 6)
    move : array_like, shape (6,)
        Pose change of the move [m, rad].
    resolution : float
        DLCC resolution [kg].
    engine : Engine, optional
        Where the per-start searches run (default this machine's cores).

    Returns
    -------
    list of dict
        ``dlcc`` [kg] (NaN where the move cannot be set up, with the reason in ``binding``)
        and the binding constraint, per start.
    """
    move = np.asarray(move, float)
    jobs = []
    for X in np.atleast_2d(starts):
        try:
            sc = scenario.with_changes(start=X, goal=X + move, obstacles=(), avoidance=None)
        except CableRobotError as exc:  # a pose the move cannot start from: recorded
            jobs.append(exc)
            continue
        jobs.append((sc, resolution, max_payload))
    todo = [j for j in jobs if not isinstance(j, Exception)]
    done = iter(pmap(_dlcc_job, todo, n_workers, 1, engine=engine))
    return [
        {"dlcc": float("nan"), "binding": f"{type(j).__name__}: {j}"}
        if isinstance(j, Exception)
        else next(done)
        for j in jobs
    ]
