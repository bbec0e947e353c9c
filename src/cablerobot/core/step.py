"""One step of the closed loop's plant, allocation-free: the plant's response and RK4.

The hot loop of :mod:`cablerobot.core.integrator` evaluates the plant four times per step
(the sample and three further RK4 stages). Every array these evaluations need is allocated
once per run (:class:`RK4Work`, a :class:`~cablerobot.core.kinematics.CableState`, the
dynamics' and the motor plant's scratch) and overwritten in place, so that a step allocates
nothing. The arithmetic is that of the allocating functions
(:func:`cablerobot.core.dynamics.forward_dynamics`,
:func:`cablerobot.core.plant.plant_acceleration` and the RK4 they served), operation for
operation: both give the same bits.

Two plants (``plant_kind``): ``PLANT_TENSION`` (Eq. (7): the motors deliver the commanded
tensions) and ``PLANT_MOTOR`` (the commanded torques drive drums on inextensible cables).

The buffers are passed as the few arrays and small structures each function needs, never as
one structure of all of them: numba counts references of every array a function receives,
and a structure of sixty arrays passed at every stage cost more than the stage's arithmetic.
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from .dynamics import forward_dynamics_into
from .kinematics import cable_state_into
from .plant import plant_acceleration_into

PLANT_TENSION = 0
PLANT_MOTOR = 1


class RK4Work(NamedTuple):
    """The stages of one RK4 step (:func:`rk4_work`)."""

    X_stage: np.ndarray  #: (6,) pose at a stage
    V2: np.ndarray  #: (6,) pose rate at stage 2
    V3: np.ndarray  #: (6,) … stage 3
    V4: np.ndarray  #: (6,) … stage 4
    a2: np.ndarray  #: (6,) acceleration at stage 2
    a3: np.ndarray  #: (6,) … stage 3
    a4: np.ndarray  #: (6,) … stage 4
    T_stage: np.ndarray  #: (n,) plant tensions at a stage [N] (not logged)


@njit(cache=True)
def rk4_work(n):
    """An uninitialised :class:`RK4Work` for ``n`` cables."""
    return RK4Work(np.empty(6), np.empty(6), np.empty(6), np.empty(6), np.empty(6), np.empty(6),
                   np.empty(6), np.empty(n))  # fmt: skip


@njit(cache=True, inline="always")
def plant_response_into(Xd, command, model, plant_kind, cs, Xdd, T, dw, pw):
    """Acceleration ``Xdd`` and cable tensions ``T`` of the chosen plant under a held command.

    Parameters
    ----------
    Xd : ndarray, shape (6,)
        Pose rate (the pose entered through ``cs``).
    command : ndarray, shape (n,)
        Tensions [N] (``PLANT_TENSION``) or motor torques [N·m] (``PLANT_MOTOR``).
    model : Model
        The true model.
    plant_kind : int
    cs : CableState
        :func:`cablerobot.core.kinematics.cable_state_into` at the state.
    Xdd : ndarray, shape (6,)
    T : ndarray, shape (n,)
        Written.
    dw : DynamicsWork
    pw : PlantWork
        Scratch (:mod:`cablerobot.core.dynamics`, :mod:`cablerobot.core.plant`).

    Returns
    -------
    ok : bool
        False where the plant's inertia is singular.
    """
    if plant_kind == PLANT_TENSION:
        for i in range(T.shape[0]):
            T[i] = command[i]
        return forward_dynamics_into(Xd, command, model, cs.S, cs.P, cs.Pd, Xdd, dw)
    return plant_acceleration_into(Xd, command, model, cs.S, cs.P, cs.Pd, cs.bias, Xdd, T, pw, dw)


@njit(cache=True, inline="always")
def rk4_step_into(X, Xd, a1, cmd, dt, model, kind, rk, cs, dw, pw):
    """One classical RK4 step of ``(X, Ẋ)`` in place, under a held command.

    ``a1`` is the acceleration at ``(X, Ẋ)`` (the sample's, already computed); ``rk`` an
    :class:`RK4Work`, ``cs`` a :class:`~cablerobot.core.kinematics.CableState` for the stages,
    ``dw`` and ``pw`` the plants' scratch. The stage formulas are those of the allocating RK4
    this replaced, term for term. Returns ``ok`` (False where a stage's plant is singular;
    ``X``, ``Ẋ`` are then undefined).
    """
    Xs, Ts = rk.X_stage, rk.T_stage
    V2, V3, V4, a2, a3, a4 = rk.V2, rk.V3, rk.V4, rk.a2, rk.a3, rk.a4
    ok = True
    # stage s evaluates the plant at (X + h V, Ẋ + h a) of the previous stage's rate and
    # acceleration, writing its own; one loop, not a helper per stage: numba's reference
    # counting of the buffers passed to a nested helper cost more than the stages' arithmetic
    for s in range(3):
        if s == 0:
            h, V, a, Vs, a_out = 0.5 * dt, Xd, a1, V2, a2
        elif s == 1:
            h, V, a, Vs, a_out = 0.5 * dt, V2, a2, V3, a3
        else:
            h, V, a, Vs, a_out = dt, V3, a3, V4, a4
        for k in range(6):
            Xs[k] = X[k] + h * V[k]
            Vs[k] = Xd[k] + h * a[k]
        cable_state_into(Xs, Vs, model.anchors, model.attachments, cs, kind != PLANT_TENSION)
        ok = plant_response_into(Vs, cmd, model, kind, cs, a_out, Ts, dw, pw) and ok
    w = dt / 6.0
    for k in range(6):
        X[k] = X[k] + w * (Xd[k] + 2.0 * V2[k] + 2.0 * V3[k] + V4[k])
        Xd[k] = Xd[k] + w * (a1[k] + 2.0 * a2[k] + 2.0 * a3[k] + a4[k])
    return ok
