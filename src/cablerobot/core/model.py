"""The robot as the compiled core sees it: one named structure, built by the typed layer.

:class:`Model` plays the part of MuJoCo's ``mjModel``: every array of the robot that a compiled
function needs is a named field with its shape, frame and unit. numba compiles a
``typing.NamedTuple`` as a plain struct, so reading ``model.drum_radius`` costs what
``model[5]`` did. :meth:`cablerobot.robot.Robot.model` is the one place that builds it.
"""

from typing import NamedTuple

import numpy as np


class Model(NamedTuple):
    """A cable robot's geometry, masses, drums and motors (SI units, the robot's own frame).

    A plant and a controller's model are both ``Model`` values; they share the geometry and
    may differ in mass (payload) and drum parameters.
    """

    anchors: np.ndarray  #: (n, 3) fixed cable exits a_i, world frame [m]
    attachments: np.ndarray  #: (n, 3) platform points b_i, body frame [m]
    mass: float  #: end-effector plus payload, a point mass at the centre [kg]
    inertia: np.ndarray  #: (3, 3) about the centre, body frame [kg·m²]
    gravity: np.ndarray  #: (3,) gravitational acceleration, world frame [m/s²]
    drum_radius: np.ndarray  #: (n,) r_i [m]
    drum_inertia: np.ndarray  #: (n,) J_i, drum and rotor about the drum axis [kg·m²]
    viscous: np.ndarray  #: (n,) C_v,i, viscous friction of drum and motor [N·m·s/rad]
    t_min: np.ndarray  #: (n,) lowest tension the tension distribution may command [N]
    t_max: np.ndarray  #: (n,) highest tension the tension distribution may command [N]
