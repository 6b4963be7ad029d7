"""The turns of a mission's vehicles: the first 180 deg turn's overshoot, and the length and
speed range of every turn (Okamoto et al. 2004, section IV, Figs. 5 and 6; definitions in
docs/mission.md, "Metric definitions").

* :func:`turn_overshoot` — the heading overshoot of the first 180 deg turn (% of 180 deg and of
  90 deg), the times of its corners and the reversals of its heading progress
  (:func:`lqgltr.mission.hysteresis.reversals` with :data:`OSCILLATION_DEADBAND_DEG`);
* :func:`turn_segments` and :func:`turn_shape` — the runs of records with the heading more than
  :data:`TURN_HEADING_DEG` off the lane direction that turn at least 90 deg, their mean path
  length, its spread over the vehicles, and the speed range in them.
"""

from __future__ import annotations

import numpy as np

from lqgltr.mission.guidance import MissionPath
from lqgltr.mission.hysteresis import reversals
from lqgltr.mission.layout import COL

__all__ = ["OSCILLATION_DEADBAND_DEG", "TURN_HEADING_DEG", "turn_overshoot", "turn_segments", "turn_shape"]

#: Half-width of the band about a leg's mean heading that a swing must cross, from one side to the
#: other, to count as an oscillation [deg]: 2 deg, about 1 % of the heading axis of the paper's
#: Fig. 6 (a 180 deg turn), the smallest swing that figure shows.
OSCILLATION_DEADBAND_DEG = 2.0
#: A vehicle is turning while its heading is more than this off the lane direction [deg] (lanes
#: run along the field's Y axis); a turn is such a run of records turning at least 90 deg.
TURN_HEADING_DEG = 20.0


def turn_segments(psi: np.ndarray, turning: np.ndarray, min_turn: float = 0.5 * np.pi) -> tuple[np.ndarray, np.ndarray]:
    """Record ranges ``[s0, s1)`` of the maximal runs of ``turning`` records whose net heading
    change ``|psi[s1 - 1] - psi[s0]|`` (``psi`` unwrapped) is at least ``min_turn`` [rad]."""
    m = np.concatenate([[False], np.asarray(turning, dtype=bool), [False]])
    dm = np.diff(m.astype(np.int8))
    s0, s1 = np.nonzero(dm == 1)[0], np.nonzero(dm == -1)[0]
    if s0.size == 0:
        return s0, s1
    net = np.abs(psi[s1 - 1] - psi[s0])
    keep = net >= min_turn
    return s0[keep], s1[keep]


def turn_shape(X: np.ndarray, Y: np.ndarray, psi: np.ndarray, u: np.ndarray) -> tuple[list[float], float, list[float]]:
    """``turn_length_m``, ``turn_length_spread`` and ``turn_speed_range`` (module docstring)."""
    V = X.shape[1]
    lengths, speed = [], []
    turning = np.abs(np.cos(psi)) > np.sin(np.radians(TURN_HEADING_DEG))  # lanes run along Y (psi = ±90 deg)
    L = np.concatenate([np.zeros((1, V)), np.cumsum(np.hypot(np.diff(X, axis=0), np.diff(Y, axis=0)), axis=0)])
    for j in range(V):
        s0, s1 = turn_segments(psi[:, j], turning[:, j])
        if s0.size == 0:
            lengths.append(float("nan"))
            speed.append(float("nan"))
            continue
        lengths.append(float(np.mean(L[s1 - 1, j] - L[s0, j])))
        marks = np.zeros(psi.shape[0] + 1, dtype=np.int64)
        marks[s0] += 1  # runs are separated by at least one record: the indices are distinct
        marks[s1] -= 1
        lo, hi = np.percentile(u[np.cumsum(marks[:-1]) > 0, j], [5.0, 95.0])
        speed.append(float(hi - lo))
    fin = np.asarray([x for x in lengths if np.isfinite(x)])
    spread = float((fin.max() - fin.min()) / fin.mean()) if fin.size >= 2 and fin.mean() > 0 else float("nan")
    return lengths, spread, speed


def turn_overshoot(rec: np.ndarray, t: np.ndarray, corner_t: np.ndarray, path: MissionPath, V: int):
    """Heading overshoot of the first 180 deg turn (% of 180 deg and of 90 deg), t1, t2, t3, and
    the reversals of its heading progress (:func:`reversals`)."""
    over = [float("nan")] * V
    over90 = [float("nan")] * V
    rev = [float("nan")] * V
    t12 = [float("nan")] * 3
    if corner_t.size < 2:
        return over, over90, t12, rev
    PSI = COL["psi"]
    t1, t3 = corner_t[0], corner_t[1]
    t_end = corner_t[2] if corner_t.size > 2 else t[-1]
    t_start = t1 - (t3 - t1)
    w = (t >= t_start) & (t <= t_end)
    prog = []
    for j in range(V):
        psi = np.unwrap(rec[w, j, PSI])
        d = psi - psi[0]
        sgn = np.sign(d[-1]) if d[-1] != 0 else 1.0
        prog.append(sgn * d)
        over[j] = float(max(np.max(sgn * d) - np.pi, 0.0) / np.pi * 100.0)
        rev[j] = float(reversals(sgn * d, np.radians(OSCILLATION_DEADBAND_DEG)))
    for j in range(V):
        # first 90 deg step: local maxima of the progress between its 45 and 135 deg
        # crossings (a monotone approach to 90 deg followed by the second step has none)
        pj = prog[j]
        k45, k135 = np.nonzero(pj > 0.25 * np.pi)[0], np.nonzero(pj > 0.75 * np.pi)[0]
        o1 = 0.0
        if k45.size:
            seg = pj[k45[0]:(k135[0] if k135.size else pj.size)]
            dd = np.diff(seg)
            peaks = np.nonzero((dd[:-1] > 0) & (dd[1:] <= 0))[0] + 1
            if peaks.size:
                o1 = float(np.max(seg[peaks])) - 0.5 * np.pi
        o2 = np.max(pj) - np.pi
        over90[j] = float("nan") if path.arcs else float(max(o1, o2, 0.0) / (0.5 * np.pi) * 100.0)
    # t2: leader heading first within 5 deg of the transit direction
    tr_dir = np.arctan2(*(path.waypoints[path.corners[1]] - path.waypoints[path.corners[0]])[::-1])
    w2 = (t >= t1) & (t <= t3)
    e = np.abs((rec[w2, 0, PSI] - tr_dir + np.pi) % (2 * np.pi) - np.pi)
    k = np.nonzero(e < np.radians(5.0))[0]
    t2 = float(t[w2][k[0]]) if k.size else float("nan")
    return over, over90, [float(t1), t2, float(t3)], rev
