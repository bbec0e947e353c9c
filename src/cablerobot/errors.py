"""Exceptions raised by cablerobot; each message names the field or the cause."""


class CableRobotError(Exception):
    """Base class of every error raised on purpose by cablerobot."""


class ConfigError(CableRobotError, ValueError):
    """A robot or scenario description is malformed: missing, unknown or bad field."""


class PoseError(CableRobotError, ValueError):
    """A pose is singular (Jacobian or Euler rates) or not reachable with positive tensions."""


class WrenchInfeasibleError(PoseError):
    """No tensions within a robot's limits produce the wrench a pose or motion needs."""


class ControllerError(CableRobotError, ValueError):
    """A controller cannot be built for this robot (e.g. a non-square cable set)."""


class SimulationError(CableRobotError, ValueError):
    """A run cannot start: its very first sample fails (the status says why)."""


class SlackCableWarning(UserWarning):
    """A simulation commanded or produced a negative cable tension (a slack cable)."""


class KinematicsWarning(UserWarning):
    """Forward kinematics found a pose far from its guess: possibly another assembly mode."""
