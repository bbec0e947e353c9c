"""Per-step cost of the compiled closed loop against MuJoCo's own RK4 step, in one process.

Ours: ``run_closed_loop`` of the 10 s Section 3.1 scenario at 1 ms (plant RK4 + feedback
linearization + LQR every step, logging included), called directly so that no Python work of
``simulate`` (summaries, verdict) is counted. MuJoCo: the same robot as a free body on spatial
tendons (``cablerobot.mujoco_validation.mjcf``, RK4, contacts off) stepped by
``mujoco.rollout.rollout`` in its C loop for the same number of steps with the static tensions
held (the plant alone, no controller). Both are timed alternately, 15 times each; medians.

    python benchmarks/bench_mujoco_ratio.py
"""

import statistics
import time

import numpy as np

import cablerobot as cr
from cablerobot.core import integrator
from cablerobot.mujoco_validation import MujocoPlant


def ours(sc):
    plant = sc.robot.model(sc.payload)
    model_hat = sc.robot.model(sc.assumed_payload, mass=sc.assumed_mass)
    args = (sc.start, np.zeros(6), plant, model_hat, sc.distribution(), sc.goal,
            sc.regulator.gain(), sc.packed_obstacles(), sc.packed_avoidance(True),
            sc.loop())  # fmt: skip
    integrator.run_closed_loop(*args)  # compile or load

    def run():
        t0 = time.perf_counter()
        integrator.run_closed_loop(*args)
        return time.perf_counter() - t0

    return run


def theirs(sc):
    import mujoco
    from mujoco import rollout

    mp = MujocoPlant(sc.robot, sc.payload, sc.dt)
    mp.set_state(sc.start, np.zeros(6))
    state = np.empty(mujoco.mj_stateSize(mp.model, mujoco.mjtState.mjSTATE_FULLPHYSICS))
    mujoco.mj_getState(mp.model, mp.data, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    T = sc.robot.static_tensions(sc.start, sc.payload)
    ctrl = np.tile(-T, (sc.n_steps, 1))[None]
    runner = rollout.Rollout(nthread=0)
    runner.rollout(mp.model, mp.data, state[None], ctrl)  # warm-up

    def run():
        t0 = time.perf_counter()
        runner.rollout(mp.model, mp.data, state[None], ctrl)
        return time.perf_counter() - t0

    return run


def main():
    sc = cr.load_scenario("sec31-qz50")
    a, b = ours(sc), theirs(sc)
    ta, tb = [], []
    for _ in range(15):
        ta.append(a())
        tb.append(b())
    n = sc.n_steps
    ua, ub = 1e6 * statistics.median(ta) / n, 1e6 * statistics.median(tb) / n
    print(f"{n} steps at {sc.dt * 1e3:g} ms, medians of 15 alternating runs:")
    print(f"  cablerobot closed loop (plant RK4 + FL-LQR + logs)  {ua:6.2f} us/step")
    print(f"  MuJoCo rollout, RK4 plant alone                    {ub:6.2f} us/step")
    print(f"  ratio {ua / ub:.2f} (target <= 0.5)")


if __name__ == "__main__":
    main()
