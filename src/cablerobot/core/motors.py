"""Drums and DC motors, Eq. (2): ``τ = r T + J β̈ + C_v β̇`` with ``β̇ = −q̇ / r``.

``β`` is the drum's winding angle: it grows when the cable is reeled in (the length shrinks).
"""

from numba import njit


@njit(cache=True)
def drum_speeds(qd, drum_radius):
    """Drum speeds ``β̇ = −q̇ / r`` [rad/s] from cable-length rates ``q̇`` [m/s]."""
    return -qd / drum_radius


@njit(cache=True)
def motor_torques(T, betadd, betad, drum_radius, drum_inertia, viscous):
    """Motor torques of Eq. (2), ``τ = r T + J β̈ + C_v β̇`` [N·m].

    Parameters
    ----------
    T : ndarray, shape (n,)
        Cable tensions [N].
    betadd, betad : ndarray, shape (n,)
        Drum accelerations [rad/s²] and speeds [rad/s].
    drum_radius, drum_inertia, viscous : ndarray, shape (n,)
        ``r`` [m], ``J`` [kg·m²], ``C_v`` [N·m·s/rad].
    """
    return drum_radius * T + drum_inertia * betadd + viscous * betad


@njit(cache=True, inline="always")
def drum_motion_into(S, Xd, Xdd, bias, drum_radius, betad, betadd):
    """Drum speeds ``β̇ = −S_J Ẋ / r`` and accelerations ``β̈ = −(S_J Ẍ + Ṡ_J Ẋ) / r`` of
    inextensible cables, into ``betad`` and ``betadd`` (shape (n,); ``bias`` is ``Ṡ_J Ẋ``)."""
    for i in range(S.shape[0]):
        qd = 0.0
        qdd = 0.0
        for k in range(6):
            qd += S[i, k] * Xd[k]
            qdd += S[i, k] * Xdd[k]
        betad[i] = -qd / drum_radius[i]
        betadd[i] = -(qdd + bias[i]) / drum_radius[i]


@njit(cache=True, inline="always")
def motor_torques_into(T, betadd, betad, drum_radius, drum_inertia, viscous, tau):
    """:func:`motor_torques` into ``tau``, Eq. (2) (allocates nothing)."""
    for i in range(T.shape[0]):
        tau[i] = drum_radius[i] * T[i] + drum_inertia[i] * betadd[i] + viscous[i] * betad[i]


@njit(cache=True)
def torque_envelope(omega, stall_torque, no_load_speed):
    """Torque limits of the DC-motor torque–speed line.

    ``−τ_s (1 + β̇/ω_n) ≤ τ ≤ τ_s (1 − β̇/ω_n)``: the motor delivers its stall torque at rest
    and none at its no-load speed in the driving direction.

    Parameters
    ----------
    omega : ndarray
        Drum (motor) speeds ``β̇`` [rad/s].
    stall_torque, no_load_speed : ndarray or float
        ``τ_s`` [N·m] and ``ω_n`` [rad/s], broadcast against ``omega``.

    Returns
    -------
    lower, upper : ndarray
        Lower and upper torque bound [N·m], same shape as ``omega``.

    Examples
    --------
    >>> import numpy as np
    >>> lo, hi = torque_envelope(np.array([15.0]), 0.75, 30.0)
    >>> float(lo[0]), float(hi[0])
    (-1.125, 0.375)
    """
    ratio = omega / no_load_speed
    return -stall_torque * (1.0 + ratio), stall_torque * (1.0 - ratio)
