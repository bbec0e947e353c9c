"""The regulator's predicted way to a pose, and whether it keeps clear of the obstacles.

The escapes of the barrier filter (:mod:`cablerobot.core.escape`) choose via poses by the way
the plain regulator would take to them: its closed loop ``Ẍ = −K [X − X_t; Ẋ]`` (Eq. (5), the
feedback linearization taken as exact and no avoidance term), stepped semi-implicitly for
``PREDICT_TIME`` and checked every ``PREDICT_STEP``. At each check the end-effector sphere and
every cable segment (anchor to the attachment at the predicted pose) are measured against
every obstacle, its centre moved on at its present velocity for up to a horizon. A way is
*clear* where no part comes nearer an obstacle than the lesser of a margin and its clearance at
the way's start, less ``CLEAR_TOLERANCE``: a part already near an obstacle may keep its
clearance but not lose more. It is a prediction, not a guarantee: the barrier filter still
keeps every clearance on the way.

Cost: about 60 µs for a way predicted in full (ICaSbot, three obstacles: 150 checks of 21
clearances); a blocked way stops at its first check that fails.
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from .rotation import _rotation_entries
from .scene import attachment_points_into, segment_distance

#: how far the way is predicted [s], and the spacing of its checks [s]
PREDICT_TIME = 3.0
PREDICT_STEP = 0.02
#: how much nearer than now (or than the margin) a part may come on a clear way [m]
CLEAR_TOLERANCE = 0.002


class WayWork(NamedTuple):
    """Scratch of :func:`way_clear` for ``n`` cables and ``m`` obstacles (:func:`way_work`)."""

    clear0: np.ndarray  #: (m, n + 1) each part's clearance at the way's start [m]
    Xp: np.ndarray  #: (6,) the predicted pose
    Xdp: np.ndarray  #: (6,) the predicted pose rate
    R: np.ndarray  #: (3, 3) the predicted rotation
    tips: np.ndarray  #: (n, 3) the predicted attachment points, world frame [m]


@njit(cache=True)
def way_work(n, m):
    """A :class:`WayWork` for ``n`` cables and ``m`` obstacles."""
    return WayWork(np.zeros((m, n + 1)), np.zeros(6), np.zeros(6), np.zeros((3, 3)),
                   np.zeros((n, 3)))  # fmt: skip


@njit(cache=True, _nrt=False)
def part_clearances(X, tau, anchors, attachments, centers, velocities, radius, r_ee, horizon, ww,
                    first):  # fmt: skip
    """At the pose ``X`` and time ``tau`` [s] from now: with ``first``, every part's clearance
    into ``ww.clear0`` (``[j, i]`` cable ``i``, ``[j, n]`` the end-effector sphere, to obstacle
    ``j``) [m]; else whether each keeps ``ww.clear0 − CLEAR_TOLERANCE`` (the caller folds the
    margin into ``clear0``). The obstacles move on from ``centers`` at ``velocities`` for
    ``min(tau, horizon)``."""
    _rotation_entries(np.cos(X[3]), np.sin(X[3]), np.cos(X[4]), np.sin(X[4]), np.cos(X[5]),
                      np.sin(X[5]), ww.R)  # fmt: skip
    attachment_points_into(X, ww.R, attachments, ww.tips)
    s = min(tau, horizon)
    p = (X[0], X[1], X[2])
    n = anchors.shape[0]
    for j in range(radius.shape[0]):
        c = (centers[j, 0] + s * velocities[j, 0], centers[j, 1] + s * velocities[j, 1],
             centers[j, 2] + s * velocities[j, 2])  # fmt: skip
        d0, d1, d2 = p[0] - c[0], p[1] - c[1], p[2] - c[2]
        h = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2) - radius[j] - r_ee
        if first:
            ww.clear0[j, n] = h
        elif h < ww.clear0[j, n] - CLEAR_TOLERANCE:
            return False
        for i in range(n):
            a = (anchors[i, 0], anchors[i, 1], anchors[i, 2])
            b = (ww.tips[i, 0], ww.tips[i, 1], ww.tips[i, 2])
            h = segment_distance(a, b, c) - radius[j]
            if first:
                ww.clear0[j, i] = h
            elif h < ww.clear0[j, i] - CLEAR_TOLERANCE:
                return False
    return True


@njit(cache=True, _nrt=False)
def way_clear(X, Xd, X_t, K, anchors, attachments, centers, velocities, radius, r_ee, margin,
              horizon, ww):  # fmt: skip
    """Whether the regulator's way from ``(X, Ẋ)`` to ``X_t`` is clear (module docstring).

    Parameters
    ----------
    X, Xd : ndarray, shape (6,)
        The way's start (pose and rate).
    X_t : ndarray, shape (6,)
        The pose steered to.
    K : ndarray, shape (6, 12)
        The regulator's gain (Eq. (5)).
    anchors, attachments : ndarray, shape (n, 3)
        The controller's model geometry [m] (world and body frames).
    centers, velocities : ndarray, shape (m, 3)
        The obstacles at the way's start [m, m/s].
    radius : ndarray, shape (m,)
    r_ee, margin, horizon : float
        End-effector sphere radius [m], the clearance a clear way keeps [m] (or keeps no worse
        than at its start) and the obstacles' prediction horizon [s].
    ww : WayWork
        Scratch.
    """
    Xp, Xdp = ww.Xp, ww.Xdp
    for k in range(6):
        Xp[k] = X[k]
        Xdp[k] = Xd[k]
    part_clearances(Xp, 0.0, anchors, attachments, centers, velocities, radius, r_ee, horizon, ww,
                    True)  # fmt: skip
    for j in range(ww.clear0.shape[0]):
        for i in range(ww.clear0.shape[1]):
            ww.clear0[j, i] = min(ww.clear0[j, i], margin)
    # substeps short against the fastest closed-loop axis (ω = √k_p), for a stable Euler step
    kmax = 0.0
    for k in range(6):
        kmax = max(kmax, K[k, k])
    n_sub = 1 + int(np.sqrt(kmax) * PREDICT_STEP / 0.05)
    h = PREDICT_STEP / n_sub
    n_check = int(PREDICT_TIME / PREDICT_STEP + 0.5)
    for c in range(1, n_check + 1):
        for _ in range(n_sub):
            for r in range(6):
                acc = 0.0
                for k in range(6):
                    acc -= K[r, k] * (Xp[k] - X_t[k]) + K[r, 6 + k] * Xdp[k]
                Xdp[r] += h * acc
            for r in range(6):
                Xp[r] += h * Xdp[r]
        if not part_clearances(Xp, c * PREDICT_STEP, anchors, attachments, centers, velocities,
                               radius, r_ee, horizon, ww, False):  # fmt: skip
            return False
    return True
