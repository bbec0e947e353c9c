"""Fixed-step RK4 closed loop, Eq. (7): the controller of Eq. (6) on the true plant.

Two plants are available (``plant_kind``):

``PLANT_TENSION`` (the paper's Eq. (7))
    The motors' inner loop delivers the commanded cable tensions; the end-effector obeys
    ``D Ẍ + C + ĝ = −S_Jᵀ T``. The motor torque logged is the one Eq. (2) needs for that
    tension and the drum motion that actually results, ``τ = r T + J β̈ + C_v β̇``.
``PLANT_MOTOR``
    The controller's torques drive drums with inertia and friction on inextensible cables
    (:mod:`cablerobot.core.plant`); the tension is whatever the motion implies.

The command (tensions or torques) is computed from the sampled state and held (zero-order
hold) over ``ctrl_every`` integration steps; the plant is integrated with the classical
fourth-order Runge–Kutta scheme at step ``dt``.
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from .avoidance import LAW_GUARDED, avoidance_input_into, avoidance_workspace
from .control import feedback_linearization_given, tension_feasible_command_given
from .dynamics import forward_dynamics_given
from .kinematics import cable_state
from .linalg import matvec
from .motors import drum_speeds, motor_torques
from .plant import plant_acceleration_given
from .scene import clearances_into, geometry_buffers, scene_geometry_into

PLANT_TENSION = 0
PLANT_MOTOR = 1

#: status codes returned by :func:`run_closed_loop`
STATUS_OK = 0
STATUS_NONFINITE = 1
STATUS_CONTROLLER_SINGULAR = 2
STATUS_PLANT_SINGULAR = 3
STATUS_SLACK_STOP = 4
STATUS_PITCH_SINGULAR = 5
STATUS_COLLISION = 6
STATUS_DIVERGED = 7
#: a pitch change larger than this in one step is a divergence of the integration, not a
#: motion towards the Euler-rate singularity [rad]
PITCH_JUMP = 0.5
#: |θ| at which the run stops: P of Eq. (1) is singular at ±π/2 [rad]
PITCH_STOP = np.pi / 2 - 1e-3


@njit(cache=True, inline="always")
def plant_response(X, Xd, command, model, plant_kind):
    """Acceleration and cable tensions of the chosen plant under a held command.

    Parameters
    ----------
    X, Xd : ndarray, shape (6,)
    command : ndarray, shape (n,)
        Tensions [N] (``PLANT_TENSION``) or motor torques [N·m] (``PLANT_MOTOR``).
    model : Model
        The true model.
    plant_kind : int

    Returns
    -------
    Xdd : ndarray, shape (6,)
    T : ndarray, shape (n,)
        Cable tensions [N].
    ok : bool
    """
    _, S, bias = cable_state(X, Xd, model.anchors, model.attachments)
    return plant_response_given(X, Xd, command, model, plant_kind, S, bias)


@njit(cache=True, inline="always")
def plant_response_given(X, Xd, command, model, plant_kind, S, bias):
    """:func:`plant_response` with ``S_J`` and ``Ṡ_J Ẋ`` at ``(X, Ẋ)`` already computed."""
    if plant_kind == PLANT_TENSION:
        Xdd, ok = forward_dynamics_given(X, Xd, command, model, S)
        return Xdd, command.copy(), ok
    return plant_acceleration_given(X, Xd, command, model, S, bias)


@njit(cache=True, inline="always")
def _rk4_step(X, Xd, a1, cmd, dt, model, kind):
    """One RK4 step of ``(X, Ẋ)`` under a held command, given the first stage's acceleration.

    Returns ``X, Ẋ, ok``.
    """
    X2 = X + 0.5 * dt * Xd
    V2 = Xd + 0.5 * dt * a1
    a2, _, ok2 = plant_response(X2, V2, cmd, model, kind)
    X3 = X + 0.5 * dt * V2
    V3 = Xd + 0.5 * dt * a2
    a3, _, ok3 = plant_response(X3, V3, cmd, model, kind)
    X4 = X + dt * V3
    V4 = Xd + dt * a3
    a4, _, ok4 = plant_response(X4, V4, cmd, model, kind)
    Xn = X + dt / 6.0 * (Xd + 2.0 * V2 + 2.0 * V3 + V4)
    Vn = Xd + dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
    return Xn, Vn, ok2 and ok3 and ok4


@njit(cache=True, inline="always")
def record_sample(logs, k, X, Xd, Xdd, q, T, Tc, tau, omega, residual, work, n_obs, ce, cc):
    """Write row ``k`` of every log (clearances ``ce``, ``cc`` only with obstacles)."""
    logs.X[k] = X
    logs.Xd[k] = Xd
    logs.Xdd[k] = Xdd
    logs.q[k] = q
    logs.T[k] = T
    logs.T_cmd[k] = Tc
    logs.tau[k] = tau
    logs.omega[k] = omega
    logs.wrench_residual[k] = residual
    if n_obs > 0:
        logs.ee_clearance[k] = ce
        logs.cable_clearance[k] = cc
    logs.ee_active[k] = work.ee_active
    logs.cable_active[k] = work.cable_active
    logs.setpoints[k] = work.setpoints


@njit(cache=True, inline="always")
def sample_stop(loop, n_obs, ce, cc, T):
    """Stop rule after a sample is logged: a collision or a slack cable (``STATUS_OK``: go on)."""
    if loop.stop_on_collision and n_obs > 0 and min(ce.min(), cc.min()) <= 0.0:
        return STATUS_COLLISION
    if loop.stop_on_slack and T.min() < 0.0:
        return STATUS_SLACK_STOP
    return STATUS_OK


@njit(cache=True, inline="always")
def step_stop(ok, finite, pitch, pitch_before):
    """Status after an RK4 step: a singular plant, a non-finite state, the pitch stop at
    ``PITCH_STOP``, or a divergence (the pitch jumping by more than ``PITCH_JUMP`` in one step)
    (``STATUS_OK``: go on; otherwise the new state is not logged)."""
    if not (ok and finite):
        return STATUS_NONFINITE if ok else STATUS_PLANT_SINGULAR
    if abs(pitch - pitch_before) > PITCH_JUMP:
        return STATUS_DIVERGED
    if abs(pitch) >= PITCH_STOP:
        return STATUS_PITCH_SINGULAR
    return STATUS_OK


@njit(cache=True)
def all_finite(x):
    for k in range(x.shape[0]):
        if not np.isfinite(x[k]):
            return False
    return True


class Loop(NamedTuple):
    """How a closed-loop run is stepped (built by :class:`cablerobot.scenario.Scenario`)."""

    n_steps: int  #: number of integration steps
    dt: float  #: integration step [s]
    ctrl_every: int  #: controller period in integration steps (1: a new command every step)
    plant_kind: int  #: PLANT_TENSION or PLANT_MOTOR
    stop_on_slack: bool  #: stop at the first sample with a negative plant tension
    stop_on_collision: bool  #: stop at the first sample with a clearance ≤ 0


class Logs(NamedTuple):
    """Every signal of a run, one row per sample (``n_steps + 1`` rows; see ``k_end``)."""

    X: np.ndarray  #: (k, 6) pose [m, rad]
    Xd: np.ndarray  #: (k, 6) pose rate [m/s, rad/s]
    Xdd: np.ndarray  #: (k, 6) pose acceleration [m/s², rad/s²]
    q: np.ndarray  #: (k, n) cable lengths [m]
    T: np.ndarray  #: (k, n) plant cable tensions [N]
    T_cmd: np.ndarray  #: (k, n) commanded tensions [N]
    tau: np.ndarray  #: (k, n) motor torques [N·m]
    omega: np.ndarray  #: (k, n) drum speeds β̇ [rad/s]
    ee_clearance: np.ndarray  #: (k, m) signed end-effector clearance to each obstacle [m]
    cable_clearance: np.ndarray  #: (k, m, n) signed clearance of each cable [m]
    ee_active: np.ndarray  #: (k, m) 1.0 where the end-effector term acted
    cable_active: np.ndarray  #: (k, m, n) 1.0 where a cable term acted
    setpoints: np.ndarray  #: (k, m, 3) temporary set points (NaN when inactive) [m]
    wrench_residual: np.ndarray  #: (k,) ‖S_Jᵀ T_cmd + w‖ where the wrench was infeasible, else 0


@njit(cache=True)
def log_buffers(n_rows, n, m):
    """Uninitialised :class:`Logs` for ``n_rows`` samples, ``n`` cables, ``m`` obstacles."""
    return Logs(np.empty((n_rows, 6)), np.empty((n_rows, 6)), np.empty((n_rows, 6)),
                np.empty((n_rows, n)), np.empty((n_rows, n)), np.empty((n_rows, n)),
                np.empty((n_rows, n)), np.empty((n_rows, n)), np.empty((n_rows, m)),
                np.empty((n_rows, m, n)), np.zeros((n_rows, m)), np.zeros((n_rows, m, n)),
                np.full((n_rows, m, 3), np.nan), np.zeros(n_rows))  # fmt: skip


@njit(cache=True)
def run_closed_loop(X0, Xd0, plant, model_hat, dist, X_goal, K, obstacles, avoid, loop):
    """Simulate the regulated robot from ``(X0, Ẋ0)`` for ``loop.n_steps`` steps.

    Parameters
    ----------
    X0, Xd0 : ndarray, shape (6,)
        Initial pose and pose rate.
    plant, model_hat : Model
        True model and controller model (:class:`cablerobot.core.model.Model`). They share
        the geometry (anchors, attachments); masses and drum parameters may differ. The
        Jacobian at each sample is computed once and serves the controller, the plant and the
        log.
    dist : Distribution
        How the controller shares the wrench among the cables
        (:mod:`cablerobot.core.tension_distribution`).
    X_goal : ndarray, shape (6,)
        Set point.
    K : ndarray, shape (6, 12)
        Regulator gain.
    obstacles : Obstacles
    avoid : AvoidSettings
        With no obstacles or avoidance switched off the command is the plain regulator of
        Eq. (5).
    loop : Loop

    Returns
    -------
    status : int
        One of the ``STATUS_*`` codes.
    k_end : int
        Index of the last valid sample (logs hold samples ``0 … k_end``).
    logs : Logs
        Rows past ``k_end`` are unset.
    """
    dt, ctrl_every, plant_kind = loop.dt, loop.ctrl_every, loop.plant_kind
    n_steps = loop.n_steps
    n = plant.anchors.shape[0]
    n_obs = obstacles.radius.shape[0]
    logs = log_buffers(n_steps + 1, n, n_obs)
    # buffers reused at every sample: the avoidance law and the clearance log allocate nothing
    work = avoidance_workspace(n_obs, n)
    geometry = geometry_buffers(n_obs, n)
    ce = np.empty(n_obs)
    cc = np.empty((n_obs, n))
    r = plant.drum_radius
    X = X0.copy()
    Xd = Xd0.copy()
    tau = np.zeros(n)
    Tc = np.zeros(n)
    residual = 0.0
    status = STATUS_OK
    k = 0
    while True:
        q, S, bias = cable_state(X, Xd, plant.anchors, plant.attachments)
        if n_obs > 0:
            # one geometry per sample serves the law (model) and the log (plant); they differ
            # only if the model's geometry differs, which Scenario does not allow
            scene_geometry_into(X, k * dt, plant.anchors, plant.attachments, obstacles, geometry)
        if k % ctrl_every == 0:
            near, n_bound = avoidance_input_into(X, Xd, X0, X_goal, K, model_hat.anchors,
                                                 obstacles, avoid, geometry, work)  # fmt: skip
            u = work.u
            if avoid.law == LAW_GUARDED and near:
                # near an obstacle the guarded law never asks a cable to push (below the floor)
                u, Tc, tau, _, okc, residual = tension_feasible_command_given(
                    X, Xd, u, model_hat, dist, avoid.tension_floor, work.metric, work.limits,
                    work.bounds, n_bound, S, bias,
                )  # fmt: skip
            else:
                Tc, tau, okc, residual = feedback_linearization_given(X, Xd, u, model_hat, dist,
                                                                      S, bias)  # fmt: skip
            if not okc:
                status = STATUS_CONTROLLER_SINGULAR
        if status == STATUS_OK and not (all_finite(tau) and all_finite(Tc)):
            status = STATUS_NONFINITE
        cmd = Tc if plant_kind == PLANT_TENSION else tau
        a, T, okp = plant_response_given(X, Xd, cmd, plant, plant_kind, S, bias)
        if status == STATUS_OK and not (okp and all_finite(a)):
            status = STATUS_PLANT_SINGULAR
        if status != STATUS_OK:
            # nothing computed at this sample is trustworthy: the logs end one row earlier
            k -= 1
            break
        omega = drum_speeds(matvec(S, Xd), r)
        if plant_kind == PLANT_TENSION:
            # Eq. (2) with the drum motion that the tensions actually produce
            betadd = drum_speeds(matvec(S, a) + bias, r)
            tau_log = motor_torques(T, betadd, omega, r, plant.drum_inertia, plant.viscous)
        else:
            tau_log = tau
        if n_obs > 0:
            clearances_into(X, geometry, obstacles.radius, avoid.ee_radius, ce, cc)
        record_sample(logs, k, X, Xd, a, q, T, Tc, tau_log, omega, residual, work, n_obs, ce, cc)
        status = sample_stop(loop, n_obs, ce, cc, T)
        if status != STATUS_OK or k == n_steps:
            break
        pitch_before = X[4]
        X, Xd, ok = _rk4_step(X, Xd, a, cmd, dt, plant, plant_kind)
        status = step_stop(ok, all_finite(X) and all_finite(Xd), X[4], pitch_before)
        if status != STATUS_OK:
            break  # the failed state is not logged: the last row is the last good state
        k += 1
    return status, k, logs
