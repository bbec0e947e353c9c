"""Validation against an independent physics engine: MuJoCo.

The end-effector becomes a free rigid body in MuJoCo, each cable a spatial tendon from a site at
its anchor (world) to a site at its attachment (body), driven by a motor actuator that pulls
with the commanded tension. MuJoCo computes the cable lengths, the tendon Jacobians and the
rigid-body dynamics itself (quaternions, body-frame angular velocity, its own RK4), so agreement
checks this package's kinematics, Jacobian, Eq. (1) and integrator from outside:

* :func:`cable_lengths` and :func:`forward_dynamics` at one state;
* :func:`simulate` runs this package's controller (Eq. (6), no avoidance) on the MuJoCo plant,
  and :func:`compare` sets that run beside :func:`cablerobot.simulate`.

MuJoCo is an optional dependency (``pip install 'cablerobot[validation]'``).
"""

import numpy as np

from .core.control import feedback_linearization, regulator_input
from .core.rotation import euler_rate_matrix, euler_rate_matrix_dot, rotation_matrix
from .errors import CableRobotError, ConfigError
from .simulation import simulate as simulate_cablerobot
from .validation import as_array


def _mujoco():
    try:
        import mujoco
    except ImportError as e:  # pragma: no cover - exercised only without the extra
        raise CableRobotError(
            "MuJoCo validation needs the 'mujoco' package: pip install 'cablerobot[validation]'"
        ) from e
    return mujoco


def mjcf(robot, payload=0.0, dt=1e-3):
    """MJCF text of the robot: a free body on tendons, no contacts, MuJoCo's RK4 at ``dt``.

    Parameters
    ----------
    robot : Robot
    payload : float
        Point mass at the end-effector's centre [kg] (adds mass, not rotational inertia).
    dt : float
        Time step [s].
    """
    J = robot.inertia
    f = lambda v: " ".join(f"{x:.17g}" for x in v)  # noqa: E731
    anchors = "\n".join(
        f'    <site name="a{i}" pos="{f(a)}" size="0.005"/>' for i, a in enumerate(robot.anchors)
    )
    tips = "\n".join(
        f'      <site name="b{i}" pos="{f(b)}" size="0.005"/>'
        for i, b in enumerate(robot.attachments)
    )
    tendons = "\n".join(
        f'    <spatial name="c{i}"><site site="a{i}"/><site site="b{i}"/></spatial>'
        for i in range(robot.n_cables)
    )
    motors = "\n".join(
        f'    <motor name="m{i}" tendon="c{i}" gear="1"/>' for i in range(robot.n_cables)
    )
    full = f([J[0, 0], J[1, 1], J[2, 2], J[0, 1], J[0, 2], J[1, 2]])
    return f"""<mujoco model="{robot.name}">
  <option timestep="{dt:.17g}" gravity="{f(robot.gravity)}" integrator="RK4">
    <flag contact="disable"/>
  </option>
  <worldbody>
{anchors}
    <body name="platform">
      <freejoint/>
      <inertial pos="0 0 0" mass="{robot.mass + payload:.17g}" fullinertia="{full}"/>
{tips}
    </body>
  </worldbody>
  <tendon>
{tendons}
  </tendon>
  <actuator>
{motors}
  </actuator>
</mujoco>
"""


class MujocoPlant:
    """The robot as a MuJoCo model, with state conversion to and from ``X = [p, ψ, θ, φ]``.

    MuJoCo's free joint holds ``[p, quaternion]`` and the velocity ``[ṗ (world),
    ω (body)]``; with ``R = Rz(φ) Ry(θ) Rx(ψ)`` the body angular velocity is ``ω = P ȯ``
    (Eq. (1)'s ``P``), so ``ȯ = P⁻¹ ω`` and ``ö = P⁻¹ (ω̇ − Ṗ ȯ)``.
    """

    def __init__(self, robot, payload=0.0, dt=1e-3):
        self._mj = _mujoco()
        self.robot = robot
        self.model = self._mj.MjModel.from_xml_string(mjcf(robot, payload, dt))
        self.data = self._mj.MjData(self.model)

    def set_state(self, X, Xd):
        """Set pose ``X`` and pose rate ``Ẋ`` (Euler rates)."""
        mj = self._mj
        X = as_array(X, "X", (6,))
        Xd = as_array(Xd, "Xd", (6,))
        quat = np.empty(4)
        mj.mju_mat2Quat(quat, rotation_matrix(X[3:6]).ravel())
        self.data.qpos[:] = np.concatenate([X[:3], quat])
        self.data.qvel[:] = np.concatenate([Xd[:3], euler_rate_matrix(X[3:6]) @ Xd[3:6]])
        mj.mj_forward(self.model, self.data)

    def state(self):
        """Pose ``X`` and pose rate ``Ẋ`` (Euler rates) of the current MuJoCo state."""
        R = np.empty(9)
        self._mj.mju_quat2Mat(R, self.data.qpos[3:7])
        R = R.reshape(3, 3)
        o = np.array(
            [np.arctan2(R[2, 1], R[2, 2]), -np.arcsin(R[2, 0]), np.arctan2(R[1, 0], R[0, 0])]
        )
        X = np.concatenate([self.data.qpos[:3], o])
        od = np.linalg.solve(euler_rate_matrix(o), self.data.qvel[3:6])
        return X, np.concatenate([self.data.qvel[:3], od])

    def acceleration(self, T):
        """Pose acceleration ``Ẍ`` under cable tensions ``T`` [N] at the current state."""
        T = as_array(T, "T", (self.robot.n_cables,))
        self.data.ctrl[:] = -T  # a tendon motor's positive force lengthens the tendon
        self._mj.mj_forward(self.model, self.data)
        X, Xd = self.state()
        P = euler_rate_matrix(X[3:6])
        Pd = euler_rate_matrix_dot(X[3:6], Xd[3:6])
        qacc = self.data.qacc
        odd = np.linalg.solve(P, qacc[3:6] - Pd @ Xd[3:6])
        return np.concatenate([qacc[:3], odd])

    def step(self, T):
        """Advance one time step with tensions ``T`` held (MuJoCo's RK4)."""
        self.data.ctrl[:] = -np.asarray(T, float)
        self._mj.mj_step(self.model, self.data)


def cable_lengths(robot, X):
    """Cable lengths [m] at pose ``X`` as MuJoCo's tendons measure them."""
    plant = MujocoPlant(robot)
    plant.set_state(X, np.zeros(6))
    return plant.data.ten_length.copy()


def forward_dynamics(robot, X, Xd, T, payload=0.0):
    """Pose acceleration ``Ẍ`` under tensions ``T`` as MuJoCo computes it (compare Eq. (1))."""
    plant = MujocoPlant(robot, payload)
    plant.set_state(X, Xd)
    return plant.acceleration(T)


def simulate(scenario):
    """Run ``scenario``'s regulator (Eq. (5)–(6), no avoidance) on the MuJoCo plant.

    The controller samples the MuJoCo state every ``scenario.ctrl_every`` steps and holds its
    tensions, as :func:`cablerobot.simulate` does with the tension plant (Eq. (7)).

    Returns
    -------
    t : ndarray, shape (k,)
    X, Xd : ndarray, shape (k, 6)
    T : ndarray, shape (k, n)
        Commanded tensions [N].
    """
    sc = scenario
    if sc.plant != "tension":
        raise ConfigError(
            "plant: MuJoCo validation drives the cables by tension (plant = 'tension')"
        )
    plant = MujocoPlant(sc.robot, sc.payload, sc.dt)
    model_hat = sc.robot.model(sc.assumed_payload, mass=sc.assumed_mass)
    K = sc.regulator.gain()
    dist = sc.distribution()
    plant.set_state(sc.start, np.zeros(6))
    n = sc.n_steps + 1
    LX, LV, LT = np.empty((n, 6)), np.empty((n, 6)), np.empty((n, sc.robot.n_cables))
    T = np.zeros(sc.robot.n_cables)
    for k in range(n):
        X, Xd = plant.state()
        if k % sc.ctrl_every == 0:
            u = regulator_input(X, Xd, sc.goal, K)
            T, _, ok, _ = feedback_linearization(X, Xd, u, model_hat, dist)
            if not ok:
                raise CableRobotError(f"MuJoCo run: singular Jacobian at t = {k * sc.dt:.4f} s")
        LX[k], LV[k], LT[k] = X, Xd, T
        if not (np.all(np.isfinite(X)) and np.all(np.isfinite(T))):
            raise CableRobotError(f"MuJoCo run: non-finite state at t = {k * sc.dt:.4f} s")
        if k < n - 1:
            plant.step(T)
    return np.arange(n) * sc.dt, LX, LV, LT


def compare(scenario):
    """Largest differences between :func:`cablerobot.simulate` and the MuJoCo run of a scenario.

    Returns
    -------
    dict
        ``max_position_diff`` [m], ``max_angle_diff`` [rad], ``max_tension_diff`` [N] over the
        run, ``final_position_diff`` [m], and ``final_position`` of both.
    """
    sc = scenario.with_changes(obstacles=(), avoidance=None)
    ours = simulate_cablerobot(sc, warn=False)
    if not ours.ok:
        raise CableRobotError(
            f"{sc.name}: the cablerobot run did not complete: {ours.summary['message']}"
        )
    t, X, _, T = simulate(sc)
    return {
        "scenario": sc.name,
        "duration": float(t[-1]),
        "max_position_diff": float(np.abs(X[:, :3] - ours.X[:, :3]).max()),
        "max_angle_diff": float(np.abs(X[:, 3:] - ours.X[:, 3:]).max()),
        "max_tension_diff": float(np.abs(T - ours.tensions_cmd).max()),
        "final_position_diff": float(np.linalg.norm(X[-1, :3] - ours.X[-1, :3])),
        "final_position_cablerobot": ours.X[-1, :3].tolist(),
        "final_position_mujoco": X[-1, :3].tolist(),
    }
