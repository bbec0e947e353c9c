"""One-panel figures of a :class:`~cablerobot.simulation.Result`, for notebooks and scripts.

Each function draws on the ``ax`` it is given, or on a new :class:`matplotlib.figure.Figure`
made without :mod:`matplotlib.pyplot` (so no backend is chosen or changed, and a notebook shows
the returned figure once), and returns the figure. The paper's multi-panel figures, written to
files, are in :mod:`cablerobot.plots`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from .simulation import Result

_POSITION = ("x", "y", "z")
_ORIENTATION = ("ψ", "θ", "φ")


def _axes(ax: Axes | None) -> Axes:
    if ax is not None:
        return ax
    from matplotlib.figure import Figure

    return Figure(figsize=(7.0, 3.6), layout="constrained").add_subplot()


def _finish(ax: Axes, ylabel: str, title: str | None) -> Figure:
    ax.set_xlabel("t [s]")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    if title:
        ax.set_title(title, fontsize=10)
    return ax.figure


def plot_pose(
    result: Result, ax: Axes | None = None, part: str = "position", goal=None, title=None
) -> Figure:
    """Position [m] (``part="position"``) or Euler angles [rad] (``"orientation"``) against
    time; ``goal`` (a 6-pose) is drawn dashed."""
    if part not in ("position", "orientation"):
        raise ValueError(f"part: 'position' or 'orientation', got {part!r}")
    ax = _axes(ax)
    cols = range(3) if part == "position" else range(3, 6)
    names = _POSITION if part == "position" else _ORIENTATION
    for k, name in zip(cols, names, strict=True):
        (line,) = ax.plot(result.t, result.X[:, k], label=name)
        if goal is not None:
            ax.axhline(float(np.asarray(goal)[k]), color=line.get_color(), ls="--", lw=0.8)
    return _finish(ax, "[m]" if part == "position" else "[rad]", title)


def _per_cable(result: Result, ax: Axes | None, values, label: str, ylabel: str, title):
    ax = _axes(ax)
    for i in range(values.shape[1]):
        ax.plot(result.t, values[:, i], label=f"{label}{i + 1}", lw=1.0)
    return _finish(ax, ylabel, title)


def plot_tensions(
    result: Result, ax: Axes | None = None, commanded: bool = False, title=None
) -> Figure:
    """Plant cable tensions [N] against time (``commanded=True``: the commanded ones)."""
    values = result.tensions_cmd if commanded else result.tensions
    return _per_cable(result, ax, values, "Tcmd" if commanded else "T", "tension [N]", title)


def plot_torques(result: Result, ax: Axes | None = None, title=None) -> Figure:
    """Motor torques [N·m] against time."""
    return _per_cable(result, ax, result.torques, "τ", "torque [N·m]", title)


def plot_clearance(result: Result, ax: Axes | None = None, title=None) -> Figure:
    """Smallest clearance [m] to each obstacle against time: the end-effector sphere's and
    the nearest cable's (solid and dotted); zero (contact) drawn black."""
    if not result.avoidance or result.avoidance["ee_clearance"].shape[1] == 0:
        raise ValueError("plot_clearance: this run has no obstacles")
    ax = _axes(ax)
    ee = result.avoidance["ee_clearance"]
    cab = result.avoidance["cable_clearance"].min(axis=2)
    for j in range(ee.shape[1]):
        (line,) = ax.plot(result.t, ee[:, j], label=f"end-effector, obstacle {j + 1}")
        ax.plot(result.t, cab[:, j], ls=":", color=line.get_color(),
                label=f"cables, obstacle {j + 1}")  # fmt: skip
    ax.axhline(0.0, color="k", lw=0.8)
    return _finish(ax, "clearance [m]", title)
