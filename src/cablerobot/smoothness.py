"""How smooth a command is: the share of its variation that is sample-to-sample chatter."""

import numpy as np

#: the averaging window that separates chatter from manoeuvres [s]: five samples of the 1 kHz
#: loop; a moving average over it removes content near the sampling rate (its first null is at
#: 200 Hz, its gain at the 500 Hz of a sample-to-sample alternation is 0.2) and keeps the
#: slower content of a manoeuvre
CHATTER_WINDOW = 0.005


def command_chatter(command, dt, window=CHATTER_WINDOW):
    """Share of each signal's total variation that a moving average over ``window`` removes.

    Total variation ``TV(x) = Σ |x_{k+1} − x_k|``. A moving average never increases it; it
    keeps the variation of ramps and single steps (a step becomes a ramp of the same height)
    and removes that of oscillations faster than the window: a command alternating between
    two values every sample scores close to 1, a smooth one 0. The ends are padded with
    their edge values, so a run's first or last samples do not count as chatter.

    Parameters
    ----------
    command : ndarray, shape (k,) or (k, n)
        Samples of one or ``n`` signals (commanded tensions [N], torques [N·m], …).
    dt : float
        Sample period [s].
    window : float
        Averaging window [s].

    Returns
    -------
    ndarray, shape (n,)
        ``1 − TV(smoothed) / TV(command)`` per signal, in [0, 1] (0 for a constant signal).

    Examples
    --------
    >>> t = np.arange(1000) * 1e-3
    >>> bool(command_chatter(np.sin(t), 1e-3)[0] < 1e-3)
    True
    >>> bool(command_chatter(np.sin(t) + 0.1 * (-1.0) ** np.arange(1000), 1e-3)[0] > 0.75)
    True
    """
    x = np.asarray(command, float)
    if x.ndim == 1:
        x = x[:, None]
    w = max(round(window / dt), 1)
    tv = np.abs(np.diff(x, axis=0)).sum(axis=0)
    if w == 1 or x.shape[0] < 2:
        return np.zeros(x.shape[1])
    pad = np.concatenate([np.repeat(x[:1], w - 1, axis=0), x, np.repeat(x[-1:], w - 1, axis=0)])
    c = np.cumsum(np.vstack([np.zeros((1, x.shape[1])), pad]), axis=0)
    smooth = (c[w:] - c[:-w]) / w
    tv_s = np.abs(np.diff(smooth, axis=0)).sum(axis=0)
    out = np.zeros(x.shape[1])
    moving = tv > 0.0
    out[moving] = np.clip(1.0 - tv_s[moving] / tv[moving], 0.0, 1.0)
    return out
