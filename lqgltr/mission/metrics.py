"""Mission metrics, computed from the recorded trajectories (Okamoto et al. 2004, section IV).

Every definition is in docs/mission.md, "Metric definitions" (the single home of each; the
options of MissionSpec that change a definition are named there). In short:

* ``t_total_min`` — time until the leader passes its last waypoint [min] (Table 1).
* ``sigma_tr`` — per vehicle, standard deviation of the cross-track error to the vehicle's own
  lane (the leader's lane plus the follower's offset) over the samples of
  ``MissionSpec.sigma_tr_samples``: inside the field on lane legs (default) or everywhere
  inside the field.
* formation error ``(e_X, e_Y)`` — desired position (formation point moved back by
  ``x_d0i + k`` along the follower's heading, eq. 3.2) minus actual, field axes (Figs. 7, 8).
* ``convergence_s`` — after each 90 deg corner of the leader, the time until the follower's
  formation error norm falls below ``convergence_tol`` for good (until the next corner).
* ``steady_error_X/Y`` — mean |e_X|, |e_Y| over converged samples on lane legs in the field.
* ``overshoot_pct`` — per ``MissionSpec.overshoot_step_deg``: heading beyond 180 deg during
  the first 180 deg turn, % of 180 deg (Fig. 6), or the 90 deg one; ``overshoot_90_pct`` — the
  larger overshoot of its two 90 deg steps, % of 90 deg (NaN for the semicircles of ``multi``).
* ``thrust_saturated_pct`` / ``rudder_saturated_pct`` — share of samples at an actuator limit:
  the thrust, and the saturated rudder *command* (``rudder_cmd``, the input of the fin servo and
  rate limit of ``MissionSpec.rudder_time_constant`` / ``rudder_rate_limit_deg``; without them
  it is the applied rudder). The applied rudder behind a first-order servo only approaches the
  limit (within 1e-12 rad after ~27 periods at ``tau = T``), so counting it read ~0 % while the
  command sat at the limit.
* ``min_separation``, ``coverage_pct``, ``detected``, ``missed``.
* ``turn_reversals`` — per vehicle, in the window of ``overshoot_pct`` (the first 180 deg turn,
  Fig. 6): reversals of the heading by more than ``OSCILLATION_DEADBAND_DEG`` (:func:`reversals`;
  "the leader had more oscillation").
* ``heading_crossings`` — per vehicle, on the legs after each 90 deg corner once every follower
  has converged: crossings of the heading between the leg's mean ± ``OSCILLATION_DEADBAND_DEG``,
  per leg (:func:`deadband_crossings`; section V: "the followers did not have any oscillation
  once they were converged").
* ``outside_field_min`` — per vehicle, time outside the search field [min] (section V, Fig. 9a).
* ``formation_error_mean`` — per follower, mean formation error norm inside the field [m].
* ``turn_length_m`` / ``turn_length_spread`` — per vehicle, mean path length of its turns (runs
  of records with the heading more than ``TURN_HEADING_DEG`` off the lane direction, turning at
  least 90 deg), and their spread (max − min) / mean over the vehicles ("the lengths of the
  curvature").
* ``turn_speed_range`` — per vehicle, 95th − 5th percentile of the speed ``u`` in its turns
  [m/s] (section IV, Fig. 5: "vehicles have to increase or decrease their velocity").

The swing counts are in :mod:`lqgltr.mission.hysteresis` and the turn metrics in
:mod:`lqgltr.mission.turns` (their public names are importable from here as well).
:func:`batch_metrics` works on a whole batch's outputs; the per-corner windows are index ranges
of the (sorted) sample times, evaluated with array operations, so the cost per run is a fixed
number of NumPy calls rather than one per corner and vehicle.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from lqgltr.mission.config import MissionSpec
from lqgltr.mission.guidance import MissionPath
from lqgltr.mission.hysteresis import deadband_crossings, reversals
from lqgltr.mission.layout import COL, RUN_COL, Outputs
from lqgltr.mission.turns import (
    OSCILLATION_DEADBAND_DEG,
    TURN_HEADING_DEG,
    turn_overshoot,
    turn_segments,
    turn_shape,
)

__all__ = ["OSCILLATION_DEADBAND_DEG", "TURN_HEADING_DEG", "MissionMetrics", "batch_metrics", "deadband_crossings",
           "leg_windows", "reversals", "run_metrics", "turn_segments"]

#: Fewest records of a leg window that is scored for oscillation (4 s at the 0.4 s record).
_MIN_LEG_RECORDS = 10


@dataclass(frozen=True, eq=False)
class MissionMetrics(Mapping[str, Any]):
    """The metrics of one run (module docstring; definitions in docs/mission.md).

    Typed fields, and read-only mapping access by field name (``m["sigma_tr"]``, ``m.get(...)``,
    ``{**m}``) for the JSON writers: :meth:`to_dict` is the dict the files hold (the keys of the
    fields; ``acceptance_radius_m`` only when set). Per-vehicle quantities are lists indexed by
    vehicle (0 = leader); per-follower ones (``convergence_s``, ``steady_error_*``) by follower.
    """

    t_total_min: float
    sigma_tr: list[float]
    convergence_s: list[list[float]]
    convergence_mean_s: float
    steady_error_X: list[float]
    steady_error_Y: list[float]
    overshoot_pct: list[float]
    overshoot_90_pct: list[float]
    swap_times_s: list[float]
    thrust_saturated_pct: list[float]
    rudder_saturated_pct: list[float]
    min_separation: float
    coverage_pct: float
    mines: int
    detected: int
    missed: int
    turn_reversals: list[float]
    heading_crossings: list[float]
    outside_field_min: list[float]
    formation_error_mean: list[float]
    turn_length_m: list[float]
    turn_length_spread: float
    turn_speed_range: list[float]
    acceptance_radius_m: float | None = None

    def to_dict(self) -> dict[str, Any]:
        """The metrics as the files write them (``acceptance_radius_m`` only when set)."""
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        if out["acceptance_radius_m"] is None:
            del out["acceptance_radius_m"]
        return out

    def __getitem__(self, key: str) -> Any:
        if key == "acceptance_radius_m" and self.acceptance_radius_m is None:
            raise KeyError(key)
        if not isinstance(key, str) or key not in _FIELDS:
            raise KeyError(key)
        return getattr(self, key)

    def __iter__(self) -> Iterator[str]:
        return iter(self.to_dict())

    def __len__(self) -> int:
        return len(self.to_dict())


def _std(x: np.ndarray) -> float:
    return float(np.std(x)) if x.size > 1 else float("nan")


def _next_lane(wp_lane: np.ndarray) -> np.ndarray:
    """Lane of each waypoint's leg, and on a transit leg the lane of the next lane leg."""
    out = wp_lane.copy()
    nxt = int(wp_lane[wp_lane >= 0][-1]) if np.any(wp_lane >= 0) else 0
    for k in range(out.size - 1, -1, -1):
        if out[k] >= 0:
            nxt = int(out[k])
        else:
            out[k] = nxt
    return out


def _convergence(fe_j: np.ndarray, t: np.ndarray, bounds: np.ndarray, tol: float) -> tuple[list[float], np.ndarray]:
    """Convergence time after each window start, and the mask of converged samples.

    Window ``k`` is the samples with ``bounds[k] <= t < bounds[k+1]``; its convergence time is
    from its start until the first sample after the last one at or above ``tol`` (0 if none;
    NaN if the window ends above ``tol``). Empty windows give no entry.
    """
    n = t.size
    edges = np.searchsorted(t, bounds, side="left")
    i0, i1 = edges[:-1], edges[1:]
    keep = i1 > i0
    i0, i1, a = i0[keep], i1[keep], bounds[:-1][keep]
    last_bad = np.maximum.accumulate(np.where(fe_j >= tol, np.arange(n), -1)) if n else np.zeros(0, dtype=np.int64)
    lb = last_bad[i1 - 1] if i1.size else np.zeros(0, dtype=np.int64)
    never = lb < i0
    diverged = lb == i1 - 1
    k_tc = np.where(never, i0, lb + 1)
    tc = np.where(diverged, np.nan, t[np.minimum(k_tc, n - 1)] if n else 0.0)
    conv = [float(x) for x in np.where(np.isfinite(tc), tc - a, np.nan)]
    marks = np.zeros(n + 1, dtype=np.int64)
    ok = ~diverged
    np.add.at(marks, k_tc[ok], 1)
    np.add.at(marks, i1[ok], -1)
    return conv, np.cumsum(marks[:-1]) > 0


def leg_windows(t: np.ndarray, bounds: np.ndarray, conv: list[list[float]], min_records: int = _MIN_LEG_RECORDS
                ) -> tuple[np.ndarray, np.ndarray]:
    """Record ranges of the converged legs: after each corner window of :func:`_convergence`
    (``bounds``), from the moment the *slowest* follower has converged (``conv[j][k]``, NaN: not
    converged, no leg) to the next corner; legs shorter than ``min_records`` are dropped."""
    edges = np.searchsorted(t, bounds, side="left")
    i0, i1 = edges[:-1], edges[1:]
    keep = i1 > i0
    a, i1 = bounds[:-1][keep], i1[keep]
    if not conv or a.size == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    with np.errstate(invalid="ignore"):
        slowest = np.max(np.asarray(conv, dtype=float).reshape(len(conv), -1), axis=0)
    ok = np.isfinite(slowest)
    s0 = np.searchsorted(t, a[ok] + slowest[ok], side="left")
    s1 = i1[ok]
    long = s1 - s0 >= max(1, int(min_records))
    return s0[long].astype(np.int64), s1[long].astype(np.int64)


def run_metrics(
    rec: np.ndarray, rec_run: np.ndarray, t: np.ndarray, path: MissionPath, lat_off: np.ndarray,
    spec: MissionSpec, t_done: float, min_sep: float, cov: np.ndarray, det_v: np.ndarray,
    acceptance_radius_m: float | None = None,
) -> MissionMetrics:
    """Metrics of one run (module docstring). ``rec``: (n_rec, V, N_REC); ``rec_run``: (n_rec, N_REC_RUN).

    Samples after the run ended (NaN rows) are ignored. ``acceptance_radius_m``: the circle of
    acceptance of the run, recorded beside the metrics when given.
    """
    V = rec.shape[1]
    nv = int(np.count_nonzero(np.isfinite(rec[:, 0, COL["X"]])))
    rec, rec_run, t = rec[:nv], rec_run[:nv], t[:nv]
    wpi = rec_run[:, RUN_COL["wp_index"]].astype(np.int64)
    n_wp = path.waypoints.shape[0]
    wpi_c = np.clip(wpi, 0, n_wp - 1)
    lane = path.wp_lane[wpi_c]
    prev_lane = path.wp_lane[np.clip(wpi_c - 1, 0, n_wp - 1)]
    on_lane = (lane >= 0) & ((prev_lane == lane) | (wpi_c == 0))
    in_field_only = spec.sigma_tr_samples == "in_field"
    lane_idx = _next_lane(path.wp_lane)[wpi_c] if in_field_only else np.clip(lane, 0, None)
    lane_x = path.lane_x[lane_idx]
    side = path.follower_side[lane_idx]
    W, Lf = spec.field_width, spec.field_length
    X, Y = rec[:, :, COL["X"]], rec[:, :, COL["Y"]]
    inside = (X >= 0) & (X <= W) & (Y >= 0) & (Y <= Lf)
    sig = []
    for j in range(V):
        target = lane_x + (lat_off[j] * side if j > 0 else 0.0)
        m = inside[:, j] if in_field_only else on_lane & inside[:, j]
        sig.append(_std(X[m, j] - target[m]))
    # corners passed by the leader: first record where the (non-decreasing) waypoint index
    # exceeds the corner's
    ks = np.searchsorted(wpi, path.corners, side="right")
    corner_t = t[ks[ks < nv]]
    fe = np.hypot(rec[:, :, COL["eX"]], rec[:, :, COL["eY"]])
    conv: list[list[float]] = [[] for _ in range(V)]
    ss_X, ss_Y = [], []
    bounds = np.concatenate([corner_t, [t[-1] + 1e-9 if t.size else 0.0]])
    for j in range(1, V):
        conv[j], conv_mask = _convergence(fe[:, j], t, bounds, spec.convergence_tol)
        m = conv_mask & on_lane & inside[:, j]
        ss_X.append(float(np.mean(np.abs(rec[m, j, COL["eX"]]))) if m.any() else float("nan"))
        ss_Y.append(float(np.mean(np.abs(rec[m, j, COL["eY"]]))) if m.any() else float("nan"))
    over, over90, t12, turn_rev = turn_overshoot(rec, t, corner_t, path, V)
    psi_u = np.unwrap(rec[:, :, COL["psi"]], axis=0) if nv else rec[:, :, COL["psi"]]
    s0, s1 = leg_windows(t, bounds, [conv[j] for j in range(1, V)])
    crossings = [float(np.mean(deadband_crossings(psi_u[:, j], s0, s1, np.radians(OSCILLATION_DEADBAND_DEG))))
                 if s0.size else float("nan") for j in range(V)]
    t_rec = float(np.median(np.diff(t))) if t.size > 1 else 0.0
    outside = [float(np.count_nonzero(~inside[:, j]) * t_rec / 60.0) for j in range(V)]
    fe_mean = [float(np.mean(fe[inside[:, j], j])) if inside[:, j].any() else float("nan") for j in range(1, V)]
    t_len, t_spread, t_speed = turn_shape(X, Y, psi_u, rec[:, :, COL["u"]]) if nv > 1 else (
        [float("nan")] * V, float("nan"), [float("nan")] * V)
    # the saturation acts on the commands (before the fin servo / rate limit, which only
    # approach the limit): the thrust has no actuator model, the rudder command is recorded
    thr, rud_cmd = rec[:, :, COL["thrust"]], rec[:, :, COL["rudder_cmd"]]
    sat_T = (thr <= spec.thrust_min + 1e-9) | (thr >= spec.thrust_max - 1e-9)
    sat_d = np.abs(rud_cmd) >= spec.rudder_limit - 1e-12
    n_mines = det_v.shape[0]
    detected = int(np.sum(det_v >= 0))
    conv_flat = [c for j in range(1, V) for c in conv[j]]
    return MissionMetrics(
        t_total_min=float(t_done / 60.0),
        sigma_tr=sig,
        convergence_s=[conv[j] for j in range(1, V)],
        convergence_mean_s=float(np.nanmean(conv_flat)) if conv_flat and np.isfinite(conv_flat).any() else float("nan"),
        steady_error_X=ss_X,
        steady_error_Y=ss_Y,
        overshoot_pct=over90 if spec.overshoot_step_deg == 90 else over,
        overshoot_90_pct=over90,
        swap_times_s=t12,
        thrust_saturated_pct=[float(x) for x in 100.0 * np.mean(sat_T, axis=0)] if nv else [float("nan")] * V,
        rudder_saturated_pct=[float(x) for x in 100.0 * np.mean(sat_d, axis=0)] if nv else [float("nan")] * V,
        min_separation=float(min_sep) if V > 1 else float("nan"),
        coverage_pct=float(100.0 * cov.mean()),
        mines=int(n_mines),
        detected=detected,
        missed=int(n_mines - detected),
        turn_reversals=turn_rev,
        heading_crossings=crossings,
        outside_field_min=outside,
        formation_error_mean=fe_mean,
        turn_length_m=t_len,
        turn_length_spread=t_spread,
        turn_speed_range=t_speed,
        acceptance_radius_m=None if acceptance_radius_m is None else float(acceptance_radius_m),
    )


def batch_metrics(out: Outputs, t: np.ndarray, path: MissionPath, lat_off: np.ndarray,
                  spec: MissionSpec) -> list[MissionMetrics]:
    """:func:`run_metrics` of every run of a kernel batch (``out``: :class:`lqgltr.mission.layout.Outputs`)."""
    return [
        run_metrics(out.rec[r], out.rec_run[r], t, path, lat_off, spec, out.t_done[r], out.min_sep[r], out.cov[r], out.det_v[r])
        for r in range(out.rec.shape[0])
    ]


_FIELDS = frozenset(f.name for f in dataclasses.fields(MissionMetrics))
