"""Mutation check: plant hand-written bugs in a copy of the project, one at a time, and run the
tests that should catch each.

Each mutant is a plausible bug (a sign, a dropped term, a wrong index, a one-sided check, a
wrong end of a bracket) in one line of the compiled core or of the layer that reports its
results. The copy gets its own numba cache, so every mutant is compiled afresh (a stale cache
would hide it). A mutant is *killed* when its tests fail; one that survives names a test that is
missing. Before the mutants, the unmutated copy must pass the same tests.

Usage::

    python tools/mutation_check.py                 # all mutants, report to stdout
    python tools/mutation_check.py --report FILE   # also write the Markdown table
    python tools/mutation_check.py --only core/kinematics.py,dlcc.py --jobs 2

A full run compiles the core once per mutant: about an hour on two cores.
"""

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Mutant:
    """One planted bug: in ``module`` (below ``src/cablerobot``), ``old`` becomes ``new``."""

    module: str
    old: str
    new: str
    what: str
    tests: tuple
    named: str = ""  # the mutant class of the issue that asked for this check, if any


# fmt: off
T_ROT = ("tests/test_rotation.py", "tests/test_kinematics.py")
T_KIN = ("tests/test_kinematics.py",)
T_DYN = ("tests/test_dynamics.py",)
T_CTL = ("tests/test_control.py", "tests/test_regulator.py")
T_TD = ("tests/test_tension_distribution.py", "tests/test_redundant.py")
T_SCENE = ("tests/test_scene.py", "tests/test_avoidance.py")
T_AVP = ("tests/test_avoidance_paper.py", "tests/test_avoidance.py")
T_AVG = ("tests/test_avoidance_guarded.py", "tests/test_avoidance.py", "tests/test_smoothness.py")
T_SIM = ("tests/test_simulation.py", "tests/test_dynamics.py")
T_DIG = ("tests/test_digital.py",)
T_DLCC = ("tests/test_dlcc.py",)
T_CBF = ("tests/test_avoidance_cbf.py",)
T_PEN = ("tests/test_penalty_rows.py",)
T_BOX = ("tests/test_bounded_lsq.py",)
T_REF = ("tests/test_refuge.py",)
T_ESC = ("tests/test_escape.py",)

MUTANTS = (
    # rotation
    Mutant("core/rotation.py", "R[0, 1] = cph * sth * sps - sph * cps",
           "R[0, 1] = cph * sth * sps + sph * cps", "rotation matrix: sign of one term", T_ROT),
    Mutant("core/rotation.py", "P[0, 2] = -sth", "P[0, 2] = sth",
           "Euler-rate matrix P: sign of -sin θ", T_ROT),
    Mutant("core/rotation.py", "P[2, 2] = cps * cth", "P[2, 2] = cps",
           "Euler-rate matrix P: a dropped cos θ", T_ROT),
    # kinematics
    Mutant("core/kinematics.py", "l0 = X[0] + rb0 - anchors[i, 0]",
           "l0 = X[0] - rb0 - anchors[i, 0]", "cable vector: attachment subtracted", T_KIN),
    Mutant("core/kinematics.py", "S[i, 3 + k] = c0 * P[0, k] + c1 * P[1, k] + c2 * P[2, k]",
           "S[i, 3 + k] = c0 * P[k, 0] + c1 * P[k, 1] + c2 * P[k, 2]",
           "Jacobian: P transposed", T_KIN),
    Mutant("core/kinematics.py", "c1 = b[2] * ub0 - b[0] * ub2", "c1 = b[0] * ub2 - b[2] * ub0",
           "Jacobian: sign of one moment-arm component", T_KIN),
    Mutant("core/kinematics.py", "wrb1 = ww2 * rb0 - ww0 * rb2",
           "wrb1 = ww0 * rb2 - ww2 * rb0", "S_J-dot bias: sign of ω × Rb", T_KIN),
    # dynamics
    Mutant("core/dynamics.py", "g0 = Ia0 + (w1 * Iw2 - w2 * Iw1)", "g0 = Ia0 - (w1 * Iw2 - w2 * Iw1)",
           "Coriolis: sign of the gyroscopic term (first component)", T_DYN),
    Mutant("core/dynamics.py", "C[3 + k] = P[0, k] * g0 + P[1, k] * g1 + P[2, k] * g2",
           "C[3 + k] = P[k, 0] * g0 + P[k, 1] * g1 + P[k, 2] * g2",
           "Coriolis: P instead of Pᵀ", T_DYN),
    Mutant("core/dynamics.py", "gh[k] = -mass * gravity[k]", "gh[k] = mass * gravity[k]",
           "gravity wrench: sign", T_DYN),
    Mutant("core/dynamics.py", "s += inertia[i, k] * P[k, j]", "s += inertia[i, k] * P[j, k]",
           "rotational inertia PᵀIP: P transposed", T_DYN),
    # motors (Eq. 2)
    Mutant("core/motors.py", "return -qd / drum_radius", "return qd / drum_radius",
           "drum speed: sign of β̇ = −q̇/r", T_DYN),
    Mutant("core/motors.py", "return drum_radius * T + drum_inertia * betadd + viscous * betad",
           "return drum_radius * T + drum_inertia * betadd + viscous * betadd",
           "Eq. (2): viscous term on β̈ instead of β̇", T_DYN),
    Mutant("core/motors.py", "return -stall_torque * (1.0 + ratio), stall_torque * (1.0 - ratio)",
           "return -stall_torque * (1.0 + ratio), stall_torque * (1.0 + ratio)",
           "torque envelope: upper line slope", T_DYN),
    # control
    Mutant("core/control.py", "            acc += K[r, 6 + k] * Xd[k]",
           "            acc += K[r, 6 + k] * Xd[k] * 0.5", "Eq. (5): half the rate feedback", T_CTL),
    Mutant("core/control.py", "        wrench[k] = -w[k]", "        wrench[k] = w[k]",
           "Eq. (6): sign of the wrench the tensions balance", T_CTL),
    Mutant("core/motors.py", "        betadd[i] = -(qdd + bias[i]) / drum_radius[i]",
           "        betadd[i] = -qdd / drum_radius[i]", "Eq. (6) torques: S_J-dot term dropped",
           T_CTL + T_DYN),
    # linear algebra and tension distribution
    Mutant("core/linalg.py", "        if abs(M[i, k]) > big:", "        if abs(M[i, k]) > big and False:",
           "solve and LU factors: no pivoting", T_TD + T_CTL),
    Mutant("core/bounded_lsq.py", "return box_lsq(H, x0, lb, np.full(x0.shape[0], np.inf))",
           "return box_lsq(H, x0, lb - 1.0, np.full(x0.shape[0], np.inf))",
           "lower-bounded least squares: bound off by 1", T_BOX + T_TD + T_CTL),
    Mutant("core/bounded_lsq.py", "            if moved:\n                at_min = full\n",
           "            if moved:\n                at_min = False\n",
           "bounded least squares: a full step's round-off taken as a step", T_BOX + T_PEN),
    Mutant("core/tension_distribution.py", "        return x[j] - lb[j]", "        return lb[j] - x[j]",
           "QP: sign of a lower-bound slack", T_TD),
    Mutant("core/tension_distribution.py", "        T[worst] = lb[worst] if T[worst] < lb[worst] else ub[worst]",
           "        T[worst] = ub[worst] if T[worst] < lb[worst] else lb[worst]",
           "closed form: a tension fixed at the wrong limit", T_TD),
    # scene
    Mutant("core/scene.py", "    tc = min(max(t, 0.0), 1.0)", "    tc = max(t, 0.0)",
           "segment distance: no clamp at the far end", T_SCENE),
    Mutant("core/scene.py", "        ee[j] = np.sqrt(e0 * e0 + e1 * e1 + e2 * e2) - r_ee - radius[j]",
           "        ee[j] = np.sqrt(e0 * e0 + e1 * e1 + e2 * e2) - radius[j]",
           "clearance: end-effector radius forgotten", T_SCENE),
    # avoidance
    Mutant("core/avoidance_paper.py", "    return np.sqrt(d_ie / (4.0 * d)) * (1.0 - min(s, 1.0)), max(s, 0.0)",
           "    return np.sqrt(d_ie / (2.0 * d)) * (1.0 - min(s, 1.0)), max(s, 0.0)",
           "Eq. (17): 2 d instead of 4 d", T_AVP),
    Mutant("core/avoidance_guarded.py", "    return axpy(radius / ne, e, center)", "    return axpy(ne / radius, e, center)",
           "set point kept outside: ratio inverted", T_AVG),
    Mutant("core/avoidance_threat.py", "    bound = (SPEED_GAIN * (v_allowed - v_close) - a_b * v_close / v_allowed) / lam",
           "    bound = (SPEED_GAIN * (v_allowed - v_close) + a_b * v_close / v_allowed) / lam",
           "braking bound: sign of the curve's deceleration", T_AVG),
    Mutant("core/avoidance_cbf.py", "    bounds[q] = 2.0 * k * h_dot + k * k * h + curv + s * (extra - d_max)",
           "    bounds[q] = k * h_dot + k * k * h + curv + s * (extra - d_max)",
           "barrier row: k instead of 2k on the clearance rate", T_CBF),
    Mutant("core/avoidance_cbf.py", "    bounds[q] = avoid.barrier_rate * (vbar - sp) - avoid.barrier_accel_error",
           "    bounds[q] = avoid.barrier_rate * (vbar - sp) + avoid.barrier_accel_error",
           "speed row: robustness share added to the bound", T_CBF),
    Mutant("core/penalty_rows.py", "            if ok and not recross(G, y, s, n_rows, crossed):",
           "            if ok:", "penalty passes: the warm start's set taken unchecked", T_PEN),
    Mutant("core/penalty_rows.py", "        if fy <= fx + ARMIJO * slope:", "        if True:",
           "penalty passes: every answer taken (no damping)", T_PEN),
    Mutant("core/give_way.py", "        if T_u[i] + gw.d0[i] < floor:",
           "        if T_u[i] + gw.d0[i] < floor - 1.0:",
           "give-way shortcut: tensions up to 1 N under the floor kept", T_CBF),
    Mutant("core/refuge.py", "                t = 1.0\n                s = min(max((b - c) / a, 0.0), 1.0)",
           "                t = 1.0\n                s = min(max((b + c) / a, 0.0), 1.0)",
           "segment distance: wrong clamp at the second segment's end", T_REF),
    Mutant("core/refuge.py", "        best = min(best, segment_distance(c0, c1, pe) - radius[j] - r_ee)",
           "        best = min(best, segment_distance(c0, c1, pe) - radius[j])",
           "sweep clearance: the end-effector sphere left out", T_REF),
    Mutant("core/refuge.py", "cost = rw.goal_dist[c] + np.sqrt(e0 * e0 + e1 * e1 + e2 * e2)",
           "cost = rw.goal_dist[c]", "refuge choice: the distance from the present position left out",
           T_REF),
    Mutant("core/predicted_way.py", "    s = min(tau, horizon)\n", "    s = 0.0 * min(tau, horizon)\n",
           "predicted way: the obstacles held where they are", T_ESC),
    Mutant("core/predicted_way.py", "            ww.clear0[j, i] = min(ww.clear0[j, i], margin)",
           "            ww.clear0[j, i] = ww.clear0[j, i]",
           "predicted way: a part's clearance now kept, however large (no margin)", T_ESC),
    Mutant("core/escape.py", "    if speed < STALL_SPEED and held_off:",
           "    if speed < STALL_SPEED and not held_off:", "stall: counted at the goal, not off it",
           T_ESC),
    # integrator
    Mutant("core/step.py", "Xd[k] = Xd[k] + w * (a1[k] + 2.0 * a2[k] + 2.0 * a3[k] + a4[k])",
           "Xd[k] = Xd[k] + w * (a1[k] + 2.0 * a2[k] + a3[k] + 2.0 * a4[k])", "RK4: stage weights",
           T_SIM),
    Mutant("core/integrator.py", "    if loop.stop_on_slack and min_of(T) < 0.0:",
           "    if loop.stop_on_slack and min_of(T) < -1.0:", "slack stop only below −1 N", T_SIM,
           "slack detected only below −1 N"),
    Mutant("core/integrator.py",
           "    if loop.stop_on_collision and n_obs > 0 and min(min_of(ce), min_of(cc.reshape(cc.size))) <= 0:",
           "    if loop.stop_on_collision and n_obs > 0 and min_of(ce) <= 0:",
           "collision stop ignores the cables", (*T_SIM, "tests/test_avoidance.py"),
           "stop_on_collision ignoring cables"),
    Mutant("core/integrator.py", "    if abs(pitch) >= PITCH_STOP:", "    if pitch >= PITCH_STOP:",
           "pitch stop checks only +π/2", (*T_SIM, "tests/test_errors.py"),
           "the pitch stop checking only +π/2"),
    Mutant("core/integrator.py", "motor_torques_into(T, betadd, omega, r, J, Cv, tau_log)",
           "motor_torques_into(T, 0.0 * betadd, omega, r, J, Cv, tau_log)",
           "logged torque without the drum inertia", T_SIM, "the drum inertia dropped from the logged torque"),
    # sensors and drive (experiment)
    Mutant("core/sensors.py", "    return np.floor(angle / step) * step", "    return np.round(angle / step) * step",
           "encoder: rounds instead of counting whole steps", T_DIG),
    Mutant("core/sensors.py", "    return weight * (new_value - old_value) / period + (1.0 - weight) * old_rate",
           "    return weight * (new_value - old_value) / period + weight * old_rate",
           "rate filter: wrong weight on the old rate", T_DIG),
    Mutant("core/drive.py", "    return k / hw.resistance[i] * (command * hw.supply_voltage - k * speed)",
           "    return k / hw.resistance[i] * (command * hw.supply_voltage + k * speed)",
           "DC motor: sign of the back-EMF", T_DIG),
    # the layer that reports the core's results
    Mutant("simulation.py", '"min_tension_cable": int(imin[1]) + 1,', '"min_tension_cable": int(imin[1]),',
           "summary names the wrong cable for the minimum tension", ("tests/test_simulation.py",),
           "the wrong cable named for the minimum tension"),
    Mutant("simulation.py", "    neg = T < 0\n", "    neg = T < -1.0\n",
           "summary: slack only below −1 N", ("tests/test_simulation.py",), "slack detected only below −1 N"),
    Mutant("dlcc.py", "    return DLCCResult(lo.payload, hi.violations[0],",
           "    return DLCCResult(hi.payload, hi.violations[0],",
           "DLCC returns the infeasible end of its bracket", T_DLCC,
           "DLCC returning the infeasible end of its bisection bracket"),
)
# fmt: on


def _copy(dst):
    ignore = shutil.ignore_patterns("__pycache__", "*.egg-info", "*.nbi", "*.nbc")
    shutil.copytree(ROOT / "src", dst / "src", ignore=ignore)
    shutil.copytree(ROOT / "tests", dst / "tests", ignore=ignore)
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(ROOT / name, dst / name)


def _run_tests(dst, tests, timeout):
    env = dict(os.environ, PYTHONPATH=str(dst / "src"), NUMBA_CACHE_DIR=str(dst / ".numba"),
               CI="1", MPLBACKEND="Agg")  # fmt: skip
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests]
    t0 = time.perf_counter()
    try:
        r = subprocess.run(cmd, cwd=dst, env=env, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return "timeout", time.perf_counter() - t0, ""
    tail = (r.stdout.strip().splitlines() or [""])[-1]
    return ("passed" if r.returncode == 0 else "failed"), time.perf_counter() - t0, tail


def check(mutant, timeout):
    """Run one mutant in a fresh copy; returns a result dict."""
    with tempfile.TemporaryDirectory(prefix="cablerobot-mutant-") as tmp:
        dst = Path(tmp)
        _copy(dst)
        path = dst / "src" / "cablerobot" / mutant.module
        text = path.read_text()
        if text.count(mutant.old) != 1:
            raise SystemExit(f"{mutant.module}: the mutant's text occurs {text.count(mutant.old)} "
                             f"times, not once: {mutant.old!r}")  # fmt: skip
        path.write_text(text.replace(mutant.old, mutant.new))
        outcome, seconds, tail = _run_tests(dst, mutant.tests, timeout)
    killed = outcome in ("failed", "timeout")
    return {"mutant": mutant, "killed": killed, "outcome": outcome, "seconds": seconds,
            "tail": tail}  # fmt: skip


def baseline(tests, timeout):
    """The unmutated copy must pass every test the mutants use."""
    with tempfile.TemporaryDirectory(prefix="cablerobot-baseline-") as tmp:
        dst = Path(tmp)
        _copy(dst)
        return _run_tests(dst, tests, timeout)


def report(results):
    """Markdown table and the kill ratios."""
    lines = ["| module | mutant | tests | outcome |", "| --- | --- | --- | --- |"]
    for r in results:
        m = r["mutant"]
        tests = ", ".join(Path(t).stem for t in m.tests)
        lines.append(f"| `{m.module}` | {m.what} | {tests} | "
                     f"{'killed' if r['killed'] else '**survived**'} |")  # fmt: skip
    core = [r for r in results if r["mutant"].module.startswith("core/")]
    named = [r for r in results if r["mutant"].named]
    k = lambda rs: sum(r["killed"] for r in rs)  # noqa: E731
    lines += ["", f"Killed {k(results)} of {len(results)} mutants; in the compiled core "
              f"{k(core)} of {len(core)} ({100 * k(core) / max(len(core), 1):.0f} %); of the "
              f"issue's named classes {k(named)} of {len(named)}."]  # fmt: skip
    return "\n".join(lines)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--report", help="write the Markdown table to this file")
    p.add_argument("--only", help="comma-separated modules (below src/cablerobot) to mutate")
    p.add_argument("--jobs", type=int, default=1, help="mutants checked at once")
    p.add_argument("--timeout", type=float, default=1200.0, help="seconds per mutant")
    args = p.parse_args(argv)
    mutants = [m for m in MUTANTS if not args.only or m.module in args.only.split(",")]
    tests = sorted({t for m in mutants for t in m.tests})
    outcome, seconds, tail = baseline(tests, args.timeout)
    print(f"baseline: {outcome} in {seconds:.0f} s ({tail})", flush=True)
    if outcome != "passed":
        raise SystemExit("the unmutated copy fails its tests: no mutant can be judged")
    results = []
    with ThreadPoolExecutor(max_workers=max(args.jobs, 1)) as pool:
        for r in pool.map(lambda m: check(m, args.timeout), mutants):
            m = r["mutant"]
            print(f"{'killed  ' if r['killed'] else 'SURVIVED'} {r['seconds']:6.0f} s  "
                  f"{m.module}: {m.what}  [{r['tail']}]", flush=True)  # fmt: skip
            results.append(r)
    text = report(results)
    print(text)
    if args.report:
        Path(args.report).write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
