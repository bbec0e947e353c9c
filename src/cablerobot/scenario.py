"""The :class:`Scenario`: a robot, a regulation task, payloads and a controller."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from .core import tension_distribution as td
from .core.avoidance import AvoidSettings
from .core.digital_loop import Digital
from .core.drive import Hardware
from .core.integrator import Loop
from .core.model import Model
from .core.scene import Obstacles, clearances
from .core.sensors import Sensors
from .core.step import PLANT_MOTOR, PLANT_TENSION
from .digital import DigitalSettings, HardwareSettings, SensorSettings
from .errors import ConfigError, ControllerError, PoseError, WrenchInfeasibleError
from .obstacles import AvoidanceSettings, Obstacle, no_avoidance, pack_obstacles
from .pose import check_pose
from .regulator import LQRSettings, PDSettings
from .robot import Robot
from .robot_checks import SINGULAR_RCOND, controllability, rcond
from .validation import as_float, replaced

#: largest memory the logs of one run may take [bytes]
MAX_LOG_BYTES = 4 * 2**30
#: plant models by name, as the core's codes
PLANTS = {"tension": PLANT_TENSION, "motor": PLANT_MOTOR}
#: tension-distribution methods by name, as the core's codes ("auto": exact for 6 cables,
#: the quadratic programme for more)
DISTRIBUTIONS = {
    "exact": td.METHOD_EXACT,
    "qp": td.METHOD_QP,
    "closed-form": td.METHOD_CLOSED_FORM,
}


@dataclass(frozen=True, eq=False)
class Scenario:
    """A point-to-point regulation run (paper Section 3).

    Parameters
    ----------
    robot : Robot
        The plant.
    start, goal : array_like, shape (6,)
        Initial pose (at rest) and set point ``X_f`` [m, rad].
    duration : float
        Simulated time [s]. A run makes ``round(duration / dt)`` steps, so a duration that is
        not a whole number of steps ends up to ``dt / 2`` off it (the result's ``t`` and its
        summary's ``duration`` give the time reached).
    regulator : LQRSettings or PDSettings
        The main set point's controller.
    dt : float
        RK4 integration step [s] (default 1 ms).
    control_period : float, optional
        Period of the controller's zero-order hold [s]; a multiple of ``dt``. Default ``dt``.
    payload : float
        Point mass the plant carries at the end-effector's centre [kg].
    model_payload : float, optional
        Payload the controller's model assumes [kg]; default ``payload`` (known load). Left
        unset it stays None and follows ``payload`` through :meth:`with_changes`; the value
        in use is :attr:`assumed_payload`.
    model_mass : float, optional
        End-effector mass the controller's model assumes [kg]; default the robot's. Left
        unset it stays None and follows the robot; the value in use is
        :attr:`assumed_mass`.
    plant : {"tension", "motor"}
        ``"tension"`` (default, the paper's Eq. (7)): the motors' inner loop realises the
        commanded tensions. ``"motor"``: the controller's torques drive the drums' inertia and
        friction (see :mod:`cablerobot.core.integrator`).
    stop_on_slack : bool
        End the run at the first negative plant tension instead of recording and going on.
    obstacles : tuple of Obstacle
        Spheres monitored during the run (clearances are always logged).
    avoidance : AvoidanceSettings, optional
        The avoidance controller; None runs the plain regulator past the obstacles.
    stop_on_collision : bool
        End the run at the first non-positive clearance.
    digital : DigitalSettings, optional
        Run the experiment-like two-rate loop (paper Section 5) instead of the continuous one:
        outer and inner periods, with ``sensors`` and ``hardware`` (defaults: modelled sensors
        and DC motors with rigid cables; see :mod:`cablerobot.digital`).
    sensors : SensorSettings, optional
    hardware : HardwareSettings, optional
    tension_distribution : {"auto", "exact", "qp", "closed-form"}
        How the controller shares the wrench of Eq. (6) among the cables
        (:mod:`cablerobot.core.tension_distribution`): ``"exact"`` is the paper's
        ``T = −S_J⁻ᵀ(…)`` (6 cables, no limits); ``"qp"`` the tensions nearest to the robot's
        reference tension within ``[t_min, t_max]``; ``"closed-form"`` the improved closed
        form. ``"auto"`` (default): exact for 6 cables, qp for more.
    name, title, description : str
        Identification; ``title`` cites the paper's section and tables.
    paper : dict
        Values the paper reports for this case, used only for comparison tables.
    """

    robot: Robot
    start: np.ndarray
    goal: np.ndarray
    duration: float
    regulator: LQRSettings | PDSettings
    dt: float = 1e-3
    control_period: float | None = None
    payload: float = 0.0
    model_payload: float | None = None
    model_mass: float | None = None
    plant: str = "tension"
    stop_on_slack: bool = False
    obstacles: tuple = ()
    avoidance: AvoidanceSettings | None = None
    stop_on_collision: bool = False
    tension_distribution: str = "auto"
    digital: DigitalSettings | None = None
    sensors: SensorSettings | None = None
    hardware: HardwareSettings | None = None
    name: str = "scenario"
    title: str = ""
    description: str = field(default="", repr=False)
    paper: dict = field(default_factory=dict, repr=False)

    def __post_init__(self):
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        if not isinstance(self.robot, Robot):
            raise ConfigError(
                f"robot: expected a Robot (cablerobot.load_robot makes one from a name or a "
                f"file), got {self.robot!r}"
            )
        if not isinstance(self.obstacles, tuple | list):
            raise ConfigError(
                f"obstacles: expected a tuple or list of Obstacle, got {self.obstacles!r}"
            )
        set_("start", check_pose(self.start, "start"))
        set_("goal", check_pose(self.goal, "goal"))
        set_("duration", as_float(self.duration, "duration", positive=True))
        set_("dt", as_float(self.dt, "dt", positive=True))
        if self.control_period is not None:
            # None stays None: the hold then follows dt when dt is changed later
            set_("control_period", as_float(self.control_period, "control_period", positive=True))
        ratio = self.hold / self.dt
        if ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-6:
            raise ConfigError(
                f"control_period: {self.control_period} s must be a whole multiple "
                f"of dt = {self.dt} s"
            )
        if self.control_period is not None and self.control_period > self.duration:
            raise ConfigError(
                f"control_period: {self.control_period} s is longer than the run "
                f"({self.duration} s)"
            )
        n_obs = len(self.obstacles)
        n = self.robot.n_cables
        steps = self.duration / self.dt  # a float: dt may be tiny enough to overflow an int
        log_bytes = 8.0 * (steps + 1) * (19 + 5 * n + n_obs * (5 + 2 * n))
        if not log_bytes <= MAX_LOG_BYTES:
            raise ConfigError(
                f"duration: {self.duration:g} s at dt = {self.dt:g} s needs "
                f"{steps:.3g} steps, {log_bytes / 2**30:.3g} GiB of logs "
                f"(at most {MAX_LOG_BYTES / 2**30:g} GiB): shorten the run or raise dt"
            )
        if self.duration < self.dt:
            raise ConfigError(
                f"duration: {self.duration} s is shorter than one step dt = {self.dt} s"
            )
        set_("payload", as_float(self.payload, "payload", nonnegative=True))
        # None stays None, as control_period's does: resolved here, a changed payload or robot
        # (with_changes, a sweep) kept the old value and turned a known load into a model error
        if self.model_payload is not None:
            set_("model_payload", as_float(self.model_payload, "model_payload", nonnegative=True))
        if self.model_mass is not None:
            set_("model_mass", as_float(self.model_mass, "model_mass", positive=True))
        if self.plant not in PLANTS:
            raise ConfigError(f"plant: must be one of {sorted(PLANTS)}, got {self.plant!r}")
        if not isinstance(self.regulator, LQRSettings | PDSettings):
            raise ConfigError(
                f"regulator: expected LQRSettings or PDSettings, got {self.regulator!r}"
            )
        n = self.robot.n_cables
        if self.tension_distribution not in (*DISTRIBUTIONS, "auto"):
            raise ConfigError(
                f"tension_distribution: must be one of {['auto', *DISTRIBUTIONS]}, "
                f"got {self.tension_distribution!r}"
            )
        for key, cls in (("digital", DigitalSettings), ("sensors", SensorSettings),
                         ("hardware", HardwareSettings)):  # fmt: skip
            value = getattr(self, key)
            if value is not None and not isinstance(value, cls):
                raise ConfigError(f"{key}: expected {cls.__name__}, got {value!r}")
        if self.digital is not None:
            set_("sensors", self.sensors or SensorSettings())
            set_("hardware", self.hardware or HardwareSettings())
            self.digital.pack(self.robot, self.payload, self.dt)  # the periods fit dt
            self.sensors.pack(self.dt)
        for label in ("start", "goal"):
            why = controllability(self.robot, getattr(self, label))
            if why is not None:
                raise ControllerError(f"{label}: {why}")
        if self.tension_distribution == "exact" and n != 6:
            raise ConfigError(
                f"tension_distribution: 'exact' inverts S_J and needs 6 cables; robot "
                f"{self.robot.name!r} has {n} (use 'qp' or 'closed-form')"
            )
        for label in ("start", "goal"):
            check_static_pose(self.robot, getattr(self, label), self.payload, label)
        set_("obstacles", tuple(self.obstacles))
        for j, ob in enumerate(self.obstacles):
            if not isinstance(ob, Obstacle):
                raise ConfigError(f"obstacles[{j}]: expected an Obstacle, got {ob!r}")
        if self.avoidance is not None and not isinstance(self.avoidance, AvoidanceSettings):
            raise ConfigError(f"avoidance: expected AvoidanceSettings, got {self.avoidance!r}")
        if self.avoidance is not None and self.avoidance.ceiling_gap is not None:
            self._check_below_ceiling()
        if self.obstacles:
            ee, cab = clearances(
                self.start, 0.0, self.robot.anchors, self.robot.attachments,
                self.packed_obstacles(), self.robot.ee_radius,
            )  # fmt: skip
            for j in range(len(self.obstacles)):
                if ee[j] <= 0:
                    raise PoseError(
                        f"obstacle {j + 1}: overlaps the end-effector sphere at the start pose "
                        f"(clearance {ee[j]:.4g} m)"
                    )
                if cab[j].min() <= 0:
                    i = int(cab[j].argmin())
                    raise PoseError(
                        f"obstacle {j + 1}: overlaps cable {i + 1} at the start pose "
                        f"(clearance {cab[j, i]:.4g} m)"
                    )

    @property
    def n_steps(self) -> int:
        """Number of integration steps."""
        return round(self.duration / self.dt)

    def _check_below_ceiling(self):
        """Raise where the start or the goal lies above the barrier filter's ceiling.

        The ceiling (``avoidance.ceiling_gap`` below the lowest anchor, along gravity) is for
        suspended robots, whose anchors all lie above the workspace. On a robot with anchors
        below it too (fully constrained: IPAnema 1) the lowest anchor lies under the
        workspace, and the ceiling's row would push the end-effector down near every obstacle.
        """
        ceiling, down = self.avoidance.ceiling_plane(self.robot.anchors, self.robot.gravity)
        for label in ("start", "goal"):
            h = float(np.dot(down, getattr(self, label)[:3])) - ceiling
            if h < 0.0:
                raise ConfigError(
                    f"ceiling_gap: the {label} lies {-h:.4g} m above the ceiling, "
                    f"{self.avoidance.ceiling_gap:g} m below the lowest anchor along gravity; "
                    "a ceiling is for suspended robots, with every anchor above the workspace"
                )

    @property
    def assumed_payload(self) -> float:
        """Payload the controller's model assumes [kg]: ``model_payload``, or ``payload`` if
        unset (a known load)."""
        return self.payload if self.model_payload is None else self.model_payload

    @property
    def assumed_mass(self) -> float:
        """End-effector mass the controller's model assumes [kg]: ``model_mass``, or the
        robot's if unset."""
        return self.robot.mass if self.model_mass is None else self.model_mass

    @property
    def hold(self) -> float:
        """Controller period actually used [s]: ``control_period``, or ``dt`` if unset."""
        return self.dt if self.control_period is None else self.control_period

    @property
    def ctrl_every(self) -> int:
        """Controller period in integration steps."""
        return round(self.hold / self.dt)

    def __repr__(self):
        extra = []
        if self.obstacles:
            extra.append(f"obstacles={len(self.obstacles)}")
        if self.digital is not None:
            extra.append("digital")
        start, goal = np.round(self.start, 4).tolist(), np.round(self.goal, 4).tolist()
        return (f"Scenario(name={self.name!r}, robot={self.robot.name!r}, start={start}, "
                f"goal={goal}, "
                f"duration={self.duration:g} s, payload={self.payload:g} kg"
                + "".join(f", {e}" for e in extra) + ")")  # fmt: skip

    def loop(self) -> Loop:
        """The core's :class:`~cablerobot.core.integrator.Loop` of this scenario."""
        return Loop(
            n_steps=int(self.n_steps),
            dt=float(self.dt),
            ctrl_every=int(self.ctrl_every),
            plant_kind=PLANTS[self.plant],
            stop_on_slack=bool(self.stop_on_slack),
            stop_on_collision=bool(self.stop_on_collision),
        )

    def distribution_method(self) -> int:
        """The tension-distribution method actually used (``"auto"`` resolved)."""
        if self.tension_distribution != "auto":
            return self.tension_distribution
        return "exact" if self.robot.n_cables == 6 else "qp"

    def distribution(self) -> td.Distribution:
        """The core's :class:`~cablerobot.core.tension_distribution.Distribution`."""
        return td.Distribution(
            DISTRIBUTIONS[self.distribution_method()],
            np.ascontiguousarray(self.robot.reference_tension()),
        )

    def packed_obstacles(self) -> Obstacles:
        """The core's :class:`~cablerobot.core.scene.Obstacles`."""
        return pack_obstacles(self.obstacles)

    def packed_avoidance(self, enabled: bool = True) -> AvoidSettings:
        """The core's :class:`~cablerobot.core.avoidance.AvoidSettings` (all terms off without
        settings or when not ``enabled``)."""
        if self.avoidance is None:
            return no_avoidance(self.robot.ee_radius)
        return self.avoidance.pack(self.robot.ee_radius, enabled, self.robot.anchors,
                                   self.robot.gravity)  # fmt: skip

    def core_inputs(self, avoidance: bool = True) -> CoreInputs:
        """The compiled closed loop's inputs from this scenario, by name (:class:`CoreInputs`);
        ``avoidance`` as in :meth:`packed_avoidance`."""
        return CoreInputs(
            plant=self.robot.model(self.payload),
            model_hat=self.robot.model(self.assumed_payload, mass=self.assumed_mass),
            dist=self.distribution(),
            K=self.regulator.gain(),
            obstacles=self.packed_obstacles(),
            avoid=self.packed_avoidance(avoidance),
            loop=self.loop(),
        )

    def digital_inputs(self) -> DigitalInputs:
        """The digital loop's own inputs (:class:`DigitalInputs`), on top of
        :meth:`core_inputs`; a scenario with no ``digital`` block has none
        (:class:`ConfigError`)."""
        if self.digital is None:
            raise ConfigError(f"{self.name}: no digital block: the continuous loop runs it")
        hardware, y0 = self.hardware.pack(
            self.robot, self.start, self.robot.static_tensions(self.start, self.payload)
        )
        return DigitalInputs(
            y0=y0,
            digital=self.digital.pack(self.robot, self.payload, self.dt),
            sensors=self.sensors.pack(self.dt),
            hardware=hardware,
        )

    def with_changes(self, **changes) -> Scenario:
        """A copy with some fields replaced (checked again); an unknown field is a
        :class:`~cablerobot.errors.ConfigError` naming it and the nearest known one."""
        return replaced(self, changes)


class CoreInputs(NamedTuple):
    """The inputs that the compiled loops (:func:`cablerobot.core.integrator.run_closed_loop`,
    the batch and the digital loop) share, from a :class:`Scenario`: all of the continuous
    loop's but the start and goal; the digital loop adds its own three."""

    plant: Model  #: the true robot with the plant's payload
    model_hat: Model  #: the controller's model (its payload and end-effector mass)
    dist: td.Distribution  #: how the controller shares the wrench among the cables
    K: np.ndarray  #: (6, 12) regulator gain
    obstacles: Obstacles  #: the packed obstacles
    avoid: AvoidSettings  #: the packed avoidance settings
    loop: Loop  #: steps, control period and stop rules


class DigitalInputs(NamedTuple):
    """What the digital loop (:func:`cablerobot.core.digital_loop.run_digital_loop`) takes
    besides the :class:`CoreInputs` and the goal, from a :class:`Scenario` with a ``digital``
    block."""

    y0: np.ndarray  #: (12 + 4n,) start state [X, Ẋ, β, β̇, β_m, β̇_m], at rest
    digital: Digital  #: the two rates, the filters and the delays
    sensors: Sensors  #: the sensors' resolution, noise and delay
    hardware: Hardware  #: motors, cables and gears (free lengths from the static tensions)


def check_scenario(value, name="scenario"):
    """``value`` itself if it is a :class:`Scenario`; else a
    :class:`~cablerobot.errors.ConfigError` naming ``name`` (a scenario's name or file is not
    one: :func:`cablerobot.load_scenario` reads it)."""
    if not isinstance(value, Scenario):
        raise ConfigError(
            f"{name}: expected a Scenario (cablerobot.load_scenario makes one from a name or "
            f"a file), got {value!r}"
        )
    return value


def check_static_pose(robot, X, payload, label):
    """Raise :class:`PoseError` unless ``X`` is non-singular and held by positive tensions.

    A pose that the payload makes infeasible (no tensions within the limits hold it at rest,
    or, with six cables, a cable would have to push) raises the subclass
    :class:`~cablerobot.errors.WrenchInfeasibleError`, whose message says "statically
    infeasible": a lighter payload may be held there. A singular pose raises a plain
    :class:`PoseError`.

    Parameters
    ----------
    robot : Robot
    X : ndarray, shape (6,)
    payload : float
        Carried payload [kg].
    label : str
        Name used in the message (``"goal"``).
    """
    S = robot.jacobian(X)
    if rcond(S) < SINGULAR_RCOND:
        raise PoseError(f"{label}: the Jacobian is singular at {X.tolist()}")
    try:
        T = robot.static_tensions(X, payload)
    except WrenchInfeasibleError as exc:
        raise WrenchInfeasibleError(f"{label}: statically infeasible: {exc}") from exc
    except PoseError as exc:
        raise PoseError(f"{label}: {exc}") from exc
    # how far each tension lies outside its limits (≤ 0 within them): the message names the
    # cable furthest out, the one a lighter payload would bring back last
    beyond = np.maximum(robot.t_min - T, T - robot.t_max)
    if np.any(beyond > 0) and robot.n_cables == 6 and np.all(T > 0):
        i = int(np.argmax(beyond))
        raise WrenchInfeasibleError(
            f"{label}: statically infeasible: static tension of cable {i + 1} is {T[i]:.4g} N "
            f"at {X.tolist()} with payload {payload} kg, outside its limits "
            f"[{robot.t_min[i]:g}, {robot.t_max[i]:g}] N"
        )
    if robot.n_cables == 6 and np.any(T <= 0):
        i = int(np.argmin(T))
        raise WrenchInfeasibleError(
            f"{label}: statically infeasible: static tension of cable {i + 1} is {T[i]:.3g} N "
            f"at {X.tolist()} with payload {payload} kg; the pose is outside the static "
            "workspace (cables cannot push)"
        )
