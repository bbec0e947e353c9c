"""The robot as hardware: voltage-limited DC gear motors, gear backlash and elastic cables.

This is the plant of the experiment-like (digital) loop, :mod:`cablerobot.core.digital_loop`.
Its state is ``y = [X, Ẋ, β, β̇, β_m, β̇_m]`` (6 + 6 + 4n): pose, drum angles ``β`` (winding:
growing when a cable is reeled in) and, on the far side of the gear's play, the motor output
angles ``β_m``. Three switches (:class:`Hardware`):

Motors (``motor_kind``)
    ``MOTOR_IDEAL``: the commanded torque reaches the gear output. ``MOTOR_DC``: a DC motor
    with gear, driven by PWM at duty ``d ∈ [−1, 1]`` from the supply ``V``; with its electrical
    time constant neglected, ``τ_m = (k/R)(d V − k β̇_m)`` at the gear output, ``k`` the torque
    (= back-emf) constant and ``R`` the winding resistance, both referred to the output shaft.
    Full duty gives the torque–speed line ``τ_s (1 − β̇/ω_n)`` with ``τ_s = kV/R``, ``ω_n = V/k``.
Gear (``backlash``)
    0: the motor output and the drum are one body (``β_m = β``). Otherwise the gear has a play
    of ``backlash`` [rad] and transmits ``τ_g = k_g dz(β_m − β) + c_g (β̇_m − β̇)`` only where
    the play is closed (``dz`` the dead zone of half-width ``backlash/2``); the drum's inertia
    is split: ``J_m`` on the motor side, ``J − J_m`` on the drum side.
Cables (``cable_kind``)
    ``CABLE_RIGID``: inextensible, so ``β`` follows the cable lengths (``β̇ = −q̇/r``) and the
    drums' inertia and friction are reflected into Eq. (1) (:mod:`cablerobot.core.plant`).
    ``CABLE_ELASTIC``: an axial spring–damper from the drum: free length
    ``ℓ = ℓ₀ − r (β − β₀)``, ``T = max(0, (EA/ℓ)(q − ℓ) + c (q̇ − ℓ̇))`` (a cable cannot push:
    a slack elastic cable carries no tension, and the log says how often).

Drum dynamics, Eq. (2): ``J β̈ = τ − r T − C_v β̇`` (``C_v`` on the motor side with backlash).
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from .dynamics import coriolis, gravity_vector, solve_mass_matrix
from .kinematics import cable_state
from .linalg import matvec, rmatvec
from .model import Model
from .plant import plant_acceleration_given

MOTOR_IDEAL = 0
MOTOR_DC = 1
CABLE_RIGID = 0
CABLE_ELASTIC = 1


class Hardware(NamedTuple):
    """Motors, gears and cables of the experiment-like plant (SI units, per cable arrays)."""

    motor_kind: int  #: MOTOR_IDEAL or MOTOR_DC
    supply_voltage: float  #: V [V]
    torque_constant: np.ndarray  #: (n,) k at the gear output [N·m/A = V·s/rad]
    resistance: np.ndarray  #: (n,) R [Ω]
    cable_kind: int  #: CABLE_RIGID or CABLE_ELASTIC
    axial_stiffness: np.ndarray  #: (n,) EA [N]
    axial_damping: np.ndarray  #: (n,) c [N·s/m]
    backlash: np.ndarray  #: (n,) total play of the gear [rad] (0: none)
    gear_stiffness: np.ndarray  #: (n,) k_g [N·m/rad]
    gear_damping: np.ndarray  #: (n,) c_g [N·m·s/rad]
    motor_inertia: np.ndarray  #: (n,) J_m, the motor side's share of J [kg·m²]
    free_length0: np.ndarray  #: (n,) ℓ₀, unstretched cable length at β = β₀ [m]
    beta0: np.ndarray  #: (n,) β₀ [rad]


@njit(cache=True, inline="always")
def motor_torque(hw, i, command, speed):
    """Torque [N·m] at gear output ``i``: the command itself (ideal) or the DC motor's at duty
    ``command`` and output speed ``speed`` [rad/s]."""
    if hw.motor_kind == MOTOR_IDEAL:
        return command
    k = hw.torque_constant[i]
    return k / hw.resistance[i] * (command * hw.supply_voltage - k * speed)


@njit(cache=True)
def duty_for(hw, i, torque, speed):
    """PWM duty (clipped to ``[−1, 1]``) for a wanted output torque at ``speed``, and whether it
    saturated; the ideal motor takes the torque itself."""
    if hw.motor_kind == MOTOR_IDEAL:
        return torque, False
    k = hw.torque_constant[i]
    d = (torque * hw.resistance[i] / k + k * speed) / hw.supply_voltage
    if d > 1.0:
        return 1.0, True
    if d < -1.0:
        return -1.0, True
    return d, False


@njit(cache=True)
def cable_tensions(q, qd, beta, betad, model, hw):
    """Tensions [N] of elastic cables from lengths, rates and drum angles (module docstring)."""
    n = q.shape[0]
    T = np.empty(n)
    r = model.drum_radius
    for i in range(n):
        ell = hw.free_length0[i] - r[i] * (beta[i] - hw.beta0[i])
        elld = -r[i] * betad[i]
        t = hw.axial_stiffness[i] / ell * (q[i] - ell) + hw.axial_damping[i] * (qd[i] - elld)
        T[i] = t if t > 0.0 else 0.0
    return T


@njit(cache=True)
def derivative(y, command, model, drum_model, hw):
    """Time derivative of the hardware state ``y`` under held motor commands.

    Parameters
    ----------
    y : ndarray, shape (12 + 4n,)
        ``[X, Ẋ, β, β̇, β_m, β̇_m]`` (with rigid cables ``β, β̇`` follow ``X`` and their entries
        are kept equal to the cable-implied values by the caller).
    command : ndarray, shape (n,)
        Duty cycles (DC motors) or torques [N·m] (ideal motors).
    model : Model
    drum_model : Model
        :func:`drum_side` of ``model``: the drums' inertia and friction on the drum side of
        each gear (``model`` itself where no gear has play).
    hw : Hardware

    Returns
    -------
    dy : ndarray, shape (12 + 4n,)
    T : ndarray, shape (n,)
        Cable tensions [N].
    ok : bool
    """
    n = model.anchors.shape[0]
    X = y[0:6]
    Xd = y[6:12]
    q, S, bias = cable_state(X, Xd, model.anchors, model.attachments)
    dy = np.zeros(12 + 4 * n)
    dy[0:6] = Xd
    r = model.drum_radius
    play = hw.backlash
    if hw.cable_kind == CABLE_RIGID:
        # drums follow the cables; with backlash the motor side is its own body
        qd = matvec(S, Xd)
        tau = np.empty(n)
        for i in range(n):
            if play[i] > 0.0:
                bm, bmd = y[12 + 2 * n + i], y[12 + 3 * n + i]
                b, bd = -(q[i] - hw.free_length0[i]) / r[i] + hw.beta0[i], -qd[i] / r[i]
                tau[i] = _gear_torque(hw, i, bm - b, bmd - bd)
                tm = motor_torque(hw, i, command[i], bmd)
                dy[12 + 2 * n + i] = bmd
                dy[12 + 3 * n + i] = (tm - tau[i] - model.viscous[i] * bmd) / hw.motor_inertia[i]
            else:
                tau[i] = motor_torque(hw, i, command[i], -qd[i] / r[i])
        Xdd, T, ok = plant_acceleration_given(X, Xd, tau, drum_model, S, bias)
        dy[6:12] = Xdd
        return dy, T, ok
    beta = y[12 : 12 + n]
    betad = y[12 + n : 12 + 2 * n]
    T = cable_tensions(q, matvec(S, Xd), beta, betad, model, hw)
    w = -rmatvec(S, T) - coriolis(X, Xd, model.inertia) - gravity_vector(model.mass, model.gravity)
    Xdd, ok = solve_mass_matrix(X, model.mass, model.inertia, w)
    dy[6:12] = Xdd
    for i in range(n):
        dy[12 + i] = betad[i]
        if play[i] > 0.0:
            bm, bmd = y[12 + 2 * n + i], y[12 + 3 * n + i]
            tg = _gear_torque(hw, i, bm - beta[i], bmd - betad[i])
            tm = motor_torque(hw, i, command[i], bmd)
            jd = model.drum_inertia[i] - hw.motor_inertia[i]
            dy[12 + n + i] = (tg - r[i] * T[i]) / jd
            dy[12 + 2 * n + i] = bmd
            dy[12 + 3 * n + i] = (tm - tg - model.viscous[i] * bmd) / hw.motor_inertia[i]
        else:
            tm = motor_torque(hw, i, command[i], betad[i])
            dy[12 + n + i] = (tm - r[i] * T[i] - model.viscous[i] * betad[i]) / model.drum_inertia[
                i
            ]
    return dy, T, ok


@njit(cache=True, inline="always")
def _gear_torque(hw, i, gap, gapd):
    """Torque through a gear with play: a spring–damper beyond the dead zone, 0 inside it."""
    half = 0.5 * hw.backlash[i]
    if gap > half:
        return hw.gear_stiffness[i] * (gap - half) + hw.gear_damping[i] * gapd
    if gap < -half:
        return hw.gear_stiffness[i] * (gap + half) + hw.gear_damping[i] * gapd
    return 0.0


@njit(cache=True)
def drum_side(model, hw):
    """``model`` with only the drum side's inertia (``J − J_m``) and no friction (it acts on the
    motor side) for every gear with play; ``model`` itself when no gear has play."""
    n = model.anchors.shape[0]
    J = model.drum_inertia.copy()
    Cv = model.viscous.copy()
    for i in range(n):
        if hw.backlash[i] > 0.0:
            J[i] -= hw.motor_inertia[i]
            Cv[i] = 0.0
    return Model(model.anchors, model.attachments, model.mass, model.inertia, model.gravity,
                 model.drum_radius, J, Cv, model.t_min, model.t_max)  # fmt: skip
