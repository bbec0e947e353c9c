"""The compiled batch runner: the same outcome as one run at a time, and its reductions."""

import dataclasses
import gc

import numpy as np
import pytest
from conftest import poses, rates
from hypothesis import given
from numba.core.runtime import _nrt_python, rtsys

import cablerobot as cr
from cablerobot import campaign as camp
from cablerobot.batch import simulate_batch
from cablerobot.core import batch as core_batch
from cablerobot.core.integrator import run_closed_loop_into
from cablerobot.core.kinematics import cable_state_buffers, cable_state_into
from cablerobot.core.logs import extremes_buffers, log_buffers, note_sample, reset_extremes
from cablerobot.errors import ConfigError
from cablerobot.simulation import simulate


def _reference(sc):
    """What the campaign reported per run before batches: ``outcome`` of ``simulate``."""
    r = simulate(sc, warn=False)
    return {"ok": r.ok, **camp.outcome(r)}


def test_a_batch_gives_each_runs_own_outcome(campaign_cases, campaign_results):
    # a mixed batch: three standard cases and the standard campaign's failures (different
    # stories: collisions or errors), one obstacle-free run and a motor-plant run (other
    # core inputs: a separate compiled call each), in an order that interleaves them
    failed = [r["index"] for r in campaign_results if not r["success"]][:2]
    scs = [camp.case_scenario(campaign_cases[i]) for i in [0, *failed, 5]]
    free = scs[0].with_changes(obstacles=(), name="free")
    motor = scs[1].with_changes(plant="motor", name="motor")
    batch = [scs[0], free, scs[1], motor, *scs[2:]]
    rows = simulate_batch(batch)
    for sc, row in zip(batch[:1] + batch[2:], rows[:1] + rows[2:], strict=True):
        assert row == _reference(sc), sc.name
    assert rows[1]["min_ee_clearance"] is None and rows[1]["collided"] is False
    alone = simulate(free, warn=False).summary
    assert rows[1]["final_error"] == alone["final_position_error_norm"]
    assert rows[1]["min_tension"] == alone["min_tension"]


def test_campaign_rows_do_not_depend_on_how_cases_are_chunked(campaign_cases, campaign_results):
    some = campaign_cases[:7]
    one_by_one = [camp.run_case((c, "guarded")) for c in some]
    assert camp.run_cases((some, "guarded")) == one_by_one == campaign_results[:7]
    assert [len(c) for c in camp.chunks(list(range(10)), 2)] == [2, 2, 2, 2, 2]
    assert [len(c) for c in camp.chunks(list(range(1000)), 2)] == [50] * 20


def test_a_digital_scenario_is_refused():
    with pytest.raises(ConfigError, match=r"sec5-regulation.*digital"):
        simulate_batch([cr.load_scenario("sec5-regulation")])


def test_runs_share_a_compiled_call_only_where_all_but_their_obstacles_agree():
    # the batch runs one group with the first member's inputs: a key blind to an input would
    # run every member with the first one's gain, loads or settings
    from cablerobot.batch import _group_key, _packed
    from cablerobot.obstacles import Obstacle

    sc = cr.load_scenario("sec32-ee-o1")
    moved = sc.with_changes(obstacles=(Obstacle.static([0.05, 0.0, 0.3], 0.02),))
    key = _group_key(_packed(sc, True))
    assert _group_key(_packed(moved, True)) == key
    others = [
        sc.with_changes(payload=sc.payload + 0.1),
        sc.with_changes(regulator=dataclasses.replace(sc.regulator, q_pos=2 * sc.regulator.q_pos)),
        sc.with_changes(duration=sc.duration + 1.0),
        sc.with_changes(obstacles=(*sc.obstacles, *moved.obstacles)),
    ]
    assert all(_group_key(_packed(o, True)) != key for o in others)
    assert _group_key(_packed(sc, False)) != key


def _reduced(ee, cab, T, k_end):
    """An outcome row of a run whose samples ``0 … k_end`` had these clearances and tensions,
    folded in one at a time as the loop does (the last sample's pose: its index, 1, … 5)."""
    ext = extremes_buffers()
    reset_extremes(ext)
    for k in range(k_end + 1):
        note_sample(ext, k, T[k], ee[k], cab[k])
    out = core_batch.outcome_buffers(1)
    core_batch.reduce_run(ext, k_end + np.arange(6.0), k_end, out, 0)
    return out


def test_the_reduction_names_the_first_contact_as_the_summary_does():
    # 4 samples, 2 obstacles, 3 cables, worked by hand: the first contact is at sample 2,
    # where the end-effector is clear and the least cable clearance is obstacle 2, cable 3
    ee = np.array([[0.3, 0.2], [0.2, 0.1], [0.1, 0.05], [-0.2, 0.3]])
    cab = np.full((4, 2, 3), 0.5)
    cab[2, 1, 2] = -0.01
    cab[2, 0, 1] = 0.0  # a touch too, but not the least
    cab[3, 0, 0] = -0.3  # the run's least cable clearance, later
    T = np.full((4, 3), 5.0)
    T[1, 2] = -1.5
    T[3, 0] = -9.0  # after k_end: not counted
    out = _reduced(ee, cab, T, 2)
    assert out.first_collision[0] == 2
    assert (out.collision_obstacle[0], out.collision_cable[0]) == (1, 2)
    assert out.min_ee_clearance[0] == 0.05 and out.min_cable_clearance[0] == -0.01
    assert out.min_tension[0] == -1.5
    assert out.final_pose[0].tolist() == [2.0, 3.0, 4.0, 5.0, 6.0, 7.0]
    # the end-effector touching first wins over a cable at the same sample
    ee[2, 0] = -0.001
    out = _reduced(ee, cab, T, 3)
    assert (out.first_collision[0], out.collision_obstacle[0], out.collision_cable[0]) == (2, 0, -1)
    assert out.min_cable_clearance[0] == -0.3 and out.min_tension[0] == -9.0


def test_no_valid_sample_leaves_the_row_empty():
    out = _reduced(np.ones((2, 1)), np.ones((2, 1, 6)), np.ones((2, 6)), -1)
    assert out.k_end[0] == -1 and np.isnan(out.final_pose[0]).all()
    assert out.first_collision[0] == -1


def test_a_ring_of_logs_keeps_the_last_samples_and_the_same_run(campaign_cases):
    # logs shorter than the run hold its last samples, row k % rows; the run itself and its
    # extremes are the same as with whole logs
    sc = camp.case_scenario(campaign_cases[0]).with_changes(duration=0.2)
    ci = sc.core_inputs(True)
    args = (sc.start, np.zeros(6), ci.plant, ci.model_hat, ci.dist, sc.goal, ci.K, ci.obstacles,
            ci.avoid, ci.loop)  # fmt: skip
    n, m = 6, 1
    whole, ring = log_buffers(ci.loop.n_steps + 1, n, m), log_buffers(7, n, m)
    e_whole, e_ring = extremes_buffers(), extremes_buffers()
    assert run_closed_loop_into(*args, whole, e_whole) == run_closed_loop_into(*args, ring, e_ring)
    k_end = ci.loop.n_steps
    for k in range(k_end - 6, k_end + 1):
        assert np.array_equal(ring.X[k % 7], whole.X[k])
        assert np.array_equal(ring.T[k % 7], whole.T[k])
    assert all(np.array_equal(a, b) for a, b in zip(e_ring, e_whole, strict=True))
    assert e_whole.min_tension[0] == whole.T.min()
    assert e_whole.min_cable_clearance[0] == whole.cable_clearance.min()


@given(poses(), rates())
def test_the_jacobian_does_not_depend_on_skipping_the_bias(icasbot, X, Xd):
    a, b = icasbot.anchors, icasbot.attachments
    full, lean = cable_state_buffers(6), cable_state_buffers(6)
    cable_state_into(X, Xd, a, b, full, True)
    lean.bias[:] = 7.0
    cable_state_into(X, Xd, a, b, lean, False)
    for f in ("q", "S", "R", "P", "Pd"):
        assert np.array_equal(getattr(full, f), getattr(lean, f)), f
    assert (lean.bias == 7.0).all()  # left as it was


def _nrt_balance(run):
    """numba's allocations and frees (memory blocks and meminfos) over ``run()``, collected."""
    _nrt_python.memsys_enable_stats()
    try:
        before = rtsys.get_allocation_stats()
        run()
        gc.collect()
        after = rtsys.get_allocation_stats()
    finally:
        _nrt_python.memsys_disable_stats()
    return [b - a for a, b in zip(before, after, strict=True)]


def test_the_loop_without_reference_counting_frees_all_it_allocates():
    # closed_loop_steps is compiled without numba's reference counting; an array returned
    # into it by a function that allocates would never be freed, and one it handed back to
    # counted code would be freed twice. Every law, and the 8-cable active-set QP (the one
    # callee that allocates inside the loop), run here; numba must free all it allocated.
    moving = cr.load_scenario("sec33-moving").with_changes(duration=1.5)
    # 0.6 s: the paper law's cable term runs this case away at 0.63 s (status diverged)
    cable = cr.load_scenario("sec32-cable").with_changes(duration=0.6)
    scs = [
        cable.with_changes(avoidance=dataclasses.replace(cable.avoidance, law="paper")),
        moving,
        moving.with_changes(avoidance=dataclasses.replace(moving.avoidance, law="cbf")),
        cr.load_scenario("cogiro-regulation").with_changes(duration=0.5),
    ]
    simulate_batch(scs)  # compile, or load the cache
    alloc, free, mi_alloc, mi_free = _nrt_balance(lambda: simulate_batch(scs))
    assert alloc > 1000  # the QP's work arrays, at every control step (474 without it)
    assert (alloc, mi_alloc) == (free, mi_free)
    assert all(r["ok"] for r in simulate_batch(scs))
    # and the laws act: the paper law shifts a cable's set point (Eq. 13-16), the others guard
    assert simulate(scs[0], warn=False).summary["obstacles"]["cable_avoidance_time"] > 0.0
    for sc in scs[1:3]:
        s = simulate(sc, warn=False).summary["obstacles"]
        assert s["ee_avoidance_time"] + s["cable_avoidance_time"] > 0.0


def _core_inputs(sc):
    """Everything ``simulate`` hands the compiled core for ``sc`` (``Scenario.core_inputs``,
    which ``simulate`` and the batch call, and ``Scenario.digital_inputs``, which the digital
    loop adds)."""
    inputs = [*sc.core_inputs(True), sc.start, sc.goal]
    if sc.digital is not None:
        inputs += [*sc.digital_inputs()]
    return inputs


@pytest.mark.parametrize("name", ["sec41-optimized", "sec33-moving", "sec5-obstacle"])
def test_a_pickled_scenario_hands_the_core_the_same_types(name):
    # a worker process gets its scenario by pickle; numba compiles a function once per
    # argument type, and a read-only array is another type than a writable one: the robot's
    # frozen arrays came back writable, and each worker compiled the whole loop again (from
    # an empty cache, after a first simulate, the CLI's DLCC gain search took 221 s; 5.5 s
    # once the workers found the main process's compiled loop in the cache)
    import pickle

    from numba import typeof

    sc = cr.load_scenario(name)
    there = pickle.loads(pickle.dumps(sc))
    assert [typeof(x) for x in _core_inputs(there)] == [typeof(x) for x in _core_inputs(sc)]
    assert not sc.robot.anchors.flags.writeable and not there.robot.anchors.flags.writeable
