"""The barrier filter's estimate of its model's acceleration error, and its compensation.

Under feedback linearization the plant follows ``Ẍ = v + Δ``: ``Δ`` is what the controller's
model gets wrong (0.1 kg of unknown load on 1 kg gives about 0.9 m/s² along gravity). Far from
obstacles the regulator of Eq. (5) carries ``Δ`` as a steady offset from its set point. Near one
it does worse: the barriers of :mod:`cablerobot.core.avoidance_cbf` hold a part against an
obstacle, ``Δ``'s share along that barrier's tangent balances the regulator's weak pull
(Table III's horizontal gain is 1 /s²), and the robot comes to rest short of its goal. With an
exact model, 8 of 11 such hold-ups of the hard campaign's seed 2 reach their goal.

So the filter estimates ``Δ`` from the rate measured at each control step and the command it
sent at the last one (``period`` ``h`` apart), with a first-order low-pass of time constant
``τ_o`` (``AvoidSettings.observer_time``)::

    Δ̂ ← Δ̂ + β ((Ẋ − Ẋ_last) / h − v_last − Δ̂),     β = h / (τ_o + h),

and, near an obstacle, sends ``u − w Δ̂`` for the nominal ``u`` and writes each row for the
acceleration the plant will have (``E·(v + w Δ̂) ≤ b``). The weight ``w`` fades in from 0 at the
safety sphere to 1 over ``AvoidSettings.observer_band`` inside it, so the command does not
jump as the filter starts to act. Away from every obstacle nothing changes: the regulator is
the paper's, its offset included. The estimate runs in the continuous loop
(:mod:`cablerobot.core.integrator`); the digital loop's rate estimate is filtered encoder data
and has no observer (``Δ̂`` stays 0 there).
"""

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def observe_into(tau_o, Xd, period, accel_error, last_rate, last_cmd, observed):
    """One step of the acceleration-error estimate (see the module docstring).

    Parameters
    ----------
    tau_o : float
        ``τ_o`` [s]; 0 switches the estimate off (``accel_error`` left as it is).
    Xd : ndarray, shape (6,)
        Pose rate at this control step.
    period : float
        Control period ``h`` [s].
    accel_error, last_rate, last_cmd : ndarray, shape (6,)
        ``Δ̂`` (updated), ``Ẋ`` at the last control step (rewritten) and the command sent
        then (read).
    observed : ndarray, shape (1,)
        Control steps observed so far in this run; 0 restarts the estimate at ``Δ̂ = 0``.
    """
    if tau_o <= 0.0:
        return
    if observed[0] > 0.0:
        beta = period / (tau_o + period)
        for k in range(6):
            e = (Xd[k] - last_rate[k]) / period - last_cmd[k]
            accel_error[k] += beta * (e - accel_error[k])
    else:
        for k in range(6):
            accel_error[k] = 0.0
    for k in range(6):
        last_rate[k] = Xd[k]
    observed[0] += 1.0


@njit(cache=True, inline="always")
def compensate_into(u, limits, bounds, n_bound, accel_error, w):
    """``u ← u − w Δ̂`` and each row ``E_q·Ẍ ≤ b_q`` (``q < n_bound``) written for the command,
    ``b_q ← b_q − w E_q·Δ̂``."""
    for k in range(6):
        u[k] -= w * accel_error[k]
    for q in range(n_bound):
        s = 0.0
        for k in range(6):
            s += limits[q, k] * accel_error[k]
        bounds[q] -= w * s


@njit(cache=True, inline="always")
def nearest_distance(X, centers, dists, ee_on, cables_on):
    """Smallest distance from an obstacle centre to the end-effector centre (``ee_on``) or to a
    cable segment (``cables_on``) [m]; inf if neither part is guarded."""
    lo = np.inf
    for j in range(centers.shape[0]):
        if ee_on:
            d0, d1, d2 = centers[j, 0] - X[0], centers[j, 1] - X[1], centers[j, 2] - X[2]
            lo = min(lo, np.sqrt(d0 * d0 + d1 * d1 + d2 * d2))
        if cables_on:
            for i in range(dists.shape[1]):
                lo = min(lo, dists[j, i])
    return lo
