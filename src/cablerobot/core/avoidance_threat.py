"""What the guarded law does to one threat: the braking bound, the wall and the dodge.

A threat is the end-effector or a cable point near an obstacle
(:class:`cablerobot.core.avoidance_guarded.Threats`). Once the guarded law has summed every
signal, :func:`guard_threat` holds the command's approach towards each threat to a braking
curve that stops it at the standoff, and pushes it back out by a critically damped wall inside
the standoff; :func:`dodge_threat` widens a predicted near miss of a moving obstacle across its
path. Both change the command continuously in their inputs (:func:`ramp`), so that no term
switches on or off between two samples.
"""

import numpy as np
from numba import njit

from .vec3 import axpy, dot, norm

#: closing speed below which the guarded law does not count a threat as closing in [m/s]
CLOSING_SPEED = 0.01
#: how far ahead the guarded law predicts a near miss [s]
DODGE_HORIZON = 1.0
#: below this time to the closest approach the dodge fades out linearly [s]
DODGE_TAU_MIN = 0.1
#: share of a_max a closing threat is allowed to need for braking to the standoff
BRAKE_SHARE = 0.1
#: rate at which a closing threat's speed is held to the braking curve [1/s]
SPEED_GAIN = 10.0
#: the wall's damping is full once the closing speed is below this × √k_w × depth (1 halves the
#: campaign's command chatter but lets crossing obstacles strike cables more often: not taken)
WALL_ONSET = 10.0


@njit(cache=True, inline="always")
def ramp(x, lo, hi):
    """0 below ``lo``, 1 above ``hi``, linear between: a switch made continuous."""
    if hi <= lo:
        return 1.0 if x >= hi else 0.0
    return min(max((x - lo) / (hi - lo), 0.0), 1.0)


@njit(cache=True, _nrt=False)
def guard_threat(u, v_close, e_hat, lam, k_e, gap, a_max, depth=0.0, stiffness=0.0, weight=1.0):
    """Guarded law: bound the command's approach towards one threat (modifies ``u`` in place).

    With ``a = u·ê`` the commanded acceleration towards the obstacle: an approach ``a > 0``
    is weighted by ``k_e`` (Eq. (17)'s main-signal gain, applied to the approach only, so the
    tangential part still carries the end-effector on towards the goal), and the closing
    speed ``v_c`` (negative: receding) is held to the braking curve
    ``v_b = √(2 a_b gap)``, ``a_b = BRAKE_SHARE · a_max · lam`` the braking the threat point
    is allotted: ``a`` may not exceed ``(SPEED_GAIN (v_b − v_c) − a_b v_c / v_b) / lam`` (no
    less than ``−a_max``): the deceleration that follows the curve (``a_b`` on it) plus a
    proportional pull to it, continuous in ``v_c`` so that the command does not switch
    between free and braking from sample to sample. Inside the standoff (``depth > 0``) ``a``
    is held at or below ``−(k_w depth + 2√k_w min(v_c, c √k_w depth)) / lam``
    (``c = WALL_ONSET``), a critically damped wall of stiffness ``k_w`` that starts at zero
    force on the standoff and pushes the threat back out against whatever carried it in
    (model error, a moving obstacle). The lever factor ``lam`` enters because the threat point
    moves ``lam`` times the end-effector's translation.

    Parameters
    ----------
    u : ndarray, shape (6,)
        Regulator input; its translational part is modified.
    v_close : float
        Closing speed of the threat point towards the obstacle [m/s] (positive: closing).
    e_hat : ndarray, shape (3,)
        Unit direction from the threat point to the obstacle.
    lam : float
        Lever factor, in (0, 1].
    k_e : float
        Eq. (17)'s main-signal gain for this threat, in [0, 1].
    gap : float
        Distance left to the standoff [m] (floored by the caller).
    a_max : float
        Largest braking acceleration of the end-effector [m/s²].
    depth : float
        How far the threat point is inside the standoff [m] (≤ 0 outside).
    stiffness : float
        ``k_w`` [1/s²].
    weight : float
        Share of the change applied, in [0, 1]: a threat fades in over a band instead of
        switching on (its command would jump in one sample).

    Returns
    -------
    float
        The bound now met, ``u·ê`` [m/s²].
    """
    a_in = u[0] * e_hat[0] + u[1] * e_hat[1] + u[2] * e_hat[2]
    target = k_e * a_in if a_in > 0.0 else a_in
    # the curve's own deceleration at this speed (a_b v_c / v_b: exactly a_b on the curve)
    # plus a proportional pull to it; continuous in v_c (receding too), so the bound cannot
    # switch between a free and a braking command from one sample to the next
    a_b = BRAKE_SHARE * a_max * lam
    v_allowed = np.sqrt(2.0 * a_b * gap)
    bound = (SPEED_GAIN * (v_allowed - v_close) - a_b * v_close / v_allowed) / lam
    target = min(target, max(bound, -a_max))
    if depth > 0.0:
        # the damping grows in over the first v_c / (c √k_w) of depth (c = WALL_ONSET): zero
        # force where the threat crosses the standoff, yet full damping almost at once
        sk = np.sqrt(stiffness)
        push = (stiffness * depth + 2.0 * sk * min(v_close, WALL_ONSET * sk * depth)) / lam
        target = min(target, -min(push, a_max))
    target = a_in + weight * (target - a_in)
    for k in range(3):
        u[k] += (target - a_in) * e_hat[k]
    return target


@njit(cache=True, _nrt=False)
def dodge_threat(u, r_vec, w_vec, lam, rho, horizon, a_max, prefer, weight=1.0):
    """Guarded law: widen a predicted near miss to the standoff (modifies ``u`` in place).

    With the threat point at ``r`` from the obstacle and moving at ``w`` relative to it, the
    constant-velocity closest approach is at ``τ* = −r·w/‖w‖²`` with miss vector
    ``m = r + τ* w``. If ``0 < τ* < horizon`` and ``‖m‖ < rho``, the lateral acceleration
    ``2 (rho − ‖m‖)/τ*²`` along ``m̂`` (perpendicular to ``w``) opens the miss to ``rho`` by then;
    it acts through the lever factor ``lam``, is capped at ``a_max``, and fades out linearly for
    ``τ* < DODGE_TAU_MIN`` (with ``τ*`` floored there), so that it has no jump as the closest
    approach arrives; relative speeds below
    ``CLOSING_SPEED`` are left to :func:`guard_threat` (a prediction would only chatter). A
    head-on approach (``m ≈ 0``) dodges along ``prefer``'s component
    perpendicular to ``w``.
    """
    ww = dot(w_vec, w_vec)
    # creeping (below CLOSING_SPEED, or five times that inside the standoff): the approach
    # bound handles it and a prediction would only chatter; the dodge fades in over twice
    # that speed, the speed threshold over a tenth of the standoff, the horizon over its last
    # quarter, so that no gate switches the command in one sample
    inside = ramp(rho - norm(r_vec), 0.0, 0.1 * rho)
    slow = CLOSING_SPEED * (1.0 + 4.0 * inside)
    fade = ramp(np.sqrt(ww), slow, 2.0 * slow)
    if fade == 0.0:
        return
    tau = -dot(r_vec, w_vec) / ww
    fade *= ramp(horizon - tau, 0.0, 0.25 * horizon)
    if tau <= 0.0 or fade == 0.0:
        return
    miss = axpy(tau, w_vec, r_vec)
    nm = norm(miss)
    if nm >= rho:
        return
    if nm > 1e-4:
        dirn = (miss[0] / nm, miss[1] / nm, miss[2] / nm)
    else:
        sw = np.sqrt(ww)
        wn = (w_vec[0] / sw, w_vec[1] / sw, w_vec[2] / sw)
        side = axpy(-dot(prefer, wn), wn, prefer)
        nd = norm(side)
        if nd < 1e-9:
            return
        dirn = (side[0] / nd, side[1] / nd, side[2] / nd)
    # continuous as the closest approach arrives (τ* → 0), where dodging no longer widens the
    # miss and the approach bound takes over: a switch there would be a one-sample torque spike
    t_eff = max(tau, DODGE_TAU_MIN)
    a = min(2.0 * (rho - nm) / (t_eff * t_eff) * min(tau / DODGE_TAU_MIN, 1.0) / lam, a_max)
    a *= weight * fade
    for k in range(3):
        u[k] += a * dirn[k]
