"""The experiment-like closed loop of Section 5: a digital two-rate controller on hardware.

Three rates, each a whole number of integration steps ``dt``:

* the **plant** (:mod:`cablerobot.core.drive`: motors, gears, cables, the end-effector of
  Eq. (1)) is integrated by RK4 at ``dt``;
* the **outer loop**, every ``outer_every`` steps (the paper: 0.1 s), reads the latest measured
  pose and its filtered rate (:mod:`cablerobot.core.sensors`), runs the avoidance law and the
  feedback linearization of Eq. (6) with the controller's model, and holds until the next
  update: the feed-forward motor torques ``τ_ff`` and a drum reference that starts from the
  encoder reading with the drum speed and acceleration the command implies,
  ``β_ref(s) = β_enc + β̇₀ s + ½ β̈_cmd s²``;
* the **inner loop**, every ``inner_every`` steps (0.01 s), reads the encoders and realises
  that reference: ``τ = τ_ff + k_p (β_ref − β_enc) + k_d (β̇_ref − β̇_enc) + k_i ∫(β_ref − β_enc)``,
  turned into a PWM duty for the DC motor (saturated at ±1) or applied as it is (ideal motor).

With ideal sensors, ideal motors, rigid cables, no backlash and both periods equal to ``dt``
this is, operation for operation, the continuous loop with the motor-driven plant
(:func:`cablerobot.core.integrator.run_closed_loop`, ``PLANT_MOTOR``).
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from .avoidance import avoidance_input_into, avoidance_workspace, must_give_way
from .control import feedback_linearization_given
from .drive import CABLE_RIGID, derivative, drum_side, duty_for, motor_torque
from .give_way import give_way
from .integrator import (
    STATUS_CONTROLLER_SINGULAR,
    STATUS_NONFINITE,
    STATUS_OK,
    STATUS_PLANT_SINGULAR,
    all_finite,
    sample_stop,
    step_stop,
)
from .kinematics import cable_state
from .linalg import matvec
from .logs import log_buffers, record_sample
from .motors import drum_speeds
from .scene import clearances_into, geometry_buffers, scene_geometry_into
from .sensors import (
    SENSORS_IDEAL,
    encoder_reading,
    filtered_rate,
    measure_pose,
    measure_tensions,
    seed,
)


class Digital(NamedTuple):
    """Rates and inner-loop gains of the digital controller."""

    outer_every: int  #: outer period in integration steps
    inner_every: int  #: inner period in integration steps (divides outer_every)
    kp: np.ndarray  #: (n,) inner proportional gain [N·m/rad]
    kd: np.ndarray  #: (n,) inner derivative gain [N·m·s/rad]
    ki: np.ndarray  #: (n,) inner integral gain [N·m/(rad·s)]


class DigitalLogs(NamedTuple):
    """Signals of the digital loop beside :class:`cablerobot.core.logs.Logs`."""

    X_est: np.ndarray  #: (k, 6) pose the outer loop used (held between its updates)
    Xd_est: np.ndarray  #: (k, 6) its rate estimate
    command: np.ndarray  #: (k, n) duty cycles (DC motors) or torques (ideal) applied
    saturated: np.ndarray  #: (k, n) 1.0 where the duty was clipped at ±1
    beta: np.ndarray  #: (k, n) drum angles [rad]
    beta_enc: np.ndarray  #: (k, n) encoder readings [rad]
    beta_ref: np.ndarray  #: (k, n) inner-loop reference [rad]
    T_meas: np.ndarray  #: (k, n) load-cell readings [N]


@njit(cache=True)
def _step(y, cmd, dt, plant, drum_plant, hw, k1):
    """One RK4 step of the hardware state from its first stage ``k1``; returns ``y, ok``."""
    y2 = y + 0.5 * dt * k1
    k2, _, ok2 = derivative(y2, cmd, plant, drum_plant, hw)
    y3 = y + 0.5 * dt * k2
    k3, _, ok3 = derivative(y3, cmd, plant, drum_plant, hw)
    y4 = y + dt * k3
    k4, _, ok4 = derivative(y4, cmd, plant, drum_plant, hw)
    return y + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4), ok2 and ok3 and ok4


@njit(cache=True)
def run_digital_loop(y0, plant, model_hat, dist, X_goal, K, obstacles, avoid, loop, digital,
                     sensors, hw):  # fmt: skip
    """Simulate the experiment-like loop from the hardware state ``y0`` (module docstring).

    Parameters
    ----------
    y0 : ndarray, shape (12 + 4n,)
        Initial ``[X, Ẋ, β, β̇, β_m, β̇_m]`` (:mod:`cablerobot.core.drive`).
    plant, model_hat : Model
    dist : Distribution
    X_goal : ndarray, shape (6,)
    K : ndarray, shape (6, 12)
    obstacles : Obstacles
    avoid : AvoidSettings
    loop : Loop
        ``n_steps``, ``dt`` and the stop rules (``ctrl_every`` and ``plant_kind`` are unused).
    digital : Digital
    sensors : Sensors
    hw : Hardware

    Returns
    -------
    status : int
    k_end : int
    logs : Logs
        ``T`` the cables' true tensions, ``T_cmd`` the outer loop's Eq. (6) tensions, ``tau``
        the torques at the gear outputs, ``omega`` the drum speeds.
    dlogs : DigitalLogs
    """
    dt, n_steps = loop.dt, loop.n_steps
    n = plant.anchors.shape[0]
    n_obs = obstacles.radius.shape[0]
    rows = n_steps + 1
    logs = log_buffers(rows, n, n_obs)
    dlogs = DigitalLogs(np.empty((rows, 6)), np.empty((rows, 6)), np.empty((rows, n)),
                        np.zeros((rows, n)), np.empty((rows, n)), np.empty((rows, n)),
                        np.empty((rows, n)), np.empty((rows, n)))  # fmt: skip
    work = avoidance_workspace(n_obs, n)
    geo_est = geometry_buffers(n_obs, n)
    geo_true = geometry_buffers(n_obs, n)
    ce = np.empty(n_obs)
    cc = np.empty((n_obs, n))
    drum_plant = drum_side(plant, hw)
    r_hat = model_hat.drum_radius
    ideal = sensors.kind == SENSORS_IDEAL
    seed(sensors.seed)
    # the pose history the delayed camera / laser reading looks back into
    hist = np.empty((sensors.pose_delay + 1, 6))
    X_meas = y0[0:6].copy()
    X_meas_old = y0[0:6].copy()
    X_est = y0[0:6].copy()
    Xd_est = y0[6:12].copy()
    beta_enc = np.empty(n)
    beta_enc_old = np.empty(n)
    betad_enc = np.zeros(n)
    beta_ref0 = np.empty(n)
    betad_ref0 = np.zeros(n)
    betadd_cmd = np.zeros(n)
    integral = np.zeros(n)
    tau_ff = np.zeros(n)
    Tc = np.zeros(n)
    cmd = np.zeros(n)
    sat = np.zeros(n)
    T_meas = np.zeros(n)
    tau_log = np.empty(n)
    residual = 0.0
    t_outer = 0.0
    y = y0.copy()
    status = STATUS_OK
    k = 0
    while True:
        X = y[0:6]
        Xd = y[6:12]
        q, S, _ = cable_state(X, Xd, plant.anchors, plant.attachments)
        k1, T, okp = derivative(y, cmd, plant, drum_plant, hw)
        beta, betad = _drum_angles(y, q, S, plant, hw)
        motor_side = _encoder_side(y, beta, betad, hw)
        hist[k % hist.shape[0]] = X
        # -- sensors ---------------------------------------------------------------------
        if k % sensors.pose_every == 0:
            if ideal:
                X_meas[:] = X
                Xd_est[:] = Xd
            else:
                lag = min(sensors.pose_delay, k)
                measure_pose(hist[(k - lag) % hist.shape[0]], sensors, X_meas)
                if k > 0:
                    period = sensors.pose_every * dt
                    for c in range(6):
                        Xd_est[c] = filtered_rate(X_meas[c], X_meas_old[c], period, Xd_est[c],
                                                  sensors.rate_filter)  # fmt: skip
                X_meas_old[:] = X_meas
            if ideal:
                T_meas[:] = T
            else:
                measure_tensions(T, sensors, T_meas)
        # -- outer loop: feedback linearization on the measured state ----------------------
        if k % digital.outer_every == 0:
            X_est[:] = X_meas
            _, Sh, biash = cable_state(X_est, Xd_est, model_hat.anchors, model_hat.attachments)
            if n_obs > 0:
                scene_geometry_into(X_est, k * dt, model_hat.anchors, model_hat.attachments,
                                    obstacles, geo_est)  # fmt: skip
            near, n_bound = avoidance_input_into(X_est, Xd_est, y0[0:6], X_goal, K,
                                                 model_hat.anchors, obstacles, avoid, geo_est,
                                                 work)  # fmt: skip
            u = work.u
            Tc, tau_ff, okc, residual = feedback_linearization_given(
                X_est, Xd_est, u, model_hat, dist, Sh, biash
            )
            if okc and must_give_way(avoid, near, Tc, work, n_bound):
                u, Tc, tau_ff, _, okc, residual = give_way(
                    X_est, Xd_est, u, Tc, tau_ff, residual, model_hat, dist, avoid.tension_floor,
                    work.metric, work.limits, work.bounds, work.weights, n_bound, Sh, biash,
                )  # fmt: skip
            if not okc:
                status = STATUS_CONTROLLER_SINGULAR
            betad_ref0 = drum_speeds(matvec(Sh, Xd_est), r_hat)
            betadd_cmd = drum_speeds(matvec(Sh, u) + biash, r_hat)
            t_outer = k * dt
            for i in range(n):
                a = motor_side[0][i]
                beta_ref0[i] = a if ideal else encoder_reading(a, sensors.encoder_counts)
                integral[i] = 0.0
        # -- inner loop: encoders and the motor command ------------------------------------
        s = k * dt - t_outer
        if k % digital.inner_every == 0:
            for i in range(n):
                if ideal:
                    beta_enc[i] = motor_side[0][i]
                    betad_enc[i] = motor_side[1][i]
                else:
                    beta_enc[i] = encoder_reading(motor_side[0][i], sensors.encoder_counts)
                    if k > 0:
                        betad_enc[i] = filtered_rate(beta_enc[i], beta_enc_old[i],
                                                     digital.inner_every * dt, betad_enc[i],
                                                     sensors.rate_filter)  # fmt: skip
                    beta_enc_old[i] = beta_enc[i]
                ref = beta_ref0[i] + betad_ref0[i] * s + 0.5 * betadd_cmd[i] * s * s
                refd = betad_ref0[i] + betadd_cmd[i] * s
                e = ref - beta_enc[i]
                integral[i] += e * digital.inner_every * dt
                want = tau_ff[i] + digital.kp[i] * e + digital.kd[i] * (refd - betad_enc[i])
                want += digital.ki[i] * integral[i]
                cmd[i], clipped = duty_for(hw, i, want, betad_enc[i])
                sat[i] = 1.0 if clipped else 0.0
            # the command changed: the plant's first RK4 stage must see it
            k1, T, okp = derivative(y, cmd, plant, drum_plant, hw)
        if status == STATUS_OK and not (all_finite(tau_ff) and all_finite(Tc)):
            status = STATUS_NONFINITE
        if status == STATUS_OK and not (okp and all_finite(k1)):
            status = STATUS_PLANT_SINGULAR
        if status != STATUS_OK:
            k -= 1
            break
        for i in range(n):
            tau_log[i] = motor_torque(hw, i, cmd[i], motor_side[1][i])
            dlogs.beta_ref[k, i] = beta_ref0[i] + betad_ref0[i] * s + 0.5 * betadd_cmd[i] * s * s
        if n_obs > 0:
            scene_geometry_into(X, k * dt, plant.anchors, plant.attachments, obstacles, geo_true)
            clearances_into(X, geo_true, obstacles.radius, avoid.ee_radius, ce, cc)
        record_sample(logs, k, X, Xd, k1[6:12], q, T, Tc, tau_log, betad, residual, work, ce, cc,
                      X_goal)  # fmt: skip
        dlogs.X_est[k] = X_est
        dlogs.Xd_est[k] = Xd_est
        dlogs.command[k] = cmd
        dlogs.saturated[k] = sat
        dlogs.beta[k] = beta
        dlogs.beta_enc[k] = beta_enc
        dlogs.T_meas[k] = T_meas
        status = sample_stop(loop, n_obs, ce, cc, T)
        if status != STATUS_OK or k == n_steps:
            break
        pitch_before = y[4]
        y, ok = _step(y, cmd, dt, plant, drum_plant, hw, k1)
        status = step_stop(ok, all_finite(y), y[4], pitch_before)
        if status != STATUS_OK:
            break  # the failed state is not logged
        k += 1
    return status, k, logs, dlogs


@njit(cache=True)
def _drum_angles(y, q, S, plant, hw):
    """Drum angles and speeds: the state's (elastic cables) or the cables' (rigid)."""
    n = q.shape[0]
    if hw.cable_kind != CABLE_RIGID:
        return y[12 : 12 + n].copy(), y[12 + n : 12 + 2 * n].copy()
    r = plant.drum_radius
    qd = matvec(S, y[6:12])
    beta = np.empty(n)
    for i in range(n):
        beta[i] = hw.beta0[i] - (q[i] - hw.free_length0[i]) / r[i]
    return beta, drum_speeds(qd, r)


@njit(cache=True)
def _encoder_side(y, beta, betad, hw):
    """Angle and speed the encoders sit on: the motor side of each gear (the drum without play)."""
    n = beta.shape[0]
    a = beta.copy()
    w = betad.copy()
    for i in range(n):
        if hw.backlash[i] > 0.0:
            a[i] = y[12 + 2 * n + i]
            w[i] = y[12 + 3 * n + i]
    return a, w
