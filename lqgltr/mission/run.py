"""Public mission API: one mission, a Monte Carlo batch, and the six Table 1 missions.

See docs/mission.md. Run ``i`` of a batch draws all its randomness (mines, current, noise,
detections) from ``seeds[i]`` only, so results do not depend on how a batch is chunked.
"""

from __future__ import annotations

import contextlib
import math
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pydantic import ValidationError

from lqgltr._lazy import lazy_module
from lqgltr.errors import InputError, ResourceLimitError
from lqgltr.mission import layout as L
from lqgltr.mission import native
from lqgltr.mission.config import RESOURCE_ERROR_TYPE, MissionSpec, memory_limit_mb, memory_message
from lqgltr.mission.controller import MissionControllers, discretize_compensator
from lqgltr.mission.guidance import SCENARIOS, MissionPath, mission_path
from lqgltr.mission.metrics import run_metrics
from lqgltr.mission.mines import grid_shape, mine_field
from lqgltr.mission.streams import N_STREAMS, run_seed_sequences, stream_states
from lqgltr.mission.vehicles import PlantParameters, plant_parameters
from lqgltr.remus import paper_values

__all__ = ["BatchResult", "MissionResult", "Table1Result", "run_batch", "run_mission", "run_table1", "turning_radius"]

_CHUNK = 16
#: The numba kernel, loaded (and compiled, the first time) only when the compiled one is absent.
_numba_kernel = lazy_module("lqgltr.mission.kernel")


def kernel_simulate() -> Callable[..., None]:
    """The step kernel: the ahead-of-time compiled one when built (:mod:`lqgltr.mission.native`),
    else the numba kernel. Both give bitwise the same numbers."""
    return native.simulate if native.available() else _numba_kernel.simulate


def _paper_summary() -> dict:
    """The paper's Table 1 search times and savings, as written into results.json."""
    return {
        "t_total_min": {sc: [paper_values.table1_cell(sc, cur).t_total_min for cur in (False, True)]
                        for sc in paper_values.SCENARIOS},
        "swap_saving_vs_single_pct": paper_values.SAVING_VS_SINGLE.value,
        "swap_saving_vs_multi_pct": paper_values.SAVING_VS_MULTI.value,
    }


@dataclass(frozen=True)
class MissionResult:
    """One mission: ``metrics`` (dict, see :mod:`lqgltr.mission.metrics`) and ``trajectories``
    (dict of arrays: ``t`` (n,), per-vehicle ``X, Y, psi, u, r, thrust, rudder, eX, eY, e_x,
    psi_d, rel_err`` (n, V), ``wp_index``, ``current`` (n, 2), ``waypoints``, ``mines``,
    ``detected_by``, ``coverage``, ``field``, ``lane_x``)."""

    scenario: str
    current: bool
    metrics: dict
    trajectories: dict = field(repr=False)


@dataclass(frozen=True)
class BatchResult:
    """Per-run metrics of a batch (``metrics[i]`` belongs to ``seeds[i]``)."""

    scenario: str
    current: bool
    metrics: tuple[dict, ...]

    def column(self, name: str) -> np.ndarray:
        """Metric ``name`` of every run as an array (runs, ...)."""
        if not self.metrics or name not in self.metrics[0]:
            raise InputError("name", f"unknown metric {name!r}")
        return np.array([m[name] for m in self.metrics], dtype=float)


@dataclass(frozen=True)
class Table1Result:
    """The six missions of Table 1 (three scenarios x without/with current)."""

    rows: tuple[MissionResult, ...]
    acceptance_radius: float

    def to_json_dict(self) -> dict:
        """``{"table1": [{"scenario", "current", "t_total_min", "sigma_tr", ...}], ...}``."""
        rows = [{"scenario": r.scenario, "current": r.current, **r.metrics} for r in self.rows]
        t = {(r["scenario"], r["current"]): r["t_total_min"] for r in rows}
        ratios = {}
        for cur in (False, True):
            s, m, w = t[("single", cur)], t[("multi", cur)], t[("multi_swap", cur)]
            ratios["with_current" if cur else "without_current"] = {
                "swap_saving_vs_single_pct": 100.0 * (1 - w / s),
                "swap_saving_vs_multi_pct": 100.0 * (1 - w / m),
            }
        return {"table1": rows, "acceptance_radius_m": self.acceptance_radius, "time_savings": ratios,
                "paper": _paper_summary()}

    @property
    def trajectories(self) -> dict:
        """Flat dict of arrays for an npz: ``"<scenario>_<current|calm>/<name>"``."""
        out = {}
        for r in self.rows:
            key = f"{r.scenario}_{'current' if r.current else 'calm'}"
            for k, v in r.trajectories.items():
                out[f"{key}/{k}"] = np.asarray(v)
            out[f"{key}/swap_times"] = np.asarray(r.metrics["swap_times_s"], dtype=float)
        return out


def _check(spec: Any, controllers: Any, scenario: Any, current: Any) -> MissionSpec:
    if isinstance(spec, MissionSpec):
        data = spec.model_dump()
    elif isinstance(spec, dict):
        data = spec
    else:
        raise InputError("spec", f"expected MissionSpec, got {type(spec).__name__}")
    try:
        spec = MissionSpec.model_validate(data)
    except ValidationError as exc:
        err = exc.errors(include_url=False)[0]
        loc = ".".join(str(p) for p in err.get("loc", ()))
        msg = " ".join(str(err.get("msg", exc)).split()).removeprefix("Value error, ")
        if err.get("type") == RESOURCE_ERROR_TYPE:
            raise ResourceLimitError("spec", msg) from None
        if not loc and ": " in msg and msg.split(": ", 1)[0].isidentifier():
            loc, msg = msg.split(": ", 1)  # a model check names its own field first
        raise InputError(f"spec.{loc}" if loc else "spec", msg) from None
    if not isinstance(controllers, MissionControllers):
        raise InputError("controllers", f"expected MissionControllers, got {type(controllers).__name__}")
    if scenario not in SCENARIOS:
        raise InputError("scenario", f"must be one of {', '.join(SCENARIOS)}, got {scenario!r}")
    if not isinstance(current, (bool, np.bool_)):
        raise InputError("current", f"must be True or False, got {current!r}")
    return spec


def _compensators(spec: MissionSpec, ctl: MissionControllers, V: int) -> L.Compensators:
    Tc = spec.controller_period
    comps = [discretize_compensator(ctl.leader, Tc, spec.anti_windup, "leader")]
    if V > 1:
        comps.append(discretize_compensator(ctl.follower, Tc, spec.anti_windup, "follower"))
    nk = max(c.Ad.shape[0] for c in comps)
    AK, BK, MK = np.zeros((V, nk, nk)), np.zeros((V, nk, 3)), np.zeros((V, nk, 2))
    CK, DK = np.zeros((V, 2, nk)), np.zeros((V, 2, 3))
    for j in range(V):
        c = comps[min(j, 1)]
        n = c.Ad.shape[0]
        AK[j, :n, :n], BK[j, :n], MK[j, :n], CK[j, :, :n], DK[j] = c.Ad, c.Bd, c.Md, c.Cd, c.Dd
    return L.Compensators(A=AK, B=BK, M=MK, C=CK, D=DK)


@dataclass(frozen=True)
class MissionSetup:
    """Everything a scenario fixes before the runs: the leader's path, the formation, the
    acceptance radius, the plant and the horizon.

    Attributes
    ----------
    path : MissionPath
    V : int
        Vehicles (1 for ``single``).
    lat_off, fwd_off : ndarray, shape (V,)
        Each vehicle's lateral / forward offset X_d0i, x_d0i from the leader [m] (leader: 0).
    ref : ndarray of int, shape (V,)
        Reference vehicle of each follower (``MissionSpec.follower_reference``; leader: -1).
    depth : ndarray of int, shape (V,)
        Links from each vehicle to the leader through ``ref`` (leader: 0).
    form_mode : int
        0 = field-fixed formation (``multi_swap``), 1 = attached to the leader (``multi``).
    attach_sign : float
        Sign of the attached formation's lateral axis (starboard normal times this = +X on pass 0).
    racc : float
        Leader's circle of acceptance [m].
    plant : PlantParameters
    n_steps : int
        Controller periods of the horizon.
    """

    path: MissionPath
    V: int
    lat_off: np.ndarray
    fwd_off: np.ndarray
    ref: np.ndarray
    depth: np.ndarray
    form_mode: int
    attach_sign: float
    racc: float
    plant: PlantParameters
    n_steps: int

    def formation(self, spec: MissionSpec) -> L.Formation:
        """The kernel's Formation: offsets of each follower from its reference vehicle."""
        ref = np.maximum(self.ref, 0)
        return L.Formation(
            waypoints=np.ascontiguousarray(self.path.waypoints, dtype=float), racc=float(self.racc),
            ref=ref.astype(np.int64), lat_off=self.lat_off - self.lat_off[ref], fwd_off=self.fwd_off - self.fwd_off[ref],
            kchase=float(spec.chase_offset), mode=int(self.form_mode), lat_dir=np.array([1.0, 0.0]),
            attach_sign=float(self.attach_sign),
        )


def _kernel_args(spec: MissionSpec, ctl: MissionControllers, su: MissionSetup, current: bool,
                 n_steps: int, rec_every: int) -> tuple:
    """The run-independent kernel arguments (Timing, Plant, Formation, Current, Navigation, Sensor)."""
    Tc = spec.controller_period
    pl = su.plant
    sr, sb = spec.range_noise_std, math.radians(spec.bearing_noise_std_deg)
    gx0, gy0, gnx, gny = spec.current_grid() if spec.current_field == "spatial" else (0.0, 0.0, 1, 1)
    timing = L.Timing(n_steps=int(n_steps), substeps=int(spec.substeps), dt=float(spec.dt), rec_every=int(rec_every),
                      sens_every=int(round(spec.sensor_dt / Tc)))
    plant = L.Plant(mode=int(pl.mode), linear=pl.linear, nonlinear=pl.nonlinear, thrust_gain=float(pl.thrust_gain),
                    t_op=float(ctl.thrust), u_op=float(ctl.speed), tmin=float(spec.thrust_min), tmax=float(spec.thrust_max),
                    dmax=float(spec.rudder_limit), uref=float(spec.speed), aw_int=bool(spec.anti_windup))
    cur = L.Current(c_max=float(spec.current_max if current else 0.0), c_std=float(spec.current_step_std if current else 0.0),
                    every=int(max(1, round(spec.current_dt / Tc))), cross_only=spec.current_components == "cross",
                    spatial=spec.current_field == "spatial", origin=np.array([gx0, gy0]),
                    spacing=float(spec.current_correlation_length), nx=int(gnx), ny=int(gny))
    nav = L.Navigation(range_std=float(sr), bearing_std=float(sb), ekf_q=float(spec.ekf_accel_std),
                       use_ekf=bool(spec.estimator == "ekf" or (spec.estimator == "auto" and (sr > 0 or sb > 0))))
    sensor = L.Sensor(origin=np.array([0.0, 0.0]), cell=float(spec.coverage_cell), swath=float(spec.swath),
                      rmax=float(math.radians(spec.max_turn_rate_deg)), pd=float(spec.detection_probability))
    return timing, plant, su.formation(spec), cur, nav, sensor


def _threads(runs: int) -> int:
    """Threads for a batch: ``NUMBA_NUM_THREADS`` (set per campaign worker), else the usable CPUs
    (numba's own default for that variable)."""
    env = os.environ.get("NUMBA_NUM_THREADS", "").strip()
    n = int(env) if env.isdigit() else len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return max(1, min(runs, int(n or 1)))


def _simulate(spec: MissionSpec, ctl: MissionControllers, su: MissionSetup, x0: np.ndarray, current: bool,
              states: np.ndarray, mines: np.ndarray, n_steps: int, rec_every: int,
              comps: L.Compensators | None = None, sim: Callable[..., None] | None = None) -> L.Outputs:
    """Allocate the outputs and run the kernel (``sim``, default :func:`kernel_simulate`), the
    runs split over threads (no number depends on the split: runs share nothing).

    The plain path: every run at once, records NaN-filled for the whole horizon. Batches take
    :func:`_batch` (reused slots, the same numbers); this one serves :func:`turning_radius`, the
    kernel benchmarks and the tests that compare the two paths and the two kernels.
    """
    R, V = x0.shape[0], x0.shape[1]
    comps = comps if comps is not None else _compensators(spec, ctl, V)
    n_rec = n_steps // rec_every + 1
    nx, ny = grid_shape(spec)
    M = mines.shape[1]
    out = L.Outputs(rec=np.full((R, n_rec, V, L.N_REC), np.nan), rec_run=np.full((R, n_rec, L.N_REC_RUN), np.nan),
                    cov=np.zeros((R, nx, ny), dtype=np.bool_), det_t=np.zeros((R, M)),
                    det_v=np.zeros((R, M), dtype=np.int64), t_done=np.zeros(R), min_sep=np.zeros(R))
    tm, pl, fm, cu, nv, se = _kernel_args(spec, ctl, su, current, n_steps, rec_every)
    runs = L.RunInputs(x0=x0, rng=states, mines=mines)
    sim = sim if sim is not None else kernel_simulate()
    nt = _threads(R)
    if nt == 1:
        sim(tm, pl, comps, fm, cu, nv, se, runs, out, 0, R)
    else:
        cuts = np.linspace(0, R, nt + 1).round().astype(int)
        with ThreadPoolExecutor(nt) as pool:
            futs = [pool.submit(sim, tm, pl, comps, fm, cu, nv, se, runs, out, int(a), int(b))
                    for a, b in zip(cuts[:-1], cuts[1:]) if b > a]
            for f in futs:
                f.result()
    return out


def _initial_state(spec: MissionSpec, su: MissionSetup, side0: float) -> np.ndarray:
    """Vehicles at speed on the start heading, each follower at its formation place (its
    offsets plus one chase constant k per link to the leader)."""
    path = su.path
    psi = path.start_heading
    h = np.array([math.cos(psi), math.sin(psi)])
    x0 = np.zeros((su.V, 7))
    x0[:, 0] = spec.speed
    x0[:, 3] = psi
    x0[0, 4:6] = path.start
    for i in range(1, su.V):
        p = path.start + np.array([side0 * su.lat_off[i], 0.0]) - (su.fwd_off[i] + su.depth[i] * spec.chase_offset) * h
        x0[i, 4:6] = p
    return x0


def turning_radius(spec: MissionSpec, controllers: MissionControllers) -> float:
    """Leader's turning radius for a 90 deg turn under the designed closed loop [m].

    The leader runs straight at ``spec.speed`` and its LOS target jumps by 90 deg (a waypoint
    far abeam); the radius is the *advance* — the distance covered along the original course
    until the heading has turned 90 deg — the distance before a corner at which a circle of
    acceptance must switch so that the vehicle rolls out on the new leg (Fossen 1994, sec. 6.3;
    paper, sec. III). Saturation and the plant of ``spec`` are included; no current.
    """
    spec = _check(spec, controllers, "single", False)
    plant = plant_parameters(spec)
    Tc = spec.controller_period
    wp = np.array([[0.0, 0.0], [0.0, 5000.0]])
    x0 = np.zeros((1, 1, 7))
    x0[0, 0, 0] = spec.speed
    x0[0, 0, 4] = -60.0
    n_steps = round(120.0 / Tc)
    path = MissionPath(waypoints=wp, wp_lane=np.zeros(2, dtype=np.int64), lane_x=np.zeros(1), lane_dir=np.ones(1, dtype=np.int64),
                       follower_side=np.ones(1, dtype=np.int64), corners=np.zeros(0, dtype=np.int64), start=x0[0, 0, 4:6],
                       start_heading=0.0)
    one = np.zeros(1)
    su = MissionSetup(path=path, V=1, lat_off=one, fwd_off=one, ref=-np.ones(1, dtype=np.int64), depth=np.zeros(1, dtype=np.int64),
                      form_mode=0, attach_sign=1.0, racc=0.5, plant=plant, n_steps=n_steps)
    seqs = run_seed_sequences([0])
    out = _simulate(spec, controllers, su, x0, False, stream_states(seqs), np.zeros((1, 0, 2)), n_steps, 1)
    X, psi = out.rec[0, :, 0, L.COL["X"]], out.rec[0, :, 0, L.COL["psi"]]
    k0 = np.nonzero(out.rec_run[0, :, L.RUN_COL["wp_index"]] >= 1)[0][0]
    k90 = k0 + np.nonzero(psi[k0:] >= math.pi / 2)[0]
    if k90.size == 0:
        raise InputError("controllers", "the leader does not complete a 90 deg turn within 120 s")
    return float(X[k90[0]] - X[k0])


def _setup(spec: MissionSpec, controllers: MissionControllers, scenario: str) -> MissionSetup:
    path = mission_path(spec, scenario)
    V = 1 if scenario == "single" else 1 + len(spec.lateral_offsets)
    lat_off = np.zeros(V)
    fwd_off = np.zeros(V)
    if V > 1:
        lat_off[1:] = spec.lateral_offsets
        fwd_off[1:] = spec.forward_offsets
    ref = np.arange(V, dtype=np.int64) - 1 if spec.follower_reference == "adjacent" else np.zeros(V, dtype=np.int64)
    ref[0] = -1
    depth = np.zeros(V, dtype=np.int64)
    for i in range(1, V):
        depth[i] = depth[ref[i]] + 1
    form_mode = 0 if scenario == "multi_swap" else 1
    # attached formation: starboard normal (-sin psi, cos psi) times attach_sign = +X on pass 0
    psi0 = path.start_heading
    attach_sign = float(np.sign(-math.sin(psi0))) * path.follower_side[0]
    racc = spec.acceptance_radius if spec.acceptance_radius is not None else turning_radius(spec, controllers)
    plant = plant_parameters(spec)
    total = float(np.sum(np.hypot(*np.diff(np.vstack([path.start, path.waypoints]), axis=0).T)))
    horizon = min(spec.time_limit, 2.0 * total / spec.speed + 600.0)
    n_steps = math.ceil(horizon / spec.controller_period)
    return MissionSetup(path=path, V=V, lat_off=lat_off, fwd_off=fwd_off, ref=ref, depth=depth, form_mode=form_mode,
                        attach_sign=attach_sign, racc=float(racc), plant=plant, n_steps=n_steps)


def _chunk_size(spec: MissionSpec, scenario: str, keep: bool) -> int:
    """Runs simulated together: up to 16, fewer when their arrays would exceed the memory budget."""
    limit = memory_limit_mb(spec) * 2**20
    one = spec.memory_estimate(scenario, 1, keep)
    if one > limit:
        raise ResourceLimitError("spec", memory_message(one / 2**20, limit / 2**20, "one mission"))
    per = max(1, one - spec.memory_estimate(scenario, 0, keep))
    return int(max(1, min(_CHUNK, (limit - (one - per)) // per)))


def _trajectories(spec: MissionSpec, su: MissionSetup, out: L.Outputs, r: int, t: np.ndarray, mines: np.ndarray,
                  rows: int | None = None) -> dict:
    """Trajectories of run ``r`` of ``out`` (its first ``rows`` record rows; default all)."""
    rec, rec_run = out.rec[r, :rows], out.rec_run[r, :rows]
    valid = np.isfinite(rec[:, 0, L.COL["X"]])
    tr = {n: rec[valid, :, k] for n, k in L.COL.items()}
    tr.update(t=t[valid], wp_index=rec_run[valid, L.RUN_COL["wp_index"]],
              current=rec_run[valid][:, [L.RUN_COL["current_X"], L.RUN_COL["current_Y"]]],
              waypoints=su.path.waypoints, lane_x=su.path.lane_x, mines=mines[r].copy(), detected_by=out.det_v[r].copy(),
              detection_time=out.det_t[r].copy(), coverage=out.cov[r].copy(),
              field=np.array([0.0, 0.0, spec.field_width, spec.field_length]))
    return tr


def recorded_rows(t_done: float, Tc: float, n_steps: int, rec_every: int, n_rec: int) -> int:
    """Rows of ``Outputs.rec`` / ``Outputs.rec_run`` the kernel wrote for one run.

    The kernel records before the plant step of every ``rec_every``-th period and stops at the
    period in which the leader passes its last waypoint (``t_done = step * Tc``, before that
    period's record), so the rows written are ``0 .. ceil(steps / rec_every) - 1``; the rows
    after them keep whatever the buffer held (NaN in a fresh :func:`_simulate` buffer).

    Parameters
    ----------
    t_done : float
        The run's ``Outputs.t_done`` [s]; NaN when it ran the whole horizon.
    Tc : float
        Controller period [s] (``Timing.dt * Timing.substeps``).
    n_steps, rec_every, n_rec : int
        Horizon in controller periods, record interval in periods, rows of the record buffer.

    Returns
    -------
    int
    """
    steps = n_steps if not math.isfinite(t_done) else int(round(t_done / Tc))
    return int(min(n_rec, -(-steps // rec_every)))


class _Slots:
    """Kernel outputs for ``n`` runs at a time, reused run after run (the batch's memory budget).

    Run ``i`` of the batch is simulated in a free slot; once its metrics (and, with ``keep``,
    its trajectories) are taken, the slot is free again. The record rows beyond a run's end
    are not cleared: readers get the rows :func:`recorded_rows` says the kernel wrote.
    """

    def __init__(self, n: int, n_rec: int, V: int, grid: tuple[int, int], M: int, x0one: np.ndarray):
        self.out = L.Outputs(rec=np.empty((n, n_rec, V, L.N_REC)), rec_run=np.empty((n, n_rec, L.N_REC_RUN)),
                             cov=np.zeros((n, *grid), dtype=np.bool_), det_t=np.zeros((n, M)),
                             det_v=np.zeros((n, M), dtype=np.int64), t_done=np.zeros(n), min_sep=np.zeros(n))
        self.runs = L.RunInputs(x0=np.repeat(x0one[None], n, axis=0), rng=np.zeros((n, N_STREAMS), dtype=np.uint64),
                                mines=np.zeros((n, M, 2)))

    def load(self, k: int, rng: np.ndarray, mines: np.ndarray) -> None:
        """Prepare slot ``k`` for a run with random-stream states ``rng`` and mine field ``mines``."""
        self.runs.rng[k] = rng
        self.runs.mines[k] = mines
        self.out.cov[k] = False  # the kernel only ever sets cells


def _batch(spec, controllers, scenario, current, seeds, keep: bool):
    """Per-run metrics (and with ``keep`` trajectories) of the runs of ``seeds``, in run order.

    The runs go through the kernel one by one on :func:`_threads` threads, in two slots of
    outputs per thread (at most :func:`_chunk_size`); the calling thread computes each run's
    metrics while the kernel threads go on with the next runs (no number depends on that: runs
    share nothing).
    """
    seqs = run_seed_sequences(seeds)
    if not seqs:
        raise InputError("seeds", "must contain at least one seed")
    nt = _threads(len(seqs))
    # slots: one per kernel thread and one more each to fill while the calling thread reads a run
    # (a single slot without threads), at most what the memory budget allows; few slots also
    # mean few fresh pages to fault in and a buffer that stays in cache
    n_slots = min(_chunk_size(spec, scenario, keep), len(seqs), 2 * nt if nt > 1 else 1)
    su = _setup(spec, controllers, scenario)
    rec_every = round(spec.record_dt / spec.controller_period)
    n_rec = su.n_steps // rec_every + 1
    comps = _compensators(spec, controllers, su.V)
    args = _kernel_args(spec, controllers, su, current, su.n_steps, rec_every)
    Tc = args[0].dt * args[0].substeps
    mines, states = mine_field(spec, seqs), stream_states(seqs)
    slots = _Slots(n_slots, n_rec, su.V, grid_shape(spec), mines.shape[1], _initial_state(spec, su, su.path.follower_side[0]))
    t = np.arange(n_rec) * spec.record_dt
    sim = kernel_simulate()
    tm, pl, fm, cu, nv, se = args

    def run(i: int) -> None:
        k = i % n_slots
        sim(tm, pl, comps, fm, cu, nv, se, slots.runs, slots.out, k, k + 1)

    out_m, out_t = [], []
    with contextlib.ExitStack() as stack:
        pool = stack.enter_context(ThreadPoolExecutor(nt)) if nt > 1 else None
        futs: dict[int, Any] = {}
        stack.callback(lambda: [f.cancel() for f in futs.values()])  # on an error: no more runs
        for i in range(len(seqs)):
            while len(futs) < n_slots and i + len(futs) < len(seqs):  # fill the free slots
                j = i + len(futs)
                slots.load(j % n_slots, states[j], mines[j])
                futs[j] = pool.submit(run, j) if pool is not None else None
            f = futs.pop(i)
            if f is not None:
                f.result()
            else:
                run(i)
            k = i % n_slots
            o = slots.out
            rows = recorded_rows(float(o.t_done[k]), Tc, su.n_steps, rec_every, n_rec)
            m = run_metrics(o.rec[k, :rows], o.rec_run[k, :rows], t, su.path, su.lat_off, spec, o.t_done[k],
                            o.min_sep[k], o.cov[k], o.det_v[k])
            m["acceptance_radius_m"] = float(su.racc)
            out_m.append(m)
            if keep:
                out_t.append(_trajectories(spec, su, o, k, t[:rows], slots.runs.mines, rows))
    return out_m, out_t


def run_batch(spec: MissionSpec, controllers: MissionControllers, scenario: str, current: bool,
              seeds: Sequence[int | np.random.SeedSequence]) -> BatchResult:
    """Run one mission per seed (Monte Carlo batch); per-run metrics only.

    Parameters
    ----------
    spec : MissionSpec
    controllers : MissionControllers
        Continuous compensators of the design (see :func:`controllers_from_design`).
    scenario : {"single", "multi", "multi_swap"}
    current : bool
        Random-walk ocean current on/off.
    seeds : sequence of int or numpy.random.SeedSequence
        Run ``i`` uses ``seeds[i]`` only (mines, current, noise, detections).
    """
    spec = _check(spec, controllers, scenario, current)
    if isinstance(seeds, (int, np.integer, np.random.SeedSequence)):
        raise InputError("seeds", "must be a sequence of seeds, not a single seed")
    m, _ = _batch(spec, controllers, scenario, bool(current), list(seeds), keep=False)
    return BatchResult(scenario=scenario, current=bool(current), metrics=tuple(m))


def run_mission(spec: MissionSpec, controllers: MissionControllers, scenario: str, current: bool,
                seed: int | np.random.SeedSequence) -> MissionResult:
    """Run one mission and keep its trajectories (same numbers as run ``seed`` of a batch)."""
    spec = _check(spec, controllers, scenario, current)
    m, tr = _batch(spec, controllers, scenario, bool(current), [seed], keep=True)
    return MissionResult(scenario=scenario, current=bool(current), metrics=m[0], trajectories=tr[0])


def run_table1(spec: MissionSpec, controllers: MissionControllers, seed: int | np.random.SeedSequence) -> Table1Result:
    """The six Table 1 missions; mission ``k`` uses ``SeedSequence(seed).spawn(6)[k]``."""
    spec = _check(spec, controllers, "single", False)
    if isinstance(seed, np.random.SeedSequence):
        root = seed
    elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool) and seed >= 0:
        root = np.random.SeedSequence(int(seed))
    else:
        raise InputError("seed", f"must be an int >= 0 or a SeedSequence, got {seed!r}")
    kids = root.spawn(6)
    racc = spec.acceptance_radius if spec.acceptance_radius is not None else turning_radius(spec, controllers)
    spec_r = spec.model_copy(update={"acceptance_radius": racc})
    rows = []
    k = 0
    for cur in (False, True):
        for sc in SCENARIOS:
            rows.append(run_mission(spec_r, controllers, sc, cur, kids[k]))
            k += 1
    return Table1Result(rows=tuple(rows), acceptance_radius=float(racc))
