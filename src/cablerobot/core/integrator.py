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

from .accel_observer import observe_into
from .avoidance import (
    LAW_CBF,
    AvoidWork,
    any_near,
    avoidance_terms_into,
    avoidance_workspace,
    main_signal_into,
    must_give_way,
    smooth_command_into,
)
from .control import ControlWork, control_work, feedback_linearization_into
from .dynamics import DynamicsWork, dynamics_work
from .escape import SEARCH_IDLE, EscapeWork, escape_into, escape_search_into, escape_work
from .give_way import GiveWayWork, give_way_general_into, give_way_shortcut_into, give_way_work
from .kinematics import CableState, cable_state_buffers, cable_state_into
from .linalg import min_of
from .logs import extremes_buffers, log_buffers, note_sample, record_row, reset_extremes
from .motors import drum_motion_into, motor_torques_into
from .plant import PlantWork, plant_work
from .refuge import PLAN_EVERY, RefugeWork, plan_target, refuge_work
from .scene import Geometry, clearances_of, geometry_buffers, scene_geometry_rotated_into
from .step import PLANT_TENSION, RK4Work, plant_response_into, rk4_step_into, rk4_work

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
def sample_stop(loop, n_obs, ce, cc, T):
    """Stop rule after a sample is logged: a collision or a slack cable (``STATUS_OK``: go on)."""
    # min_of, not ndarray.min: the loop runs without reference counting (closed_loop_steps)
    if loop.stop_on_collision and n_obs > 0 and min(min_of(ce), min_of(cc.reshape(cc.size))) <= 0:
        return STATUS_COLLISION
    if loop.stop_on_slack and min_of(T) < 0.0:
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


@njit(cache=True, inline="always")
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
    plant_kind: int  #: PLANT_TENSION or PLANT_MOTOR (:mod:`cablerobot.core.step`)
    stop_on_slack: bool  #: stop at the first sample with a negative plant tension
    stop_on_collision: bool  #: stop at the first sample with a clearance ≤ 0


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
    logs = log_buffers(loop.n_steps + 1, plant.anchors.shape[0], obstacles.radius.shape[0])
    status, k = run_closed_loop_into(X0, Xd0, plant, model_hat, dist, X_goal, K, obstacles, avoid,
                                     loop, logs, extremes_buffers())  # fmt: skip
    return status, k, logs


@njit(cache=True)
def run_closed_loop_into(X0, Xd0, plant, model_hat, dist, X_goal, K, obstacles, avoid, loop, logs,
                         ext):  # fmt: skip
    """:func:`run_closed_loop` into given logs, and its running extremes into ``ext`` (a
    :class:`~cablerobot.core.logs.RunExtremes`); returns ``status, k_end``.

    Sample ``k`` is logged in row ``k % rows`` (``rows`` the logs' length): logs of
    ``n_steps + 1`` rows or more keep the whole run; fewer keep its last ``rows`` samples (a
    ring), which is all a batch that reads ``ext`` needs (a few kilobytes in the cache instead
    of megabytes written at every run).

    The buffers are made here, once per run (:func:`loop_work`); the samples are stepped by
    :func:`closed_loop_steps`, which allocates nothing.
    """
    lw = loop_work(plant.anchors.shape[0], obstacles.radius.shape[0], avoid.refuge_step)
    return closed_loop_steps(X0, X0.copy(), Xd0.copy(), plant, model_hat, dist, X_goal, K,
                             obstacles, avoid, loop, logs, ext, lw)  # fmt: skip


class LoopWork(NamedTuple):
    """The buffers one closed-loop run reuses at every sample (:func:`loop_work`)."""

    cable: CableState  #: the sample's cable state (:mod:`cablerobot.core.kinematics`)
    cable_stage: CableState  #: an RK4 stage's
    rk4: RK4Work  #: the RK4 stages (:mod:`cablerobot.core.step`)
    dynamics: DynamicsWork  #: the plant's Eq. (1) terms (:mod:`cablerobot.core.dynamics`)
    plant: PlantWork  #: the plant's response (:mod:`cablerobot.core.plant`)
    control: ControlWork  #: the feedback linearization (:mod:`cablerobot.core.control`)
    avoid: AvoidWork  #: the avoidance terms (:mod:`cablerobot.core.avoidance`)
    give_way: GiveWayWork  #: the give-way QP (:mod:`cablerobot.core.give_way`)
    geometry: Geometry  #: obstacles and cables at the sample (:mod:`cablerobot.core.scene`)
    ee_clearance: np.ndarray  #: (m,) end-effector clearance to each obstacle [m]
    cable_clearance: np.ndarray  #: (m, n) clearance of each cable to each obstacle [m]
    accel: np.ndarray  #: (6,) the plant's acceleration at the sample
    tension: np.ndarray  #: (n,) its cable tensions [N]
    tension_cmd: np.ndarray  #: (n,) commanded tensions, held between control steps [N]
    torque_cmd: np.ndarray  #: (n,) commanded torques, held between control steps [N·m]
    torque_log: np.ndarray  #: (n,) logged torques, Eq. (2) with the actual drum motion [N·m]
    drum_speed: np.ndarray  #: (n,) drum speeds [rad/s]
    drum_accel: np.ndarray  #: (n,) drum accelerations [rad/s²]
    refuge: RefugeWork  #: the barrier filter's refuges (:mod:`cablerobot.core.refuge`)
    escape: EscapeWork  #: … and its escapes from a stall (:mod:`cablerobot.core.escape`)


@njit(cache=True)
def loop_work(n, m, refuge_step):
    """:class:`LoopWork` for ``n`` cables and ``m`` obstacles (the held commands start at 0),
    with a refuge lattice of spacing ``refuge_step`` [m]."""
    work = avoidance_workspace(m, n)
    return LoopWork(cable_state_buffers(n), cable_state_buffers(n), rk4_work(n), dynamics_work(),
                    plant_work(n), control_work(n), work, give_way_work(n, work.limits.shape[0]),
                    geometry_buffers(m, n), np.empty(m), np.empty((m, n)), np.empty(6),
                    np.empty(n), np.zeros(n), np.zeros(n), np.empty(n), np.empty(n),
                    np.empty(n), refuge_work(n, refuge_step), escape_work(n, m))  # fmt: skip


@njit(cache=True, _nrt=False)
def closed_loop_steps(X0, X, Xd, plant, model_hat, dist, X_goal, K, obstacles, avoid, loop, logs,
                      ext, lw):  # fmt: skip
    """Step a closed-loop run from ``(X, Ẋ)`` (updated in place) with the buffers ``lw`` (a
    :class:`LoopWork`); returns ``status, k_end``. ``X0`` is the run's start pose; the other
    arguments are those of :func:`run_closed_loop_into`.

    It allocates nothing, and is compiled without numba's reference counting (``_nrt=False``;
    the functions it inlines take that flag, and every other function it calls states its own,
    as numba would otherwise compile each with the flags of whichever caller met it first:
    ``tests/test_compile_flags.py``). Numba counts the references of every array of every
    structure a compiled function receives, and the structures passed here (models, cable
    states, avoidance buffers, geometry) hold dozens of arrays: a profile of the plain batch
    put 44 % of the compiled time in ``NRT_incref`` and ``NRT_decref``. Without them a step
    costs about 0.6 of what it did through ``simulate`` (``bench_interleaved``) and about half
    in a batch.

    What keeps this safe: nothing in here allocates (numba refuses to compile an allocation
    without reference counting, so a new one cannot slip in), and the one callee that must
    allocate, :func:`cablerobot.core.tension_distribution.distribute_into` (the active-set
    tension QP), keeps its reference counting (``_nrt=True``) and hands back numbers only: an
    array returned from it would never be freed.
    """
    cs, cs_stage, rk, dw, pw = lw.cable, lw.cable_stage, lw.rk4, lw.dynamics, lw.plant
    cw, work, gw, geometry = lw.control, lw.avoid, lw.give_way, lw.geometry
    ce, cc, a, T, Tc = lw.ee_clearance, lw.cable_clearance, lw.accel, lw.tension, lw.tension_cmd
    tau, tau_log, omega, betadd = lw.torque_cmd, lw.torque_log, lw.drum_speed, lw.drum_accel
    dt, ctrl_every, plant_kind = loop.dt, loop.ctrl_every, loop.plant_kind
    n_steps = loop.n_steps
    n = plant.anchors.shape[0]
    n_obs = obstacles.radius.shape[0]
    r, J, Cv = plant.drum_radius, plant.drum_inertia, plant.viscous
    residual = 0.0
    status = STATUS_OK
    avoid_any = (avoid.ee_on or avoid.cables_on) and n_obs > 0
    smoothed = False  # the guarded law's command low-pass acted at the last control step
    rw = lw.refuge
    target = rw.target  # where the nominal command steers: the goal, or a refuge
    for c in range(6):
        target[c] = X_goal[c]
    refuge_on = avoid_any and avoid.law == LAW_CBF and avoid.refuge_horizon > 0.0
    rows = logs.X.shape[0]
    work.observed[0] = 0.0  # the acceleration-error estimate starts afresh with each run
    for j in range(n_obs):
        for c in range(3):
            work.hand[j, c] = 0.0  # and no slide has a side yet
    reset_extremes(ext)
    k = 0
    while True:
        cable_state_into(X, Xd, plant.anchors, plant.attachments, cs, True)
        if n_obs > 0:
            # one geometry per sample serves the law (model) and the log (plant); they differ
            # only if the model's geometry differs, which Scenario does not allow
            scene_geometry_rotated_into(X, cs.R, k * dt, plant.anchors, plant.attachments,
                                        obstacles, geometry)  # fmt: skip
        if k % ctrl_every == 0:
            if avoid.law == LAW_CBF:
                observe_into(avoid.observer_time, Xd, dt * ctrl_every, work.accel_error,
                             work.last_rate, work.last_cmd, work.observed)  # fmt: skip
            if refuge_on and (k // ctrl_every) % PLAN_EVERY == 0:
                plan_target(X, X_goal, X0, model_hat, dist, avoid, geometry, obstacles.radius, rw,
                            cw)  # fmt: skip
                escape_into(X, Xd, X_goal, K, model_hat, dist, avoid, geometry, obstacles.radius,
                            rw, lw.escape, cw)  # fmt: skip
            if refuge_on and lw.escape.phase[0] != SEARCH_IDLE:
                # a choice of via poses in progress: one way of it per control step (before the
                # command: its static checks use the control scratch)
                escape_search_into(X_goal, K, model_hat, dist, avoid, obstacles.radius, rw,
                                   lw.escape, cw)  # fmt: skip
            # avoidance_input_into, in parts: the law's call is made only where it acts
            main_signal_into(X, Xd, target, K, work.u, work.u_main, work.ee_active,
                             work.cable_active, work.setpoints)  # fmt: skip
            near = avoid_any and any_near(X, geometry.centers, geometry.dist, avoid)
            n_bound = 0
            if near:
                n_bound = avoidance_terms_into(X, Xd, X0, target, model_hat.anchors, obstacles,
                                               avoid, geometry, cs.R, cs.P, cs.Pd,
                                               work)  # fmt: skip
            okc, residual = feedback_linearization_into(Xd, work.u, model_hat, dist, cs.S, cs.P,
                                                        cs.Pd, cs.bias, Tc, tau, cw)  # fmt: skip
            if okc and must_give_way(avoid, near, Tc, work, n_bound):
                # near an obstacle the guarded law never asks a cable to push (below the floor);
                # the barrier filter also keeps every barrier row
                # give_way_into in its two parts: the shortcut inlined here (the barrier
                # filter's usual case; a call would pass every array of four structures)
                if give_way_shortcut_into(work.u, Tc, model_hat, dist, avoid.tension_floor,
                                          work.metric, work.limits, work.bounds, work.weights,
                                          n_bound, Xd, cs.S, cs.P, cs.bias, gw, cw, Tc,
                                          tau):  # fmt: skip
                    residual = 0.0
                else:
                    _, okc, residual = give_way_general_into(
                        work.u, Tc, residual, model_hat, dist, avoid.tension_floor, work.metric,
                        work.limits, work.bounds, work.weights, n_bound, Xd, cs.S, cs.P, cs.Pd,
                        cs.bias, gw, cw, Tc, tau,
                    )  # fmt: skip
                sent = gw.v
            else:
                sent = work.u
            for c in range(6):
                work.last_cmd[c] = sent[c]  # what the observer compares the next rate with
            smoothed = okc and smooth_command_into(avoid, near, dt * ctrl_every, Tc, tau, work,
                                                   smoothed)  # fmt: skip
            if not okc:
                status = STATUS_CONTROLLER_SINGULAR
        if status == STATUS_OK and not (all_finite(tau) and all_finite(Tc)):
            status = STATUS_NONFINITE
        cmd = Tc if plant_kind == PLANT_TENSION else tau
        okp = plant_response_into(Xd, cmd, plant, plant_kind, cs, a, T, dw, pw)
        if status == STATUS_OK and not (okp and all_finite(a)):
            status = STATUS_PLANT_SINGULAR
        if status != STATUS_OK:
            # nothing computed at this sample is trustworthy: the logs end one row earlier
            k -= 1
            break
        drum_motion_into(cs.S, Xd, a, cs.bias, r, omega, betadd)
        if plant_kind == PLANT_TENSION:
            # Eq. (2) with the drum motion that the tensions actually produce
            motor_torques_into(T, betadd, omega, r, J, Cv, tau_log)
        else:
            for i in range(n):
                tau_log[i] = tau[i]
        if n_obs > 0:
            clearances_of(X, geometry.centers, geometry.dist, obstacles.radius, avoid.ee_radius, ce,
                          cc)  # fmt: skip
        record_row(logs, k % rows, X, Xd, a, cs.q, T, Tc, tau_log, omega, residual,
                   work.ee_active, work.cable_active, work.setpoints, ce, cc, target)  # fmt: skip
        note_sample(ext, k, T, ce, cc)
        status = sample_stop(loop, n_obs, ce, cc, T)
        if status != STATUS_OK or k == n_steps:
            break
        pitch_before = X[4]
        ok = rk4_step_into(X, Xd, a, cmd, dt, plant, plant_kind, rk, cs_stage, dw, pw)
        status = step_stop(ok, all_finite(X) and all_finite(Xd), X[4], pitch_before)
        if status != STATUS_OK:
            break  # the failed state is not logged: the last row is the last good state
        k += 1
    return status, k
