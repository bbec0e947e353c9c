"""The :class:`Robot`: geometry, end-effector, drums and motors of a cable robot.

A thin typed layer over :mod:`cablerobot.core`: it checks its fields once
(:mod:`cablerobot.robot_checks`), then hands plain arrays to the compiled functions. Any number
of cables ``n`` is accepted by the model; a 6-DOF regulator needs ``n ≥ 6`` and S_J of rank 6
(:func:`cablerobot.robot_checks.controllability`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from .core import dynamics, kinematics, motors
from .core import tension_distribution as td
from .core.model import Model
from .errors import ConfigError, PoseError, WrenchInfeasibleError
from .forward_kinematics import forward_kinematics
from .pose import check_pose
from .robot_checks import (
    SINGULAR_RCOND,
    checked_inertia,
    rcond,
    reference_tensions,
    tension_limits,
)
from .validation import as_array, as_float, per_item, replaced


@dataclass(frozen=True, eq=False)
class Robot:
    """A cable-suspended parallel robot.

    Parameters
    ----------
    anchors : ndarray, shape (n, 3)
        Fixed cable anchors ``a_i``, world frame [m].
    attachments : ndarray, shape (n, 3)
        Cable attachments ``b_i`` on the end-effector, body frame about its centre [m].
    mass : float
        End-effector mass [kg] (payloads are passed separately, as point masses at the centre).
    inertia : ndarray, shape (3, 3)
        Body-frame inertia about the centre [kg·m²], symmetric positive definite, its
        principal moments obeying the triangle inequality ``I_a + I_b ≥ I_c`` of every rigid
        body (equality: a flat plate).
    gravity : ndarray, shape (3,)
        Gravity acceleration, world frame [m/s²] (ICaSbot: ``[0, 0, 9.81]``, z down).
    drum_radius, drum_inertia, viscous_friction : float or ndarray, shape (n,)
        Per-cable drum radius ``r`` [m], rotary inertia ``J`` [kg·m²] and viscous friction
        ``C_v`` [N·m·s/rad] (Eq. (2)); one number serves every cable.
    stall_torque, no_load_speed : float or ndarray, shape (n,)
        DC-motor line: stall torque ``τ_s`` [N·m] and no-load speed ``ω_n`` [rad/s]; one
        number serves every cable.
    ee_radius : float
        Radius of the sphere enclosing the end-effector [m] (used for clearances).
    home_pose : ndarray, shape (6,)
        A pose inside the workspace, used to check the Jacobian's rank and as the default
        starting guess of forward kinematics.
    t_min, t_max : float or ndarray, shape (n,)
        Tension limits [N], ``0 ≤ t_min ≤ t_max`` (default 0 and ∞): what a tension
        distribution may command, and what the verdict checks the plant against.
    t_ref : float or ndarray, shape (n,), optional
        Reference tension of the tension distribution (robots of more than six cables) [N],
        within the limits: the ``"qp"`` method commands the tensions nearest to it, the closed
        form corrects it. Default (None): :meth:`reference_tension`'s middle of the limits,
        the field's usual choice. On a light platform with wide limits (a 0.1 kg platform
        on cables rated to 5 kN) that reference lies far from what the platform needs, and
        in motion the distribution then commands kilonewtons, which a held command cannot
        keep balanced over a control step. Give such a robot a reference near the tensions
        its weight needs.
    com_offset : ndarray, shape (3,)
        Where the centre of mass lies in the frame the robot's file gave its attachments in
        [m] (information only: :attr:`attachments` and every pose ``X`` refer to the centre of
        mass, with axes parallel to that frame; its origin is at ``p − R·com_offset``).
    name, description : str
        Free text.
    """

    anchors: np.ndarray
    attachments: np.ndarray
    mass: float
    inertia: np.ndarray
    gravity: np.ndarray
    drum_radius: np.ndarray
    drum_inertia: np.ndarray
    viscous_friction: np.ndarray
    stall_torque: np.ndarray
    no_load_speed: np.ndarray
    ee_radius: float
    home_pose: np.ndarray
    t_min: np.ndarray | float = 0.0
    t_max: np.ndarray | float = np.inf
    t_ref: np.ndarray | float | None = None
    com_offset: np.ndarray = field(default_factory=lambda: np.zeros(3))
    name: str = "robot"
    description: str = field(default="", repr=False)

    def _set_frozen(self, values):
        """Set the fields ``values`` (name -> value), every array among them read-only."""
        for key, value in values.items():
            if isinstance(value, np.ndarray):
                value.setflags(write=False)
            object.__setattr__(self, key, value)

    def __setstate__(self, state):
        # unpickled (in a worker process), numpy arrays come back writable; numba types a
        # read-only array apart from a writable one, so a worker would compile the whole loop
        # again for its copy of the robot (about 2.5 min per worker from an empty cache)
        self._set_frozen(state)

    def __post_init__(self):
        anchors = as_array(self.anchors, "anchors", (-1, 3))
        n = anchors.shape[0]
        if n == 0:
            raise ConfigError("anchors: a robot needs at least one cable")
        attachments = as_array(self.attachments, "attachments", (-1, 3))
        if attachments.shape[0] != n:
            raise ConfigError(
                f"attachments: {attachments.shape[0]} attachments for {n} anchors; "
                "each cable needs one anchor and one attachment"
            )
        inertia = checked_inertia(self.inertia)
        values = {
            "anchors": anchors,
            "attachments": attachments,
            "inertia": inertia,
            "mass": as_float(self.mass, "mass", positive=True),
            "gravity": as_array(self.gravity, "gravity", (3,)),
            "drum_radius": per_item(self.drum_radius, "drum_radius", n, positive=True),
            "drum_inertia": per_item(self.drum_inertia, "drum_inertia", n, nonnegative=True),
            "viscous_friction": per_item(
                self.viscous_friction, "viscous_friction", n, nonnegative=True
            ),
            "stall_torque": per_item(self.stall_torque, "stall_torque", n, positive=True),
            "no_load_speed": per_item(self.no_load_speed, "no_load_speed", n, positive=True),
            "ee_radius": as_float(self.ee_radius, "ee_radius", positive=True),
            "home_pose": check_pose(self.home_pose, "home_pose"),
            "com_offset": as_array(self.com_offset, "com_offset", (3,)),
        }
        values.update(tension_limits(self.t_min, self.t_max, n))
        values["t_ref"] = reference_tensions(self.t_ref, values["t_min"], values["t_max"], n)
        self._set_frozen(values)
        for i in range(n):
            for j in range(i + 1, n):
                if np.allclose(anchors[i], anchors[j]) and np.allclose(
                    attachments[i], attachments[j]
                ):
                    raise ConfigError(
                        f"anchors: cables {i + 1} and {j + 1} have the same anchor and the same "
                        "attachment, so the Jacobian is singular"
                    )
        S = self.jacobian(self.home_pose)
        if n >= 6 and rcond(S) < SINGULAR_RCOND:
            raise ConfigError(
                "anchors: the Jacobian is singular at home_pose "
                f"(reciprocal condition number {rcond(S):.1e}); coincident anchors or "
                "attachments leave some motion unconstrained"
            )

    def __repr__(self):
        return (f"Robot(name={self.name!r}, cables={self.n_cables}, mass={self.mass:g} kg, "
                f"gravity={self.gravity.tolist()})")  # fmt: skip

    # -- basic properties -------------------------------------------------------------------

    @property
    def n_cables(self) -> int:
        """Number of cables ``n``."""
        return self.anchors.shape[0]

    def with_changes(self, **changes) -> Robot:
        """A copy with some fields replaced (checked again); an unknown field is a
        :class:`~cablerobot.errors.ConfigError` naming it and the nearest known one."""
        return replaced(self, changes)

    def model(self, payload: float = 0.0, mass: float | None = None) -> Model:
        """The core's :class:`~cablerobot.core.model.Model` of this robot.

        Parameters
        ----------
        payload : float
            Point mass added at the end-effector's centre [kg].
        mass : float, optional
            End-effector mass to use instead of :attr:`mass` (a controller's model) [kg].
        """
        payload = as_float(payload, "payload", nonnegative=True)
        m = self.mass if mass is None else as_float(mass, "model mass", positive=True)
        return Model(
            np.ascontiguousarray(self.anchors),
            np.ascontiguousarray(self.attachments),
            float(m + payload),
            np.ascontiguousarray(self.inertia),
            np.ascontiguousarray(self.gravity),
            np.ascontiguousarray(self.drum_radius),
            np.ascontiguousarray(self.drum_inertia),
            np.ascontiguousarray(self.viscous_friction),
            np.ascontiguousarray(self.t_min),
            np.ascontiguousarray(self.t_max),
        )

    # -- kinematics -------------------------------------------------------------------------

    def cable_vectors(self, X: ArrayLike) -> np.ndarray:
        """World-frame vectors from each anchor to its attachment, (n, 3) [m]."""
        return kinematics.cable_vectors(check_pose(X, "X"), self.anchors, self.attachments)

    def cable_lengths(self, X: ArrayLike) -> np.ndarray:
        """Cable lengths ``q(X)``, (n,) [m].

        Examples
        --------
        >>> import cablerobot as cr
        >>> robot = cr.load_robot("icasbot")
        >>> robot.cable_lengths([0, 0, 0.3, 0, 0, 0]).round(4).tolist()[:2]
        [0.7062, 0.7062]
        """
        return kinematics.cable_lengths(check_pose(X, "X"), self.anchors, self.attachments)

    def jacobian(self, X: ArrayLike) -> np.ndarray:
        """Jacobian ``S_J = ∂q/∂X`` of Eq. (1), (n, 6)."""
        X = check_pose(X, "X")
        S = kinematics.jacobian(X, self.anchors, self.attachments)
        if not np.all(np.isfinite(S)):
            raise PoseError(
                "X: a cable has zero length, its direction (and the Jacobian) is undefined"
            )
        return S

    def jacobian_dot(self, X: ArrayLike, Xd: ArrayLike) -> np.ndarray:
        """Time derivative ``Ṡ_J`` of the Jacobian along ``Ẋ``, (n, 6)."""
        X = check_pose(X, "X")
        Xd = as_array(Xd, "Xd", (6,))
        return kinematics.jacobian_dot(X, Xd, self.anchors, self.attachments)

    def length_rates(self, X: ArrayLike, Xd: ArrayLike) -> np.ndarray:
        """Cable length rates ``q̇ = S_J Ẋ``, (n,) [m/s]."""
        return self.jacobian(X) @ as_array(Xd, "Xd", (6,))

    def drum_speeds(self, X: ArrayLike, Xd: ArrayLike) -> np.ndarray:
        """Drum speeds ``β̇ = −q̇/r``, (n,) [rad/s] (Eq. (2))."""
        return motors.drum_speeds(self.length_rates(X, Xd), self.drum_radius)

    def forward_kinematics(
        self,
        q: ArrayLike,
        X_guess: ArrayLike | None = None,
        *,
        tol: float = 1e-12,
        max_iter: int = 50,
        max_jump: float | None = None,
    ) -> np.ndarray:
        """Pose from measured cable lengths, by Gauss–Newton on ``q(X) = q_meas``, from
        ``X_guess`` (default :attr:`home_pose`).

        :func:`~cablerobot.forward_kinematics.forward_kinematics` for this robot: its
        docstring gives the parameters, the canonical angles returned, the assembly-mode
        warning and the errors.
        """
        return forward_kinematics(self, q, X_guess, tol=tol, max_iter=max_iter, max_jump=max_jump)

    # -- dynamics ---------------------------------------------------------------------------

    def mass_matrix(self, X: ArrayLike, payload: float = 0.0) -> np.ndarray:
        """Inertia matrix ``D(X)`` of Eq. (1), (6, 6)."""
        return dynamics.mass_matrix(check_pose(X, "X"), self.model(payload).mass, self.inertia)

    def coriolis(self, X: ArrayLike, Xd: ArrayLike) -> np.ndarray:
        """Velocity-product vector ``C(X, Ẋ)`` of Eq. (1), (6,)."""
        return dynamics.coriolis(check_pose(X, "X"), as_array(Xd, "Xd", (6,)), self.inertia)

    def gravity_force(self, payload: float = 0.0) -> np.ndarray:
        """Generalised gravity term ``ĝ`` of Eq. (1), (6,) [N]."""
        return dynamics.gravity_vector(self.model(payload).mass, self.gravity)

    def forward_dynamics(
        self, X: ArrayLike, Xd: ArrayLike, T: ArrayLike, payload: float = 0.0
    ) -> np.ndarray:
        """Pose acceleration ``Ẍ`` from cable tensions ``T``, Eq. (1).

        Parameters
        ----------
        X, Xd : array_like, shape (6,)
            Pose [m, rad] and rate [m/s, rad/s].
        T : array_like, shape (n,)
            Cable tensions [N] (any sign: this is the model, not a feasibility check).
        payload : float
            Point mass at the end-effector's centre [kg].

        Returns
        -------
        ndarray, shape (6,)
        """
        X = check_pose(X, "X")
        Xd = as_array(Xd, "Xd", (6,))
        T = as_array(T, "T", (self.n_cables,))
        Xdd, ok = dynamics.forward_dynamics(X, Xd, T, self.model(payload))
        if not ok:
            raise PoseError("X: the inertia matrix D(X) is singular")
        return Xdd

    def inverse_dynamics(
        self,
        X: ArrayLike,
        Xd: ArrayLike,
        Xdd: ArrayLike,
        payload: float = 0.0,
        method: str = "qp",
    ) -> np.ndarray:
        """Cable tensions that produce ``Ẍ``: ``S_Jᵀ T = −(D Ẍ + C + ĝ)``, Eq. (2).

        For ``n = 6`` the solution is unique (and may hold negative tensions, which mean the
        motion needs a cable to push). For ``n > 6`` the tensions are chosen within
        ``[t_min, t_max]`` by a tension distribution (:mod:`cablerobot.core.tension_distribution`).

        Parameters
        ----------
        X, Xd, Xdd : array_like, shape (6,)
        payload : float
            Point mass at the centre [kg].
        method : {"qp", "closed-form"}
            ``n > 6`` only: nearest to :meth:`reference_tension` (quadratic programme), or the
            improved closed form.

        Raises
        ------
        PoseError
            ``S_J`` singular at ``X``; ``n < 6`` (the acceleration cannot in general be
            produced); ``n > 6`` and no tensions within the limits produce it
            (:class:`~cablerobot.errors.WrenchInfeasibleError`, a ``PoseError``; the message
            gives the wrench error of the nearest feasible wrench).
        """
        X = check_pose(X, "X")
        Xd = as_array(Xd, "Xd", (6,))
        Xdd = as_array(Xdd, "Xdd", (6,))
        model = self.model(payload)
        S = self.jacobian(X)
        n = self.n_cables
        if n < 6:
            raise PoseError(
                f"inverse_dynamics: {n} cables cannot produce an arbitrary 6-DOF acceleration"
            )
        if rcond(S) < SINGULAR_RCOND:
            raise PoseError(f"X: the Jacobian is singular (reciprocal condition {rcond(S):.1e})")
        w = dynamics.generalized_force(X, Xd, Xdd, model)
        if n == 6:
            return np.linalg.solve(S.T, -w)
        methods = {"qp": td.METHOD_QP, "closed-form": td.METHOD_CLOSED_FORM}
        if method not in methods:
            raise ConfigError(f"method: must be one of {sorted(methods)}, got {method!r}")
        dist = td.Distribution(methods[method], self.reference_tension())
        T, residual, ok = td.distribute(np.ascontiguousarray(S.T), -w, self.t_min, self.t_max,
                                        dist)  # fmt: skip
        if not ok or residual > 0.0:
            raise WrenchInfeasibleError(
                f"X: wrench infeasible: no tensions within [t_min, t_max] produce it at "
                f"{X.tolist()} with payload {payload} kg (nearest feasible wrench misses by "
                f"{residual:.3g})"
            )
        return T

    def reference_tension(self) -> np.ndarray:
        """Reference of the tension distribution, (n,) [N]: :attr:`t_ref` where given, else
        the middle of the limits, or ``t_min`` where ``t_max`` is infinite."""
        if self.t_ref is not None:
            return self.t_ref
        return np.where(np.isfinite(self.t_max), 0.5 * (self.t_min + self.t_max), self.t_min)

    def static_tensions(self, X: ArrayLike, payload: float = 0.0) -> np.ndarray:
        """Tensions holding the end-effector at rest at ``X``, (n,) [N]."""
        return self.inverse_dynamics(X, np.zeros(6), np.zeros(6), payload)

    def motor_torques(
        self, X: ArrayLike, Xd: ArrayLike, Xdd: ArrayLike, payload: float = 0.0
    ) -> np.ndarray:
        """Tensions and motor torques for a motion ``(X, Ẋ, Ẍ)``, Eq. (2).

        Returns
        -------
        T : ndarray, shape (n,)
            Cable tensions [N].
        tau : ndarray, shape (n,)
            Motor torques ``τ = r T + J β̈ + C_v β̇`` [N·m].
        """
        X = check_pose(X, "X")
        Xd = as_array(Xd, "Xd", (6,))
        Xdd = as_array(Xdd, "Xdd", (6,))
        T = self.inverse_dynamics(X, Xd, Xdd, payload)
        S = self.jacobian(X)
        qdd = S @ Xdd + self.jacobian_dot(X, Xd) @ Xd
        betad = motors.drum_speeds(S @ Xd, self.drum_radius)
        betadd = motors.drum_speeds(qdd, self.drum_radius)
        tau = motors.motor_torques(
            T, betadd, betad, self.drum_radius, self.drum_inertia, self.viscous_friction
        )
        return T, tau

    def torque_envelope(self, omega: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper motor torque bounds at drum speeds ``omega`` [rad/s], each (…, n).

        Raises
        ------
        ConfigError
            ``omega`` not of shape (…, n), or not finite (a bound of a NaN speed is NaN).
        """
        omega = np.asarray(omega, dtype=float)
        if omega.shape[-1:] != (self.n_cables,):
            raise ConfigError(f"omega: expected drum speeds of shape (..., {self.n_cables}), "
                              f"got shape {omega.shape}")  # fmt: skip
        if not np.all(np.isfinite(omega)):
            raise ConfigError("omega: contains a non-finite value (NaN or inf)")
        return motors.torque_envelope(omega, self.stall_torque, self.no_load_speed)
