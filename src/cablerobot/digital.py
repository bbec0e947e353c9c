"""Settings of the experiment-like mode (paper Section 5): digital rates, sensors, hardware.

A :class:`~cablerobot.scenario.Scenario` with ``digital`` set runs the two-rate loop of
:mod:`cablerobot.core.digital_loop` instead of the continuous one: the outer loop (feedback
linearization + LQR + avoidance, the paper's 0.1 s) on measured states, the inner motor loop
(the paper's 0.01 s) on encoders, the plant at the integration step with the hardware of
:class:`HardwareSettings`. Each class checks its fields and builds the core's named structure.
"""

from dataclasses import dataclass

import numpy as np

from .core import drive, sensors
from .core.digital_loop import Digital
from .errors import ConfigError
from .validation import as_array, as_float


def _steps(period, dt, name, step_name="dt"):
    """Whole number of steps of ``dt`` in ``period`` [s], or a ConfigError naming ``name``
    (and the step as ``step_name``)."""
    ratio = period / dt
    if ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-6:
        raise ConfigError(f"{name}: {period} s must be a whole multiple of {step_name} = {dt} s")
    return round(ratio)


@dataclass(frozen=True)
class DigitalSettings:
    """Rates and inner loop of the digital controller.

    Parameters
    ----------
    outer_period : float
        Feedback linearization + LQR + avoidance period [s] (paper: 0.1 s).
    inner_period : float
        Motor loop period [s] (paper: 0.01 s); divides ``outer_period``.
    bandwidth : float
        Designed natural frequency ``ω_i`` of the inner loop [rad/s] (critically damped
        PD on each drum's inertia plus its share of the platform's mass, ``J + r² m / n``):
        ``k_p = J_eff ω_i²``, ``k_d = 2 J_eff ω_i``; its 2 % settling time is ``5.83/ω_i``
        (plus half an inner period for the hold: :meth:`settling_time`).
    integral : float
        ``k_i`` as a multiple of ``k_p ω_i / 10`` (the paper names a PID in one place and a PD
        in another; 0, the default, is the PD).
    """

    outer_period: float = 0.1
    inner_period: float = 0.01
    bandwidth: float = 40.0
    integral: float = 0.0

    def __post_init__(self):
        for key in ("outer_period", "inner_period", "bandwidth"):
            object.__setattr__(self, key, as_float(getattr(self, key), key, positive=True))
        object.__setattr__(self, "integral", as_float(self.integral, "integral", nonnegative=True))
        if self.inner_period > self.outer_period * (1 + 1e-9):
            raise ConfigError(
                f"inner_period: {self.inner_period} s is longer than outer_period "
                f"{self.outer_period} s"
            )
        _steps(self.outer_period, self.inner_period, "outer_period", "inner_period")

    def settling_time(self):
        """Designed 2 % settling time of the inner loop [s]: ``5.83/ω_i`` of the critically
        damped loop, plus half an inner period, the delay a zero-order hold adds."""
        return 5.83 / self.bandwidth + 0.5 * self.inner_period

    def pack(self, robot, payload, dt):
        """The core's :class:`~cablerobot.core.digital_loop.Digital` for a robot and step."""
        n = robot.n_cables
        j_eff = robot.drum_inertia + robot.drum_radius**2 * (robot.mass + payload) / n
        w = self.bandwidth
        kp = j_eff * w * w
        return Digital(
            outer_every=_steps(self.outer_period, dt, "outer_period"),
            inner_every=_steps(self.inner_period, dt, "inner_period"),
            kp=np.ascontiguousarray(kp),
            kd=np.ascontiguousarray(2.0 * j_eff * w),
            ki=np.ascontiguousarray(self.integral * kp * w / 10.0),
        )


@dataclass(frozen=True)
class SensorSettings:
    """Sensors of the experiment (paper Section 5): camera and lasers, encoders, load cells.

    Parameters
    ----------
    ideal : bool
        True: every reading is the true value (for oracles); the others are then unused.
    seed : int
        Seed of the noise (a run is reproducible from it).
    pose_period : float
        Camera and laser sample period [s] (paper: 0.1 s).
    pose_latency : float
        Age of a pose reading when it arrives [s] (≥ 0, a multiple of dt).
    camera_noise : float
        Standard deviation of the camera's x and y [m].
    yaw_noise : float
        Of the camera's yaw φ [rad].
    laser_noise : float
        Of the lasers' z [m].
    tilt_noise : float
        Of the lasers' tilts ψ, θ [rad].
    pose_bias : array_like, shape (6,)
        Constant error of ``[x, y, z, ψ, θ, φ]`` [m, rad].
    rate_time_constant : float
        Time constant of the first-order filter on the differentiated pose and encoder
        angles [s] (0: the raw difference).
    encoder_counts : int
        Counts per drum revolution (paper: 600 pulses per revolution).
    load_cell_noise : float
        Standard deviation of each load cell [N].
    """

    ideal: bool = False
    seed: int = 0
    pose_period: float = 0.1
    pose_latency: float = 0.0
    camera_noise: float = 1e-3
    yaw_noise: float = 5e-3
    laser_noise: float = 5e-4
    tilt_noise: float = 2e-3
    pose_bias: tuple = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    rate_time_constant: float = 0.05
    encoder_counts: int = 600
    load_cell_noise: float = 0.2

    def __post_init__(self):
        if not isinstance(self.ideal, bool):
            raise ConfigError(f"ideal: expected true or false, got {self.ideal!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int | np.integer):
            raise ConfigError(f"seed: expected an integer, got {self.seed!r}")
        if not 0 <= int(self.seed) < 2**32:
            raise ConfigError(f"seed: must lie in [0, 2**32), got {self.seed}")
        object.__setattr__(self, "pose_period", as_float(self.pose_period, "pose_period",
                                                          positive=True))  # fmt: skip
        for key in ("pose_latency", "camera_noise", "yaw_noise", "laser_noise", "tilt_noise",
                    "rate_time_constant", "load_cell_noise"):  # fmt: skip
            object.__setattr__(self, key, as_float(getattr(self, key), key, nonnegative=True))
        object.__setattr__(self, "pose_bias", tuple(as_array(self.pose_bias, "pose_bias", (6,))))
        c = self.encoder_counts
        if isinstance(c, bool) or not isinstance(c, int | np.integer) or c < 1:
            raise ConfigError(f"encoder_counts: must be a whole number ≥ 1, got {c!r}")

    def pack(self, dt):
        """The core's :class:`~cablerobot.core.sensors.Sensors` for integration step ``dt``."""
        every = _steps(self.pose_period, dt, "pose_period")
        delay = 0 if self.pose_latency == 0 else _steps(self.pose_latency, dt, "pose_latency")
        period = every * dt
        tau = self.rate_time_constant
        return sensors.Sensors(
            kind=sensors.SENSORS_IDEAL if self.ideal else sensors.SENSORS_MODELLED,
            seed=int(self.seed),
            pose_every=int(every),
            pose_delay=int(delay),
            pose_noise=np.array(
                [
                    self.camera_noise,
                    self.camera_noise,
                    self.laser_noise,
                    self.tilt_noise,
                    self.tilt_noise,
                    self.yaw_noise,
                ]
            ),
            pose_bias=np.array(self.pose_bias, dtype=float),
            rate_filter=float(period / (period + tau)),
            encoder_counts=int(self.encoder_counts),
            tension_noise=float(self.load_cell_noise),
        )


@dataclass(frozen=True)
class HardwareSettings:
    """Motors, gears and cables of the experiment-like plant (:mod:`cablerobot.core.drive`).

    Parameters
    ----------
    motor : {"dc", "ideal"}
        ``"dc"``: voltage-limited DC gear motors driven by PWM from ``supply_voltage``, with the
        robot's torque–speed line (``[motors]`` of its file) at full duty: ``k = V/ω_n``,
        ``R = k V / τ_s``. ``"ideal"``: the commanded torque is delivered.
    supply_voltage : float
        [V] (paper Table VI: 12 V).
    cables : {"rigid", "elastic"}
        Inextensible, or axial spring–dampers (slack when stretched less than their free length).
    axial_stiffness : float
        ``EA`` of every cable [N]; a cable of length ℓ has stiffness ``EA/ℓ``.
    axial_damping : float
        [N·s/m].
    backlash : float
        Total play of each gear at the drum [rad] (0: none).
    gear_stiffness, gear_damping : float
        Beyond the play [N·m/rad], [N·m·s/rad].
    motor_inertia_share : float
        Share of the drum inertia ``J`` on the motor side of the play, in (0, 1).
    """

    motor: str = "dc"
    supply_voltage: float = 12.0
    cables: str = "rigid"
    axial_stiffness: float = 1e4
    axial_damping: float = 5.0
    backlash: float = 0.0
    gear_stiffness: float = 50.0
    gear_damping: float = 0.05
    motor_inertia_share: float = 0.5

    def __post_init__(self):
        if self.motor not in ("dc", "ideal"):
            raise ConfigError(f"motor: must be 'dc' or 'ideal', got {self.motor!r}")
        if self.cables not in ("rigid", "elastic"):
            raise ConfigError(f"cables: must be 'rigid' or 'elastic', got {self.cables!r}")
        for key in ("supply_voltage", "axial_stiffness", "gear_stiffness"):
            object.__setattr__(self, key, as_float(getattr(self, key), key, positive=True))
        for key in ("axial_damping", "backlash", "gear_damping"):
            object.__setattr__(self, key, as_float(getattr(self, key), key, nonnegative=True))
        share = as_float(self.motor_inertia_share, "motor_inertia_share", positive=True)
        if share >= 1:
            raise ConfigError(f"motor_inertia_share: must lie in (0, 1), got {share}")
        object.__setattr__(self, "motor_inertia_share", share)

    def pack(self, robot, X0, T0):
        """The core's :class:`~cablerobot.core.drive.Hardware`, and the initial state ``y0``.

        Parameters
        ----------
        robot : Robot
        X0 : ndarray, shape (6,)
            Start pose (at rest).
        T0 : ndarray, shape (n,)
            Static tensions at the start [N]: they set the elastic cables' free lengths and
            the gears' initial engagement.
        """
        n = robot.n_cables
        q0 = robot.cable_lengths(X0)
        full = lambda v: np.full(n, float(v))  # noqa: E731
        k = self.supply_voltage / robot.no_load_speed
        R = k * self.supply_voltage / robot.stall_torque
        EA = full(self.axial_stiffness)
        elastic = self.cables == "elastic"
        free = EA * q0 / (EA + T0) if elastic else q0.copy()
        hw = drive.Hardware(
            motor_kind=drive.MOTOR_DC if self.motor == "dc" else drive.MOTOR_IDEAL,
            supply_voltage=float(self.supply_voltage),
            torque_constant=np.ascontiguousarray(k),
            resistance=np.ascontiguousarray(R),
            cable_kind=drive.CABLE_ELASTIC if elastic else drive.CABLE_RIGID,
            axial_stiffness=EA,
            axial_damping=full(self.axial_damping),
            backlash=full(self.backlash),
            gear_stiffness=full(self.gear_stiffness),
            gear_damping=full(self.gear_damping),
            motor_inertia=np.ascontiguousarray(self.motor_inertia_share * robot.drum_inertia),
            free_length0=np.ascontiguousarray(free),
            beta0=np.zeros(n),
        )
        y0 = np.zeros(12 + 4 * n)
        y0[0:6] = X0
        if self.backlash > 0:
            # the gears start engaged, transmitting the static torque r T0
            y0[12 + 2 * n : 12 + 3 * n] = 0.5 * self.backlash + robot.drum_radius * T0 / (
                self.gear_stiffness
            )
        return hw, y0
