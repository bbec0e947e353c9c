"""Figures of the paper's kinds, drawn with matplotlib's non-interactive backend.

Each function takes labelled results, draws one figure and writes it to ``path`` (PNG).
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

_POSE_LABELS = ("x [m]", "y [m]", "z [m]", "ψ [rad]", "θ [rad]", "φ [rad]")


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_pose(runs, path, goal=None, title="Pose against time"):
    """Pose against time for each labelled run (paper Fig. 4 left).

    Parameters
    ----------
    runs : sequence of (str, Result)
    path : path-like
    goal : array_like, shape (6,), optional
        Drawn as dashed lines.
    """
    fig, axes = plt.subplots(2, 3, figsize=(11, 5.5), sharex=True)
    for ax, j in zip(axes.flat, range(6), strict=True):
        for label, r in runs:
            ax.plot(r.t, r.X[:, j], label=label)
        if goal is not None:
            ax.axhline(goal[j], color="k", ls="--", lw=0.8, label="goal")
        ax.set_ylabel(_POSE_LABELS[j])
        ax.grid(alpha=0.3)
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
    for ax in (a1, a2):
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title)
    return _save(fig, path)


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
        ax.set_title(label, fontsize=10)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("τ [N·m]")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, ncol=2)
    fig.suptitle(title + ("" if robot is None else " — dotted: upper envelope τ_s(1 − β̇/ω_n)"))
    return _save(fig, path)
