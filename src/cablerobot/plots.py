"""Figures of the paper's kinds.

Each function takes labelled results and draws one figure: written to ``path`` (PNG, or the
format its suffix names; atomically, so an interrupted run never leaves a truncated image) and
closed, or, with ``path=None``, returned open as a :class:`matplotlib.figure.Figure`. The module
leaves matplotlib's backend as it finds it (a notebook keeps its own); the command line
chooses the non-interactive one.
"""

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from .output import write_atomic

_POSE_LABELS = ("x [m]", "y [m]", "z [m]", "ψ [rad]", "θ [rad]", "φ [rad]")


def _finish_time_panels(fig, axes, title, path):
    """Label, grid and legend panels against time, title the figure and save it."""
    for ax in axes:
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title)
    return _save(fig, path)


def _save(fig, path, tight=True):
    """Write ``fig`` to ``path`` atomically and close it, or, for ``path=None``, return it.

    Returns
    -------
    pathlib.Path or matplotlib.figure.Figure
        ``path`` when a file was written, else the open figure (for a notebook or further
        drawing; the caller closes it).
    """
    if tight:
        fig.tight_layout()
    if path is None:
        return fig
    fmt = Path(path).suffix.lstrip(".") or "png"
    try:
        write_atomic(path, lambda tmp: fig.savefig(tmp, dpi=110, format=fmt))
    finally:
        plt.close(fig)
    return path


def _min_span(ax, values, span):
    """Keep an axis from autoscaling rounding noise: at least ``span`` tall around the data."""
    lo, hi = float(np.nanmin(values)), float(np.nanmax(values))
    if hi - lo < span:
        mid = 0.5 * (lo + hi)
        ax.set_ylim(mid - span / 2, mid + span / 2)


def plot_pose(runs, path, goal=None, title="Pose against time", marks=(), band=()):
    """Pose against time for each labelled run (paper Fig. 4 left).

    Parameters
    ----------
    runs : sequence of (str, Result)
    path : path-like
    goal : array_like, shape (6,), optional
        Drawn as dashed lines.
    marks : sequence of (int, float, float, str)
        ``(coordinate, t, value, label)`` points to draw, such as the paper's printed values.
    band : sequence of Result
        Runs (noise seeds, say) whose min–max envelope is shaded behind the labelled runs.
    """
    fig, axes = plt.subplots(2, 3, figsize=(11, 5.5), sharex=True)
    for ax, j in zip(axes.flat, range(6), strict=True):
        if band:
            lo = np.min([b.X[:, j] for b in band], axis=0)
            hi = np.max([b.X[:, j] for b in band], axis=0)
            ax.fill_between(band[0].t, lo, hi, color="tab:orange", alpha=0.25,
                            label=f"{len(band)} noise seeds")  # fmt: skip
        for label, r in runs:
            ax.plot(r.t, r.X[:, j], label=label)
        if goal is not None:
            ax.axhline(goal[j], color="k", ls="--", lw=0.8, label="goal")
        for jj, t, value, text in marks:
            if jj == j:
                ax.plot(t, value, "r*", ms=10, label=text)
                ax.legend(fontsize=7)
        ax.set_ylabel(_POSE_LABELS[j])
        ax.grid(alpha=0.3)
        _min_span(ax, np.concatenate([r.X[:, j] for _, r in runs]), 1e-3 if j < 3 else 1e-2)
    for ax in axes[1]:
        ax.set_xlabel("t [s]")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(title)
    return _save(fig, path)


def plot_speed_accel(runs, path, title="End-effector velocity and acceleration (paper Fig. 5)"):
    """Norms of translational velocity and acceleration against time (paper Fig. 5)."""
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8))
    for label, r in runs:
        a1.plot(r.t, np.linalg.norm(r.Xd[:, :3], axis=1), label=label)
        a2.plot(r.t, np.linalg.norm(r.Xdd[:, :3], axis=1), label=label)
    a1.set_ylabel("‖ṗ‖ [m/s]")
    a2.set_ylabel("‖p̈‖ [m/s²]")
    return _finish_time_panels(fig, (a1, a2), title, path)


def plot_torques(runs, path, robot=None, title="Motor torques (paper Fig. 4 right)", t_max=None):
    """Motor torques against time, one panel per run; with ``robot``, the motor envelopes.

    The envelope drawn is the bound in each motor's own direction of torque
    (see :func:`cablerobot.simulation.torque_share`).
    """
    fig, axes = plt.subplots(1, len(runs), figsize=(5.2 * len(runs), 3.8), squeeze=False)
    for ax, (label, r) in zip(axes[0], runs, strict=True):
        n = r.torques.shape[1]
        colors = plt.cm.tab10(np.arange(n))
        sel = slice(None) if t_max is None else r.t <= t_max
        for i in range(n):
            ax.plot(r.t[sel], r.torques[sel, i], color=colors[i], label=f"τ{i + 1}")
            if robot is not None:
                _, hi = robot.torque_envelope(r.omega[sel])
                ax.plot(r.t[sel], hi[:, i], color=colors[i], ls=":", lw=0.8)
        # the envelope may leave the torques' range by far at high drum speeds: keep the torques
        top = 1.3 * max(float(np.abs(r.torques[sel]).max()), 1e-6)
        ax.set_ylim(-top, top)
        ax.set_title(label, fontsize=10)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("τ [N·m]")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, ncol=2)
    fig.suptitle(title + ("" if robot is None else " — dotted: upper envelope τ_s(1 − β̇/ω_n)"))
    return _save(fig, path)


def _sphere(ax, center, radius, color, alpha):
    u, v = np.mgrid[0 : 2 * np.pi : 24j, 0 : np.pi : 12j]
    ax.plot_surface(
        center[0] + radius * np.cos(u) * np.sin(v),
        center[1] + radius * np.sin(u) * np.sin(v),
        center[2] + radius * np.cos(v),
        color=color, alpha=alpha, linewidth=0,
    )  # fmt: skip


def _set_equal(ax, pts, gravity=(0.0, 0.0, 9.81)):
    """Equal axes around ``pts``, with the robot's gravity pointing down the page."""
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    c, r = (lo + hi) / 2, (hi - lo).max() / 2
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    if gravity[2] > 0:  # z down (the paper's frame): flip the axis so that down is down
        ax.set_zlim(c[2] + r, c[2] - r)
    else:
        ax.set_zlim(c[2] - r, c[2] + r)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m] (down)" if gravity[2] > 0 else "z [m]")


def plot_paths_3d(runs, path, scenario, instants=(0.0, 0.5, 1.0), title="Paths (paper Fig. 6, 8)"):
    """End-effector paths in 3-D with obstacles, safety spheres and cables at chosen instants.

    Parameters
    ----------
    runs : sequence of (str, Result)
    scenario : Scenario
        For the robot's anchors and the obstacles.
    instants : sequence of float
        Times [s] at which the cables of the first run are drawn.
    """
    from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers the projection)

    from .core.rotation import rotation_matrix

    fig = plt.figure(figsize=(7.5, 6.5))
    ax = fig.add_subplot(projection="3d")
    pts = [scenario.robot.anchors]
    for label, r in runs:
        ax.plot(r.X[:, 0], r.X[:, 1], r.X[:, 2], label=label)
        pts.append(r.X[:, :3])
    RR = scenario.avoidance.safety_radius if scenario.avoidance else None
    label0, r0 = runs[0]
    for j, ob in enumerate(scenario.obstacles):
        tc = min(instants[-1], r0.t[-1])
        c = ob.center(tc)
        _sphere(ax, c, ob.radius, "red", 0.8)
        if RR:
            _sphere(ax, c, RR, "orange", 0.08)
        if np.any(ob.velocity) or len(ob.times) > 1:
            track = np.array([ob.center(t) for t in np.linspace(0, r0.t[-1], 50)])
            ax.plot(*track.T, "r:", lw=1, label=f"obstacle {j + 1} path" if j == 0 else None)
    for ti in instants:
        k = min(round(ti / (r0.t[1] - r0.t[0])), len(r0.t) - 1) if len(r0.t) > 1 else 0
        X = r0.X[k]
        R = rotation_matrix(X[3:6])
        for a, b in zip(scenario.robot.anchors, scenario.robot.attachments, strict=True):
            tip = X[:3] + R @ b
            ax.plot(*np.c_[a, tip], color="gray", lw=0.7)
        _sphere(ax, X[:3], scenario.robot.ee_radius, "tab:blue", 0.15)
    ax.scatter(*scenario.goal[:3], color="k", marker="x", label="goal")
    _set_equal(ax, np.vstack(pts), scenario.robot.gravity)
    ax.legend(fontsize=8, loc="upper left")
    ax.set_title(f"{title}; cables of '{label0}' at t = {', '.join(f'{t:g}' for t in instants)} s",
                 fontsize=9)  # fmt: skip
    return _save(fig, path)


def plot_clearance(runs, path, title="Clearance to the obstacles (paper Fig. 9 left)"):
    """Smallest clearance of the end-effector sphere and of any cable, against time."""
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8), sharey=True)
    for label, r in runs:
        for ax, c in ((a1, r.avoidance["ee_clearance"].min(axis=1)),
                      (a2, r.avoidance["cable_clearance"].min(axis=(1, 2)))):  # fmt: skip
            (line,) = ax.plot(r.t, c, label=f"{label} (min {c.min():+.3f} m)")
            k = int(np.argmin(c))
            ax.plot(r.t[k], c[k], "o", color=line.get_color(), ms=4)
    for ax, name in ((a1, "end-effector sphere"), (a2, "closest cable")):
        ax.axhline(0, color="k", lw=0.8)
        ax.set_title(name, fontsize=10)
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    a1.set_ylabel("clearance [m]")
    fig.suptitle(title)
    return _save(fig, path)


def plot_torque_envelope(result, robot, path, title="Motor torques and their envelopes"):
    """Each motor's torque against its speed-dependent bounds (paper Fig. 12, 14 left)."""
    n = result.torques.shape[1]
    fig, axes = plt.subplots(2, (n + 1) // 2, figsize=(11, 5.5), sharex=True, squeeze=False)
    lo, hi = robot.torque_envelope(result.omega)
    for i, ax in enumerate(axes.flat):
        if i >= n:
            ax.axis("off")
            continue
        ax.plot(result.t, result.torques[:, i], label=f"τ{i + 1}")
        ax.plot(result.t, hi[:, i], "r--", lw=0.8, label="τ_s(1 − β̇/ω_n)")
        ax.plot(result.t, lo[:, i], "r:", lw=0.8, label="−τ_s(1 + β̇/ω_n)")
        ax.set_ylim(-0.2, 1.2 * float(robot.stall_torque[i]))
        ax.set_title(f"motor {i + 1}", fontsize=9)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    fig.suptitle(title)
    return _save(fig, path)


def plot_error_bound(result, goal, R_e, path, title="Error against its bound (paper Fig. 11, 12)"):
    """Position error norm against time with ``R_e``, and the path with the error sphere."""
    from mpl_toolkits.mplot3d import Axes3D  # noqa: F401

    err = np.linalg.norm(result.X[:, :3] - goal[:3], axis=1)
    fig = plt.figure(figsize=(11, 4.2))
    a1 = fig.add_subplot(1, 2, 1)
    a1.semilogy(result.t, np.maximum(err, 1e-6))
    a1.axhline(R_e, color="r", ls="--", label=f"R_e = {R_e} m")
    a1.set_xlabel("t [s]")
    a1.set_ylabel("‖p − p_f‖ [m]")
    a1.grid(alpha=0.3, which="both")
    a1.legend(fontsize=8)
    a2 = fig.add_subplot(1, 2, 2, projection="3d")
    a2.plot(*result.X[:, :3].T)
    _sphere(a2, goal[:3], R_e, "green", 0.3)
    _set_equal(a2, np.vstack([result.X[:, :3], goal[None, :3]]))
    a2.set_title("path and allowable-error sphere", fontsize=9)
    fig.suptitle(title)
    return _save(fig, path)


def plot_margins(scan, path, title="Constraint margins against the payload"):
    """Each constraint's margin along the coarse DLCC scan (positive: holds)."""
    p = np.array([e.payload for e in scan])
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.6))
    keys = (("torque", "torque: 1 − peak share of envelope"),
            ("accuracy", "accuracy: R_e − final error [m]"),
            ("tension", "tension: minimum [N]"))  # fmt: skip
    for ax, (key, label) in zip(axes, keys, strict=True):
        vals = np.array([e.margins[key] for e in scan], dtype=float)
        vals[~np.isfinite(vals)] = np.nan
        ax.plot(p, vals, "o-")
        ax.axhline(0, color="k", lw=0.8)
        bad = [e.payload for e in scan if not e.feasible]
        for b in bad:
            ax.axvline(b, color="r", alpha=0.15)
        ax.set_xlabel("payload [kg]")
        ax.set_title(label, fontsize=9)
        ax.grid(alpha=0.3)
    fig.suptitle(title + " (red: infeasible payloads)")
    return _save(fig, path)


def plot_workspace(wmap, robot, path, title=None):
    """Wrench-feasible workspace: x–y slices at each grid z, coloured by the tension margin.

    Parameters
    ----------
    wmap : WorkspaceMap
    robot : Robot
    path : path-like
    """
    P = wmap.poses[:, :3]
    zs = np.unique(P[:, 2])
    cols = min(4, zs.size)
    rows = int(np.ceil(zs.size / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols + 1.2, 3.3 * rows), squeeze=False)
    fin = np.isfinite(wmap.margin)
    vmax = float(np.abs(wmap.margin[fin]).max()) if fin.any() else 1.0
    im = None
    for ax, z in zip(axes.flat, zs, strict=False):
        k = np.isclose(P[:, 2], z)
        ok = k & wmap.feasible
        im = ax.scatter(P[ok, 0], P[ok, 1], c=np.clip(wmap.margin[ok], -vmax, vmax), cmap="viridis",
                        vmin=0.0, vmax=vmax, s=36, marker="s")  # fmt: skip
        bad = k & ~wmap.feasible
        ax.scatter(P[bad, 0], P[bad, 1], color="lightgray", s=36, marker="s", label="infeasible")
        ax.scatter(robot.anchors[:, 0], robot.anchors[:, 1], color="k", marker="^", s=20,
                   label="anchors (x, y)")  # fmt: skip
        ax.set_title(f"z = {z:.3f} m", fontsize=9)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_aspect("equal", adjustable="datalim")
    for ax in list(axes.flat)[zs.size :]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=7, loc="best")
    if im is not None:
        fig.colorbar(im, ax=axes, label="tension margin [N]", shrink=0.8)
    fig.suptitle(title or f"{robot.name}: wrench-feasible workspace "
                 f"({wmap.feasible.sum()} of {wmap.feasible.size} poses, payload "
                 f"{wmap.payload:g} kg)")  # fmt: skip
    return _save(fig, path, tight=False)


def plot_workspace_3d(wmap, robot, path):
    """The feasible poses of a workspace map in 3-D, coloured by tension margin, with anchors."""
    fig = plt.figure(figsize=(6.5, 5.5))
    ax = fig.add_subplot(projection="3d")
    P = wmap.poses[:, :3]
    ok = wmap.feasible
    sc = ax.scatter(*P[ok].T, c=wmap.margin[ok], cmap="viridis", s=14)
    ax.scatter(*robot.anchors.T, color="k", marker="^", s=30, label="anchors")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend(fontsize=8)
    fig.colorbar(sc, ax=ax, label="tension margin [N]", shrink=0.7)
    ax.set_title(f"{robot.name}: feasible poses ({ok.sum()} of {ok.size})", fontsize=10)
    return _save(fig, path)


def plot_dlcc_map(starts, values, robot, path, title=None):
    """DLCC of a short move from each start pose: x–y slices at each z (NaN grey)."""
    P = np.asarray(starts)[:, :3]
    v = np.asarray(values, float)
    zs = np.unique(P[:, 2])
    cols = min(4, zs.size)
    rows = int(np.ceil(zs.size / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols + 1.2, 3.3 * rows), squeeze=False)
    fin = np.isfinite(v)
    vmax = float(v[fin].max()) if fin.any() and v[fin].max() > 0 else 1.0
    im = None
    for ax, z in zip(axes.flat, zs, strict=False):
        k = np.isclose(P[:, 2], z)
        ok = k & fin
        im = ax.scatter(P[ok, 0], P[ok, 1], c=v[ok], cmap="magma", vmin=0.0, vmax=vmax, s=40,
                        marker="s")  # fmt: skip
        ax.scatter(P[k & ~fin, 0], P[k & ~fin, 1], color="lightgray", s=40, marker="s")
        ax.set_title(f"z = {z:.3f} m", fontsize=9)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
    for ax in list(axes.flat)[zs.size :]:
        ax.axis("off")
    if im is not None:
        fig.colorbar(im, ax=axes, label="DLCC [kg]", shrink=0.8)
    fig.suptitle(title or f"{robot.name}: DLCC map")
    return _save(fig, path, tight=False)


def plot_tensions_speeds(runs, path, title="Cable tensions and motor speeds"):
    """Cable tensions (load cells where measured) and drum speeds against time, per run."""
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 3.9))
    styles = ("-", "--", ":")
    for (label, r), ls in zip(runs, styles, strict=False):
        T = r.digital["T_meas"] if r.digital else r.tensions
        n = T.shape[1]
        colors = plt.cm.tab10(np.arange(n))
        for i in range(n):
            a1.plot(r.t, T[:, i], ls=ls, color=colors[i], lw=0.8,
                    label=f"{label}" if i == 0 else None)  # fmt: skip
            a2.plot(r.t, r.omega[:, i], ls=ls, color=colors[i], lw=0.8,
                    label=f"{label}" if i == 0 else None)  # fmt: skip
    a1.set_ylabel("tension [N] (load cells: experiment-like)")
    a2.set_ylabel("drum speed β̇ [rad/s]")
    return _finish_time_panels(fig, (a1, a2), title, path)


def plot_clearance_vs_margin(sweeps, path, title="Guarded law: minimum clearance against margin"):
    """Minimum clearance of each case against the guarded law's margin, with the identity line.

    Parameters
    ----------
    sweeps : dict
        Label → (margins [m], minimum clearances [m]).
    """
    fig, ax = plt.subplots(figsize=(5.5, 4))
    top = 0.0
    for label, (m, c) in sweeps.items():
        ax.plot(np.array(m) * 100, np.array(c) * 100, "o-", label=label)
        top = max(top, max(m), max(c))
    ax.plot([0, 100 * top], [0, 100 * top], "k--", lw=0.8, label="clearance = margin")
    ax.axhline(3.0, color="tab:red", lw=0.8, ls=":", label="paper: about 3 cm")
    ax.set_xlabel("margin [cm] (an input of the guarded law)")
    ax.set_ylabel("minimum clearance [cm]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=10)
    return _save(fig, path)
