"""Obstacles (spheres, static or moving) and the avoidance controller's settings."""

from dataclasses import dataclass, field

import numpy as np

from .core.avoidance import LAW_CBF, LAW_GUARDED, LAW_PAPER, AvoidSettings
from .core.scene import Obstacles
from .errors import ConfigError
from .regulator import LQRSettings
from .validation import as_array, as_float


@dataclass(frozen=True, eq=False)
class Obstacle:
    """A sphere whose centre follows timed waypoints, then moves on at ``velocity``.

    Use the constructors :meth:`static`, :meth:`moving` (constant velocity, Eq. (22)) and
    :meth:`path` (piecewise-linear through timed waypoints).

    Parameters
    ----------
    radius : float
        Radius ``r_o`` of the sphere enclosing the obstacle [m], > 0.
    times : array_like, shape (k,)
        Waypoint times [s], strictly increasing; before the first the obstacle rests there.
    points : array_like, shape (k, 3)
        Waypoint centres, world frame [m].
    velocity : array_like, shape (3,)
        Velocity after the last waypoint [m/s].
    name : str
    """

    radius: float
    times: np.ndarray
    points: np.ndarray
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    name: str = ""

    def __post_init__(self):
        label = f"obstacle {self.name}".strip()
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        set_("radius", as_float(self.radius, f"{label} radius", positive=True))
        times = as_array(self.times, f"{label} waypoint times", (-1,))
        if times.size == 0:
            raise ConfigError(f"{label}: needs at least one waypoint")
        if np.any(np.diff(times) <= 0):
            raise ConfigError(f"{label}: waypoints out of time order: times {times.tolist()}")
        set_("times", times)
        set_("points", as_array(self.points, f"{label} waypoint centres", (times.size, 3)))
        set_("velocity", as_array(self.velocity, f"{label} velocity", (3,)))

    @classmethod
    def static(cls, center, radius, name=""):
        """A fixed sphere at ``center`` [m]."""
        return cls(radius, [0.0], [center], np.zeros(3), name)

    @classmethod
    def moving(cls, center, velocity, radius, t0=0.0, name=""):
        """A sphere at ``center`` at time ``t0``, then at constant ``velocity`` (Eq. (22))."""
        return cls(radius, [t0], [center], velocity, name)

    @classmethod
    def path(cls, times, points, radius, name=""):
        """A sphere moving piecewise-linearly through ``points`` at ``times``, then resting."""
        return cls(radius, times, points, np.zeros(3), name)

    def center(self, t):
        """Centre at time ``t`` [m], shape (3,)."""
        t = float(t)
        if t <= self.times[0]:
            return self.points[0].copy()
        if t >= self.times[-1]:
            return self.points[-1] + (t - self.times[-1]) * self.velocity
        return np.array([np.interp(t, self.times, self.points[:, i]) for i in range(3)])


def pack_obstacles(obstacles):
    """The core's :class:`~cablerobot.core.scene.Obstacles` of a sequence of :class:`Obstacle`."""
    m = len(obstacles)
    counts = [len(o.times) for o in obstacles]
    wp_start = np.zeros(m + 1, dtype=np.int64)
    wp_start[1:] = np.cumsum(counts)
    return Obstacles(
        np.array([o.radius for o in obstacles], dtype=float).reshape(m),
        wp_start,
        np.concatenate([o.times for o in obstacles]) if m else np.zeros(0),
        np.vstack([o.points for o in obstacles]) if m else np.zeros((0, 3)),
        np.vstack([o.velocity for o in obstacles]) if m else np.zeros((0, 3)),
    )


#: the guarded law's standoff margin, by default [m]
GUARDED_MARGIN = 0.03
#: the same under the barrier filter, by default [m] (chosen on hard-campaign seeds 4 and 5)
CBF_NOMINAL_MARGIN = 0.015

#: the guarded law's command low-pass time constant, by default [s] (chosen on the standard
#: campaign's default seed, cases 0, 10, 20, …: 1 and 4 ms were the others tried)
COMMAND_SMOOTHING = 0.002

#: the distances α(d) may be measured over (``AvoidanceSettings.alpha_distance``)
ALPHA_DISTANCES = ("centre", "sphere")

#: avoidance laws by name, as the core's codes
LAWS = {"paper": LAW_PAPER, "guarded": LAW_GUARDED, "cbf": LAW_CBF}


@dataclass(frozen=True, eq=False)
class AvoidanceSettings:
    """Settings of the adaptive obstacle-avoidance controller (Eq. (8)–(17)).

    Parameters
    ----------
    safety_radius : float
        ``RR``: an avoidance term acts while the obstacle centre is closer than this to the
        end-effector centre (or to the cable) [m].
    alpha : float
        ``c_α`` in ``α(d) = c_α·d`` (Eq. (9); the paper's tables print "r(t) = 50 × d").
    weights : LQRSettings
        ``Q_o``, ``R_o`` of the temporary set point (Eq. (10)).
    alpha_cable : float, optional
        ``c_α`` of the cables' ``α_c(d)`` (Eq. (14)); default ``alpha`` (unset it stays None
        and follows ``alpha``: :attr:`effective_alpha_cable`).
    alpha_distance : {"centre", "sphere"}
        The ``d`` of the end-effector's ``α(d)``: ``"centre"`` (default), the obstacle's
        distance from the end-effector's centre (Eq. (9)); ``"sphere"``, from its enclosing
        sphere, ``max(d − r_ee, 0)``, so that the set point's offset scales with the free
        space round the end-effector rather than with its size: on a platform with a 1 m
        sphere the centre distance never falls below 1 m near an obstacle, and with Table
        III's ``c_α = 1`` the set point lies further off than a short move's length.
    end_effector, cables : bool
        Which avoidance terms are on.
    t_min : float
        Smallest cable parameter ``t`` at which the lever rule (Eq. (15)) is applied; near the
        anchor the ``1/t`` lever would demand an unbounded end-effector shift.
    d_floor : float
        Floor on the distance in Eq. (17)'s ``√(d_ie / 4 d_oe)`` [m], which keeps ``k_o`` bounded.
    law : {"guarded", "paper", "cbf"}
        ``"paper"``: Eq. (8)–(17) as the notes read them. ``"guarded"``: the same signals, with a
        goal-side tangent, acting only while the obstacle is ahead or closing, temporary set
        points kept ``margin`` outside the obstacle, and no cable term where the end-effector is
        the nearer part (see :mod:`cablerobot.core.avoidance_guarded`). ``"cbf"``: the guarded
        law's signals without its guard (the main signal, the set points and the dodge)
        filtered by a control-barrier-function QP that keeps every end-effector and cable
        clearance and the tension floor (:mod:`cablerobot.core.avoidance_cbf`).
    margin : float, optional
        Clearance at which the guarded law holds its temporary set points, and its standoff
        from every obstacle for the end-effector sphere and the cables [m]. Default
        ``GUARDED_MARGIN`` (3 cm); under ``law = "cbf"`` ``CBF_NOMINAL_MARGIN`` (1.5 cm), since
        the barriers keep the clearance and a wide standoff only holds the robot off its goal.
        Unset it stays None and follows ``law`` (:attr:`effective_margin`).
    brake_limit : float
        Largest braking (and standoff-wall) acceleration the guarded law commands [m/s²]; the
        wall inside the standoff has stiffness ``brake_limit / margin``.
    tension_floor : float
        Near an obstacle the guarded law never commands a tension below this [N]: a command
        that would is replaced by the nearest one that does not and still keeps every approach
        bound (:func:`cablerobot.core.give_way.tension_feasible_command`).
    alpha_cap : float, optional
        Paper's law only: the largest offset ``α(d)`` of a temporary set point [m] (None: as
        printed, uncapped; the guarded law always caps it at ``RR``).
    barrier_rate : float
        Barrier filter only: ``k`` of the barrier condition ``ḧ + 2kḣ + k²h ≥ 0`` [1/s]; a
        clearance may close no faster than a critically damped decay of this rate.
    barrier_margin : float
        Barrier filter only: ``δ``, the clearance every barrier keeps, beyond the obstacle's
        radius (and the end-effector sphere's) [m].
    barrier_accel_error : float
        Barrier filter only: the pose-acceleration error of the controller's model it is
        robust to [m/s²] (an unknown load ``Δm`` on a platform of mass ``m`` gives about
        ``g Δm / (m + Δm)``).
    command_smoothing : float
        Guarded law only: time constant of the first-order low-pass its commanded tensions
        and torques pass while it acts [s] (0: none). Its wall and its give-way to the tension
        floor change the command within a few samples; 2 ms (about 80 Hz, within a DC motor's
        current-loop bandwidth) removes that sample-rate content. The continuous loop only:
        the digital loop's outer period is far longer.
    observer_time : float
        Barrier filter only: time constant of its estimate of the model's acceleration error
        [s] (0: no estimate). Near an obstacle the filter subtracts the estimate from its
        command and writes its barriers for the acceleration the plant will have
        (:mod:`cablerobot.core.accel_observer`). The continuous loop only.
    observer_band : float
        Barrier filter only: the estimate's share fades in from 0 at the safety sphere to 1
        this far inside it [m].
    speed_limit : float, optional
        Barrier filter only: the end-effector's largest translational speed [m/s], kept by a
        first-order barrier ``v̄ − ‖ẋ‖ ≥ 0`` near obstacles (None: no limit). The filter's
        escape of last resort on a suspended robot is to let it fall; this bounds how fast.
    ceiling_gap : float, optional
        Barrier filter only: near obstacles, keep the end-effector's reference point at least
        this far below the lowest anchor, measured along gravity [m], by a second-order
        barrier like the clearances' (None: no ceiling). For suspended robots (every anchor
        above the workspace): a clearance's barrier pushes the end-effector away from an
        obstacle that rises under it or along a cable, and up ends at the anchors' plane, where
        the cables lie flat. A :class:`~cablerobot.scenario.Scenario` whose start or goal lies
        above the ceiling is refused (``ConfigError``).
    refuge_horizon : float
        Barrier filter only: ``H``, how far ahead it predicts each obstacle's sweep (its present
        velocity held) to choose where its nominal command steers [s] (0: always the goal).
        Where a moving obstacle would sweep within ``refuge_margin`` of the robot at its goal
        (end-effector sphere or a cable), the nominal command steers to a *refuge* instead: the
        nearest pose of a lattice around the goal and the start that the robot holds with every
        tension at least twice the floor and that the sweep leaves clear
        (:mod:`cablerobot.core.refuge`). The continuous loop only.
    refuge_margin : float
        Barrier filter only: the sweep clearance the goal must keep to be steered to, and a
        refuge to be chosen [m].
    refuge_step : float
        Barrier filter only: spacing of the refuge lattice [m] (three points across in x and y,
        five in z, around each of the goal and the start).
    escape : bool
        Barrier filter with refuges only (``refuge_horizon > 0``): where the robot rests short
        of its goal with the way there blocked (a cable pinned on an obstacle, say), steer to
        a via pose whose ways from here and on to the goal the regulator's predicted motion
        keeps clear (:mod:`cablerobot.core.escape`).
    slide_hand : bool
        Barrier filter only (``law = "cbf"``): the end-effector's slide round an obstacle
        keeps the side it took (its tangent negated where it would turn by more than a right
        angle in one control step) while its temporary set point acts
        (:func:`cablerobot.core.avoidance_guarded.keep_hand`). Off by default; for a large
        platform (README, "Any cable robot"), where a goal straight behind an obstacle held
        the platform in a limit cycle on the tangent's knife-edge. Under the guarded law,
        whose guard does not keep the cables clear on the detour, it made a CoGiRo case strike
        a cable, so it is refused there.
    """

    safety_radius: float
    alpha: float
    weights: LQRSettings
    alpha_cable: float | None = None
    alpha_distance: str = "centre"
    end_effector: bool = True
    cables: bool = True
    t_min: float = 0.05
    d_floor: float = 0.01
    law: str = "guarded"
    margin: float | None = None
    brake_limit: float = 10.0
    tension_floor: float = 1.0
    alpha_cap: float | None = None
    barrier_rate: float = 8.0
    barrier_margin: float = 0.005
    barrier_accel_error: float = 1.0
    command_smoothing: float = COMMAND_SMOOTHING
    observer_time: float = 0.1
    observer_band: float = 0.05
    speed_limit: float | None = None
    ceiling_gap: float | None = None
    refuge_horizon: float = 0.0
    refuge_margin: float = 0.03
    refuge_step: float = 0.15
    escape: bool = True
    slide_hand: bool = False

    def __post_init__(self):
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        set_("safety_radius", as_float(self.safety_radius, "safety_radius", positive=True))
        set_("alpha", as_float(self.alpha, "alpha", nonnegative=True))
        # alpha_cable and margin left unset stay None and are resolved where they are used:
        # resolved here, dataclasses.replace(settings, alpha=…) or (…, law="cbf") kept the
        # old alpha's and the old law's values
        if self.alpha_cable is not None:
            set_("alpha_cable", as_float(self.alpha_cable, "alpha_cable", nonnegative=True))
        t_min = as_float(self.t_min, "t_min", positive=True)
        if t_min > 1:
            raise ConfigError(f"t_min: must lie in (0, 1], got {t_min}")
        set_("t_min", t_min)
        set_("d_floor", as_float(self.d_floor, "d_floor", positive=True))
        if self.margin is not None:
            set_("margin", as_float(self.margin, "margin", nonnegative=True))
        set_("brake_limit", as_float(self.brake_limit, "brake_limit", positive=True))
        set_("tension_floor", as_float(self.tension_floor, "tension_floor"))
        set_("barrier_rate", as_float(self.barrier_rate, "barrier_rate", positive=True))
        set_("barrier_margin", as_float(self.barrier_margin, "barrier_margin", nonnegative=True))
        d_max = as_float(self.barrier_accel_error, "barrier_accel_error", nonnegative=True)
        set_("barrier_accel_error", d_max)
        smoothing = as_float(self.command_smoothing, "command_smoothing", nonnegative=True)
        set_("command_smoothing", smoothing)
        set_("observer_time", as_float(self.observer_time, "observer_time", nonnegative=True))
        set_("observer_band", as_float(self.observer_band, "observer_band", positive=True))
        if self.alpha_cap is not None:
            set_("alpha_cap", as_float(self.alpha_cap, "alpha_cap", positive=True))
        if self.speed_limit is not None:
            set_("speed_limit", as_float(self.speed_limit, "speed_limit", positive=True))
        if self.ceiling_gap is not None:
            set_("ceiling_gap", as_float(self.ceiling_gap, "ceiling_gap", nonnegative=True))
        set_("refuge_horizon", as_float(self.refuge_horizon, "refuge_horizon", nonnegative=True))
        set_("refuge_margin", as_float(self.refuge_margin, "refuge_margin", nonnegative=True))
        set_("refuge_step", as_float(self.refuge_step, "refuge_step", positive=True))
        for key in ("end_effector", "cables", "escape", "slide_hand"):
            flag = getattr(self, key)
            if not isinstance(flag, bool | np.bool_):
                # a string such as "no" is true: it would switch on what it meant to switch off
                raise ConfigError(f"{key}: must be true or false, got {flag!r}")
            set_(key, bool(flag))
        if self.law not in LAWS:
            raise ConfigError(f"law: must be one of {sorted(LAWS)}, got {self.law!r}")
        if self.slide_hand and self.law != "cbf":
            raise ConfigError(f"slide_hand: the barrier filter's (law = \"cbf\") only, not "
                              f"law = {self.law!r}")  # fmt: skip
        if self.alpha_distance not in ALPHA_DISTANCES:
            raise ConfigError(f"alpha_distance: must be one of {list(ALPHA_DISTANCES)}, "
                              f"got {self.alpha_distance!r}")  # fmt: skip
        if not isinstance(self.weights, LQRSettings):
            raise ConfigError("weights: expected LQRSettings (Q_o, R_o)")

    @property
    def effective_alpha_cable(self) -> float:
        """The cables' ``c_α`` in use: ``alpha_cable``, or ``alpha`` if unset."""
        return self.alpha if self.alpha_cable is None else self.alpha_cable

    @property
    def effective_margin(self) -> float:
        """The standoff in use [m]: ``margin``, or the law's default if unset
        (``CBF_NOMINAL_MARGIN`` under ``law = "cbf"``, where the barriers keep the clearance and
        the nominal law may pass closer; ``GUARDED_MARGIN`` otherwise)."""
        if self.margin is not None:
            return self.margin
        return CBF_NOMINAL_MARGIN if self.law == "cbf" else GUARDED_MARGIN

    def ceiling_plane(self, anchors, gravity):
        """``(c, ĝ)``: the ceiling ``ĝ·x = c`` of ``ceiling_gap`` and gravity's unit vector
        (world frame; ``c`` the lowest anchor's ``ĝ·a`` plus the gap [m]), or ``(inf, 0)``
        where no ceiling is set. ``anchors`` (n, 3) and ``gravity`` (3,) are the robot's."""
        if self.ceiling_gap is None:
            return np.inf, np.zeros(3)
        if anchors is None or gravity is None:
            raise ConfigError("ceiling_gap: needs the robot's anchors and gravity")
        g = np.asarray(gravity, dtype=float)
        g_norm = np.linalg.norm(g)
        if not g_norm > 0:
            raise ConfigError("ceiling_gap: the robot's gravity is zero, so no 'up'")
        down = g / g_norm
        return float(np.max(np.asarray(anchors, dtype=float) @ down)) + self.ceiling_gap, down

    def pack(self, ee_radius, enabled=True, anchors=None, gravity=None):
        """The core's :class:`~cablerobot.core.avoidance.AvoidSettings`.

        ``enabled=False`` switches every term off. ``anchors`` (n, 3) and ``gravity`` (3,),
        world frame, place the ceiling; they are needed only where ``ceiling_gap`` is set.
        """
        ceiling, down = self.ceiling_plane(anchors, gravity)
        return AvoidSettings(
            ee_on=bool(enabled and self.end_effector),
            cables_on=bool(enabled and self.cables),
            safety_radius=self.safety_radius,
            c_alpha=self.alpha,
            c_alpha_cable=self.effective_alpha_cable,
            alpha_offset=float(ee_radius) if self.alpha_distance == "sphere" else 0.0,
            t_min=self.t_min,
            d_floor=self.d_floor,
            ee_radius=float(ee_radius),
            K_o=self.weights.gain(),
            law=LAWS[self.law],
            margin=self.effective_margin,
            brake_limit=self.brake_limit,
            tension_floor=self.tension_floor,
            alpha_cap=np.inf if self.alpha_cap is None else self.alpha_cap,
            barrier_rate=self.barrier_rate,
            barrier_margin=self.barrier_margin,
            barrier_accel_error=self.barrier_accel_error,
            smoothing=self.command_smoothing,
            observer_time=self.observer_time,
            observer_band=self.observer_band,
            speed_limit=np.inf if self.speed_limit is None else self.speed_limit,
            ceiling=ceiling,
            down=down,
            refuge_horizon=self.refuge_horizon,
            refuge_margin=self.refuge_margin,
            refuge_step=self.refuge_step,
            escape_on=bool(self.escape),
            slide_hand=bool(self.slide_hand),
        )


def no_avoidance(ee_radius):
    """Core avoidance settings with every term off (obstacles are still monitored)."""
    return AvoidSettings(
        ee_on=False,
        cables_on=False,
        safety_radius=1.0,
        c_alpha=0.0,
        c_alpha_cable=0.0,
        alpha_offset=0.0,
        t_min=0.05,
        d_floor=0.01,
        ee_radius=float(ee_radius),
        K_o=np.zeros((6, 12)),
        law=LAW_PAPER,
        margin=0.0,
        brake_limit=1.0,
        tension_floor=0.0,
        alpha_cap=np.inf,
        barrier_rate=1.0,
        barrier_margin=0.0,
        barrier_accel_error=0.0,
        smoothing=0.0,
        observer_time=0.0,
        observer_band=1.0,
        speed_limit=np.inf,
        ceiling=np.inf,
        down=np.zeros(3),
        refuge_horizon=0.0,
        refuge_margin=0.0,
        refuge_step=0.15,
        escape_on=False,
        slide_hand=False,
    )
