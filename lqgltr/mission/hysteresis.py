"""Counting the swings of a signal with a dead band: level crossings and reversals (hysteresis).

The two counts behind the oscillation metrics of a mission (:mod:`lqgltr.mission.metrics`:
``heading_crossings`` and ``turn_reversals``), in the forms of fatigue and signal analysis
(ASTM E1049-85, "Standard practices for cycle counting in fatigue analysis"): a Schmitt trigger
about a window's mean (:func:`deadband_crossings`, sec. 5.4.2) and the zig-zag filter of
rainflow counting (:func:`reversals`, sec. 5.4.4). Noise smaller than the band counts nothing.
"""

from __future__ import annotations

import numpy as np

from lqgltr.errors import InputError

__all__ = ["deadband_crossings", "reversals"]


def deadband_crossings(x: np.ndarray, i0: np.ndarray, i1: np.ndarray, deadband: float) -> np.ndarray:
    """Per window, how often ``x`` crosses from one side of a band about the window's mean to
    the other: a Schmitt trigger with thresholds ``mean ± deadband``.

    Window ``k`` is the records ``i0[k] <= i < i1[k]`` (non-empty, non-overlapping). A record
    above ``mean + deadband`` is on the upper side, below ``mean - deadband`` on the lower side,
    in between on neither (it keeps the side last seen); a crossing is a change of side. A
    steady signal, or noise inside the band, gives 0; a drift from one side to the other 1; each
    period of an oscillation whose amplitude exceeds ``deadband`` 2. This is the hysteresis
    reversal count of fatigue and signal analysis (ASTM E1049-85, sec. 5.4.2, level crossings with
    a reset band), about the window's mean.

    Parameters
    ----------
    x : ndarray, shape (n,)
    i0, i1 : ndarray of int, shape (k,)
        Window bounds, ``0 <= i0 < i1 <= n``.
    deadband : float
        Half-width of the band (> 0), in the units of ``x``.

    Returns
    -------
    ndarray of int, shape (k,)

    Examples
    --------
    >>> t = np.arange(0.0, 20.0, 0.1)
    >>> int(deadband_crossings(np.sin(t), np.array([0]), np.array([t.size]), 0.5)[0])
    6
    """
    x = np.asarray(x, dtype=float)
    i0, i1 = np.asarray(i0, dtype=np.int64), np.asarray(i1, dtype=np.int64)
    if not (deadband > 0):
        raise InputError("deadband", f"must be > 0, got {deadband!r}")
    if i0.shape != i1.shape or np.any(i1 <= i0) or np.any(i0 < 0) or np.any(i1 > x.size):
        raise InputError("i0", "windows must satisfy 0 <= i0 < i1 <= len(x), one i1 per i0")
    k = i0.size
    if k == 0:
        return np.zeros(0, dtype=np.int64)
    lengths = i1 - i0
    w = np.repeat(np.arange(k), lengths)
    idx = np.arange(int(lengths.sum())) + np.repeat(i0 - np.concatenate([[0], np.cumsum(lengths)[:-1]]), lengths)
    cs = np.concatenate([[0.0], np.cumsum(x)])
    d = x[idx] - ((cs[i1] - cs[i0]) / lengths)[w]
    side = np.where(d > deadband, 1, np.where(d < -deadband, -1, 0))
    nz = side != 0
    ws, ss = w[nz], side[nz]
    change = (ws[1:] == ws[:-1]) & (ss[1:] != ss[:-1])
    return np.bincount(ws[1:][change], minlength=k).astype(np.int64)


def reversals(x: np.ndarray, deadband: float) -> int:
    """Reversals of direction of ``x`` by more than ``deadband`` (hysteresis count).

    Once ``x`` has moved by more than ``deadband`` in one direction, a reversal is counted each
    time it comes back by more than ``deadband`` from its last extreme (the zig-zag filter of
    level-crossing and rainflow counting, ASTM E1049-85, sec. 5.4.4, with the range threshold
    ``deadband``). A monotone response gives 0, an overshoot that comes back 1, each further
    swing larger than ``deadband`` one more; noise smaller than ``deadband`` none.

    Examples
    --------
    >>> int(reversals(np.array([0.0, 1.0, 2.0, 1.5, 3.0, 1.0, 2.0, 0.5]), 0.9))
    3
    """
    x = np.asarray(x, dtype=float)
    if not (deadband > 0):
        raise InputError("deadband", f"must be > 0, got {deadband!r}")
    if x.size < 3:
        return 0
    dx = np.diff(x)
    nz = np.nonzero(dx)[0]
    if nz.size == 0:
        return 0
    sg = np.sign(dx[nz])
    turns = nz[1:][sg[1:] != sg[:-1]]  # the last index of a monotone run: a local extremum
    pts = np.concatenate([[x[0]], x[turns], [x[-1]]])  # only extrema can start a reversal
    n, trend, hi, lo = 0, 0, pts[0], pts[0]
    for v in pts[1:]:
        if trend == 0:
            hi, lo = max(hi, v), min(lo, v)
            if hi - v > deadband:
                trend, lo = -1, v
            elif v - lo > deadband:
                trend, hi = 1, v
        elif trend == 1:
            if v > hi:
                hi = v
            elif hi - v > deadband:
                trend, lo, n = -1, v, n + 1
        else:
            if v < lo:
                lo = v
            elif v - lo > deadband:
                trend, hi, n = 1, v, n + 1
    return n
