"""cablerobot: cable-suspended parallel robots.

Model (kinematics, Eq. (1) dynamics, Eq. (2) drums and motors), optimal feedback-linearization
regulation (Eq. (3)–(7)), obstacle avoidance and DLCC, after Korayem et al., "Optimal
regulation of a cable robot in presence of obstacle using optimal adaptive feedback
linearization approach" (ICaSbot).

Examples
--------
>>> import cablerobot as cr
>>> robot = cr.load_robot("icasbot")
>>> robot.n_cables
6
"""

from .dlcc import dlcc, optimize_gains
from .errors import (
    CableRobotError,
    ConfigError,
    ControllerError,
    KinematicsWarning,
    PoseError,
    SimulationError,
    SlackCableWarning,
    WrenchInfeasibleError,
)
from .regulator import LQRSettings, PDSettings, lqr_gain
from .robot import Robot
from .robot_file import load_robot
from .scenario import Scenario
from .scenario_file import load_scenario
from .simulation import Result, simulate

__version__ = "0.1.0"

__all__ = [
    "CableRobotError",
    "ConfigError",
    "ControllerError",
    "KinematicsWarning",
    "LQRSettings",
    "PDSettings",
    "PoseError",
    "Result",
    "Robot",
    "Scenario",
    "SimulationError",
    "SlackCableWarning",
    "WrenchInfeasibleError",
    "dlcc",
    "load_robot",
    "load_scenario",
    "lqr_gain",
    "optimize_gains",
    "simulate",
]
