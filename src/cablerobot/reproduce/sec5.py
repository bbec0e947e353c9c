"""Section 5: the experiment, as experiment-like runs of the digital two-rate loop.

The paper gives figures, not numbers, for its experiment: every row here states the paper's
qualitative claim, the number that decides it and the rule, and compares the experiment-like
run (:mod:`cablerobot.core.digital_loop`: 0.1 s outer loop on camera and lasers, 0.01 s motor
loop on encoders, Table VI DC motors by PWM, elastic cables, gear backlash) with the continuous
run of the same scenario.
"""

from dataclasses import replace

import numpy as np

from .. import plots
from ..scenario_file import load_scenario
from ..simulation import simulate
from .replay import replay_html
from .verdicts import Case, compare, rounded

#: noise seeds of the band drawn around the experiment-like run
SEEDS = range(20)


def _continuous(sc):
    return sc.with_changes(digital=None, sensors=None, hardware=None)


def _time_to(r, goal, start, share):
    """First time the position has covered ``share`` of the way from start to goal [s]."""
    d = np.linalg.norm(r.X[:, :3] - start[:3], axis=1) / np.linalg.norm(goal[:3] - start[:3])
    k = np.flatnonzero(d >= share)
    return float(r.t[k[0]]) if k.size else float("nan")


def _vibration(r, ref):
    """RMS [N] of the load cells' deviation from the continuous run's tensions, after 1 s."""
    k = r.t >= 1.0
    meas = r.digital["T_meas"] if r.digital else r.tensions
    return float(np.sqrt(np.mean((meas[k] - ref.tensions[k]) ** 2)))


def _regulation(c, out):
    sc = load_scenario("sec5-regulation")
    exp = simulate(sc, warn=False)
    sim = simulate(_continuous(sc), warn=False)
    travel = float(np.linalg.norm(sc.goal[:3] - sc.start[:3]))
    rms = float(np.sqrt(np.mean(np.sum((exp.X[:, :3] - sim.X[:, :3]) ** 2, axis=1))))
    c.rows.append(
        compare(
            "final position error, experiment-like / continuous",
            None,
            rounded(
                [exp.summary["final_position_error_norm"], sim.summary["final_position_error_norm"]]
            ),
            "m",
            note="the paper gives no number; the continuous run's offset is the Section 3.1 "
            "payload sag of the controller's 1 kg model, which the encoder loop stiffens",
        )
    )
    c.rows.append(
        compare(
            "experiment-like path follows the simulated one ('good compatibility', Fig. 16)",
            True,
            round(rms, 4),
            "m",
            ok=rms < 0.1 * travel,
            tolerance=f"RMS position difference < 10 % of the {travel:.3f} m travel",
            headline=True,
        )
    )
    lag = _time_to(exp, sc.goal, sc.start, 0.5) - _time_to(sim, sc.goal, sc.start, 0.5)
    saturated = exp.summary["digital"]["duty_saturated_share"]
    c.rows.append(
        compare(
            "the experiment lags the simulation (Fig. 16–17: friction and motor inertia)",
            True,
            round(lag, 3),
            "s",
            ok=lag > 0,
            tolerance="half-way time later in the experiment-like run",
            headline=True,
            note=f"duty at ±1 (PWM saturated) {100 * saturated:.1f} % of the samples: "
            "Table VI's 15.7 rad/s no-load speed caps the Table I gains",
        )
    )
    T0, T1 = exp.digital["T_meas"][:100].mean(), exp.digital["T_meas"][-1000:].mean()
    c.rows.append(
        compare(
            "load cells rise during the upward motion (Fig. 17)",
            True,
            rounded([T0, T1], 3),
            "N",
            ok=T1 > T0,
            tolerance="mean load-cell reading higher at the end than at the start",
            headline=True,
        )
    )
    w = np.abs(exp.omega).max(axis=1)
    c.rows.append(
        compare(
            "motor speeds decay exponentially (Fig. 17)",
            True,
            round(float(w[exp.t >= 5.0].max() / w.max()), 4),
            "",
            ok=w[exp.t >= 5.0].max() < 0.1 * w.max(),
            tolerance="largest drum speed after 5 s < 10 % of the run's peak",
            headline=True,
        )
    )
    # the named causes of the vibration around the simulated mean: switch each off in turn
    base = _vibration(exp, sim)
    quiet = replace(sc.sensors, camera_noise=0.0, yaw_noise=0.0, laser_noise=0.0,
                    tilt_noise=0.0, load_cell_noise=0.0)  # fmt: skip
    causes = {
        "sensor noise": sc.with_changes(sensors=quiet),
        "elastic cables": sc.with_changes(hardware=replace(sc.hardware, cables="rigid")),
        "gear backlash": sc.with_changes(hardware=replace(sc.hardware, backlash=0.0)),
    }
    parts = []
    for name, variant in causes.items():
        v = _vibration(simulate(variant, warn=False), sim)
        parts.append(f"without {name} {v:.3f} N")
    c.rows.append(
        compare(
            "load cells vibrate around the simulated mean (Fig. 17)",
            True,
            round(base, 3),
            "N",
            ok=base > 0.05,
            tolerance="RMS of load cell − continuous tension after 1 s > 0.05 N",
            headline=True,
            note="; ".join(parts),
        )
    )
    band = [simulate(sc.with_changes(sensors=replace(sc.sensors, seed=s)), warn=False)
            for s in SEEDS]  # fmt: skip
    finals = np.array([b.summary["final_position_error_norm"] for b in band])
    c.rows.append(
        compare(
            f"final error over {len(SEEDS)} noise seeds (min / median / max)",
            None,
            rounded([finals.min(), np.median(finals), finals.max()]),
            "m",
            note="every seed converges" if finals.max() < 0.01 else "",
        )
    )
    plots.plot_pose(
        [("continuous simulation", sim), ("experiment-like, seed 0", exp)],
        out / "fig16_sec5_pose.png", goal=sc.goal, band=band,
        title="Section 5.1: pose, continuous against experiment-like (paper Fig. 16)",
    )  # fmt: skip
    plots.plot_tensions_speeds(
        [("continuous", sim), ("experiment-like", exp)], out / "fig17_sec5_tensions_speeds.png",
        title="Section 5.1: load cells and motor speeds (paper Fig. 17)",
    )  # fmt: skip
    c.figures += [
        ("Fig. 16: pose, continuous vs experiment-like, band over 20 seeds", "fig16_sec5_pose.png"),
        ("Fig. 17: load cells and drum speeds", "fig17_sec5_tensions_speeds.png"),
    ]


def _obstacle(c, out):
    sc = load_scenario("sec5-obstacle")
    exp = simulate(sc, warn=False)
    exp_off = simulate(sc, avoidance=False, warn=False)
    sim = simulate(_continuous(sc), warn=False)
    on = exp.summary["obstacles"]["min_clearance"]
    off = exp_off.summary["obstacles"]["min_clearance"]
    on_sim = sim.summary["obstacles"]["min_clearance"]
    c.rows.append(
        compare(
            "obstacle bypassed in the experiment (Fig. 18–19)",
            True,
            rounded([off, on]),
            "m",
            ok=off < 0 < on,
            tolerance="without avoidance the sphere is struck (< 0), with it cleared (> 0)",
            headline=True,
            note=f"continuous run with avoidance {on_sim:+.4f} m",
        )
    )
    act = [r.summary["obstacles"]["ee_avoidance_time"] for r in (sim, exp)]
    c.rows.append(
        compare(
            "time the end-effector avoidance acted, continuous / experiment-like",
            None,
            rounded(act, 3),
            "s",
            note="the paper shows a small peak of the tensions and motor speeds during the bypass, "
            "later in the experiment (Fig. 20); here the obstacle lies within RR from the start, "
            "so the avoidance acts from t = 0 in both runs and no delay of a peak can be read",
        )
    )
    plots.plot_paths_3d(
        [("experiment-like, avoidance", exp), ("experiment-like, no avoidance", exp_off),
         ("continuous, avoidance", sim)], out / "fig18_sec5_paths_obstacle.png", sc,
        title="Section 5.2: paths past the obstacle (paper Fig. 18-19)",
    )  # fmt: skip
    plots.plot_tensions_speeds(
        [("continuous", sim), ("experiment-like", exp)], out / "fig20_sec5_obstacle.png",
        title="Section 5.2: load cells and motor speeds with the obstacle (paper Fig. 20)",
    )  # fmt: skip
    c.replays.append(replay_html(sc, exp, "replay-sec5-obstacle",
                                 title="Section 5.2, experiment-like run"))  # fmt: skip
    c.figures += [
        ("Fig. 18–19: paths past the obstacle", "fig18_sec5_paths_obstacle.png"),
        ("Fig. 20: load cells and drum speeds with the obstacle", "fig20_sec5_obstacle.png"),
    ]


def case_sec5(out):
    c = Case(
        "sec5",
        "Section 5 — experiment-like verification (Table VI, Eq. (24)–(25))",
        "Digital two-rate loop: feedback linearization + LQR (+ avoidance) every 0.1 s on "
        "camera and laser readings (noise 1 mm / 0.5 mm / 2 mrad, 0.1 s sampling, velocity by "
        "filtered differences), a PD motor loop every 0.01 s on 600-count encoders, Table VI "
        "gear motors (12 V, 150 rpm, 1.7 N·m, read as the ideal DC line k = V/ω_n, "
        "R = kV/τ_s) by PWM, elastic cables (EA = 10 kN), 0.01 rad gear backlash; Eq. (24) with "
        "0.8 kg and Table I gains; the controller's model a 1 kg end-effector plus the payload. "
        "The paper reports figures only: each row states the claim, the deciding number and "
        "its rule. Beside each, the continuous run of the same scenario.",
    )
    _regulation(c, out)
    _obstacle(c, out)
    return c
