"""Animated GIFs of a run for the report."""

from pathlib import Path

import numpy as np

from .. import plots


def animate(scenario, result, path, t_end=None, frames=40):
    """Animated GIF of the 3-D motion with cables, obstacles and safety spheres (whole run by
    default, or up to ``t_end`` [s])."""
    from matplotlib import animation
    from matplotlib import pyplot as plt

    from ..core.rotation import rotation_matrix

    fig = plt.figure(figsize=(5.5, 5))
    ax = fig.add_subplot(projection="3d")
    dt = result.t[1] - result.t[0]
    last = len(result.t) - 1 if t_end is None else min(len(result.t) - 1, round(t_end / dt))
    ks = np.linspace(0, last, frames).astype(int)
    pts = np.vstack([scenario.robot.anchors, result.X[:, :3]])
    RR = scenario.avoidance.safety_radius if scenario.avoidance else None

    def draw(k):
        ax.cla()
        X = result.X[k]
        R = rotation_matrix(X[3:6])
        for a, b in zip(scenario.robot.anchors, scenario.robot.attachments, strict=True):
            ax.plot(*np.c_[a, X[:3] + R @ b], color="gray", lw=0.8)
        ax.plot(*result.X[: k + 1, :3].T, color="tab:blue")
        plots._sphere(ax, X[:3], scenario.robot.ee_radius, "tab:blue", 0.2)
        for ob in scenario.obstacles:
            c = ob.center(result.t[k])
            plots._sphere(ax, c, ob.radius, "red", 0.9)
            if RR:
                plots._sphere(ax, c, RR, "orange", 0.07)
        plots._set_equal(ax, pts, scenario.robot.gravity)
        ax.set_title(f"{scenario.name}: t = {result.t[k]:.2f} s (blue: end-effector sphere and "
                     "path; red: obstacles; orange: safety spheres)", fontsize=8)  # fmt: skip

    anim = animation.FuncAnimation(fig, lambda i: draw(ks[i]), frames=len(ks))
    anim.save(path, writer=animation.PillowWriter(fps=10))
    plt.close(fig)
    return Path(path).name
