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

import numpy as np
from numba import njit

from .avoidance import (
    LAW_GUARDED,
    avoidance_input_into,
    avoidance_workspace,
    clearances_into,
    geometry_buffers,
    scene_geometry_into,
)
from .control import feedback_linearization_given, tension_feasible_command_given
from .dynamics import forward_dynamics_given
from .kinematics import cable_state
from .linalg import matvec
from .motors import drum_speeds, motor_torques
from .plant import plant_acceleration_given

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
#: |θ| at which the run stops: P of Eq. (1) is singular at ±π/2 [rad]
PITCH_STOP = np.pi / 2 - 1e-3


@njit(cache=True)
def plant_response(X, Xd, command, model, plant_kind):
    """Acceleration and cable tensions of the chosen plant under a held command.

    Parameters
    ----------
    X, Xd : ndarray, shape (6,)
    command : ndarray, shape (n,)
        Tensions [N] (``PLANT_TENSION``) or motor torques [N·m] (``PLANT_MOTOR``).
    model : tuple
        The true model.
    plant_kind : int

    Returns
    -------
    Xdd : ndarray, shape (6,)
    T : ndarray, shape (n,)
        Cable tensions [N].
    ok : bool
    """
    _, S, bias = cable_state(X, Xd, model[0], model[1])
    return plant_response_given(X, Xd, command, model, plant_kind, S, bias)


@njit(cache=True)
def plant_response_given(X, Xd, command, model, plant_kind, S, bias):
    """:func:`plant_response` with ``S_J`` and ``Ṡ_J Ẋ`` at ``(X, Ẋ)`` already computed."""
    if plant_kind == PLANT_TENSION:
        Xdd, ok = forward_dynamics_given(X, Xd, command, model, S)
        return Xdd, command.copy(), ok
    return plant_acceleration_given(X, Xd, command, model, S, bias)


@njit(cache=True)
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


@njit(cache=True)
def _all_finite(x):
    for k in range(x.shape[0]):
        if not np.isfinite(x[k]):
            return False
    return True


@njit(cache=True)
def run_closed_loop(
    X0, Xd0, n_steps, dt, ctrl_every, plant, model_hat, plant_kind, X_goal, K,
    obstacles, avoid, stop_on_slack, stop_on_collision,
):  # fmt: skip
    """Simulate the regulated robot from ``(X0, Ẋ0)`` for ``n_steps`` steps of ``dt``.

    Parameters
    ----------
    X0, Xd0 : ndarray, shape (6,)
        Initial pose and pose rate.
    n_steps : int
        Number of integration steps.
    dt : float
        Integration step [s].
    ctrl_every : int
        Controller period in integration steps (1: a new command every step).
    plant, model_hat : tuple
        True model and controller model (see :mod:`cablerobot.core.dynamics`). They share
        the geometry (anchors, attachments); masses and drum parameters may differ. The
        Jacobian at each sample is computed once and serves the controller, the plant and the
        log.
    plant_kind : int
        ``PLANT_TENSION`` or ``PLANT_MOTOR``.
    X_goal : ndarray, shape (6,)
        Set point.
    K : ndarray, shape (6, 12)
        Regulator gain.
    obstacles, avoid : tuple
        Obstacles and avoidance settings (see :mod:`cablerobot.core.avoidance`); with no
        obstacles or avoidance switched off the command is the plain regulator of Eq. (5).
    stop_on_slack : bool
        Stop at the first sample where the plant's cable tension is negative.
    stop_on_collision : bool
        Stop at the first sample where a clearance is ≤ 0.

    Returns
    -------
    status : int
        One of the ``STATUS_*`` codes.
    k_end : int
        Index of the last valid sample (logs hold samples ``0 … k_end``).
    logs : tuple of ndarray
        ``(X, Xd, Xdd, q, T, T_cmd, tau, omega)``, each with ``n_steps + 1`` rows; rows past
        ``k_end`` are unset.
    obstacle_logs : tuple of ndarray
        ``(ee_clearance (·, m), cable_clearance (·, m, n), ee_active (·, m),
        cable_active (·, m, n), setpoints (·, m, 3))`` for the same rows.
    """
    n = plant[0].shape[0]
    m = n_steps + 1
    LX = np.empty((m, 6))
    LV = np.empty((m, 6))
    LA = np.empty((m, 6))
    Lq = np.empty((m, n))
    LT = np.empty((m, n))
    LTc = np.empty((m, n))
    Ltau = np.empty((m, n))
    Lw = np.empty((m, n))
    n_obs = obstacles[0].shape[0]
    Lce = np.empty((m, n_obs))
    Lcc = np.empty((m, n_obs, n))
    Lae = np.zeros((m, n_obs))
    Lac = np.zeros((m, n_obs, n))
    Lsp = np.full((m, n_obs, 3), np.nan)
    # buffers reused at every sample: the avoidance law and the clearance log allocate nothing
    work = avoidance_workspace(n_obs, n)
    ee_act, cab_act, setp = work[2], work[3], work[4]
    metric, limits, bounds, near = work[6], work[7], work[8], work[9]
    geometry = geometry_buffers(n_obs, n)
    ce = np.empty(n_obs)
    cc = np.empty((n_obs, n))
    r_ee = avoid[7]
    r = plant[5]
    X = X0.copy()
    Xd = Xd0.copy()
    tau = np.zeros(n)
    Tc = np.zeros(n)
    status = STATUS_OK
    k = 0
    while True:
        q, S, bias = cable_state(X, Xd, plant[0], plant[1])
        if n_obs > 0:
            # one geometry per sample serves the law (model) and the log (plant); they differ
            # only if the model's geometry differs, which Scenario does not allow
            scene_geometry_into(X, k * dt, plant[0], plant[1], obstacles, geometry)
        if k % ctrl_every == 0:
            avoidance_input_into(X, Xd, X0, X_goal, K, model_hat[0], obstacles, avoid, geometry,
                                 work)  # fmt: skip
            u = work[0]
            if avoid[9] == LAW_GUARDED and near[0] > 0.0:
                # near an obstacle the guarded law never asks a cable to push (below the floor)
                u, Tc, tau, _, okc = tension_feasible_command_given(
                    X, Xd, u, model_hat, avoid[12], metric, limits, bounds, int(near[1]), S, bias
                )
            else:
                Tc, tau, okc = feedback_linearization_given(X, Xd, u, model_hat, S, bias)
            if not okc:
                status = STATUS_CONTROLLER_SINGULAR
        if status == STATUS_OK and not (_all_finite(tau) and _all_finite(Tc)):
            status = STATUS_NONFINITE
        cmd = Tc if plant_kind == PLANT_TENSION else tau
        a, T, okp = plant_response_given(X, Xd, cmd, plant, plant_kind, S, bias)
        if status == STATUS_OK and not (okp and _all_finite(a)):
            status = STATUS_PLANT_SINGULAR
        if status != STATUS_OK:
            # nothing computed at this sample is trustworthy: the logs end one row earlier
            k -= 1
            break
        LX[k] = X
        LV[k] = Xd
        LA[k] = a
        Lq[k] = q
        LT[k] = T
        LTc[k] = Tc
        omega = drum_speeds(matvec(S, Xd), r)
        if plant_kind == PLANT_TENSION:
            # Eq. (2) with the drum motion that the tensions actually produce
            betadd = drum_speeds(matvec(S, a) + bias, r)
            Ltau[k] = motor_torques(T, betadd, omega, r, plant[6], plant[7])
        else:
            Ltau[k] = tau
        Lw[k] = omega
        if n_obs > 0:
            clearances_into(X, geometry, obstacles[0], r_ee, ce, cc)
            Lce[k] = ce
            Lcc[k] = cc
        Lae[k] = ee_act
        Lac[k] = cab_act
        Lsp[k] = setp
        if stop_on_collision and n_obs > 0 and min(ce.min(), cc.min()) <= 0.0:
            status = STATUS_COLLISION
            break
        if stop_on_slack and T.min() < 0.0:
            status = STATUS_SLACK_STOP
            break
        if k == n_steps:
            break
        X, Xd, ok = _rk4_step(X, Xd, a, cmd, dt, plant, plant_kind)
        k += 1
        if not (ok and _all_finite(X) and _all_finite(Xd)):
            # the failed state is not logged: the last row is the last finite state
            k -= 1
            status = STATUS_NONFINITE if ok else STATUS_PLANT_SINGULAR
            break
        if abs(X[4]) >= PITCH_STOP:
            k -= 1
            status = STATUS_PITCH_SINGULAR
            break
    return status, k, (LX, LV, LA, Lq, LT, LTc, Ltau, Lw), (Lce, Lcc, Lae, Lac, Lsp)
