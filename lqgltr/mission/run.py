"""Public mission API: one mission, a Monte Carlo batch, and the six Table 1 missions.

The last stage of the mission pipeline (:mod:`lqgltr.mission.setup` -> :mod:`~lqgltr.mission.simulate`
-> :mod:`~lqgltr.mission.batch` -> here); :func:`turning_radius` is re-exported from
:mod:`lqgltr.mission.simulate`. See docs/mission.md. Run ``i`` of a batch draws all its randomness (mines, current, noise,
detections) from ``seeds[i]`` only, so results do not depend on how a batch is chunked.
"""

from __future__ import annotations

from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from lqgltr.errors import InputError
from lqgltr.mission.batch import batch_runs
from lqgltr.mission.config import MissionSpec
from lqgltr.mission.controller import MissionControllers
from lqgltr.mission.guidance import SCENARIOS
from lqgltr.mission.setup import check_inputs
from lqgltr.mission.simulate import kernel_threads, turning_radius
from lqgltr.remus import paper_values

__all__ = ["BatchResult", "MissionResult", "Table1Result", "run_batch", "run_mission", "run_table1", "turning_radius"]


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
    psi_d, rel_err, rudder_cmd`` (n, V), ``wp_index``, ``current`` (n, 2), ``waypoints``, ``mines``,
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
    spec = check_inputs(spec, controllers, scenario, current)
    if isinstance(seeds, (int, np.integer, np.random.SeedSequence)):
        raise InputError("seeds", "must be a sequence of seeds, not a single seed")
    m, _ = batch_runs(spec, controllers, scenario, bool(current), list(seeds), keep=False)
    return BatchResult(scenario=scenario, current=bool(current), metrics=tuple(m))


def run_mission(spec: MissionSpec, controllers: MissionControllers, scenario: str, current: bool,
                seed: int | np.random.SeedSequence) -> MissionResult:
    """Run one mission and keep its trajectories (same numbers as run ``seed`` of a batch)."""
    spec = check_inputs(spec, controllers, scenario, current)
    m, tr = batch_runs(spec, controllers, scenario, bool(current), [seed], keep=True)
    return MissionResult(scenario=scenario, current=bool(current), metrics=m[0], trajectories=tr[0])


def run_table1(spec: MissionSpec, controllers: MissionControllers, seed: int | np.random.SeedSequence) -> Table1Result:
    """The six Table 1 missions; mission ``k`` uses ``SeedSequence(seed).spawn(6)[k]``.

    The missions share nothing, so they run on :func:`~lqgltr.mission.simulate.kernel_threads`
    threads (the kernel releases the GIL): the numbers do not depend on the threads."""
    spec = check_inputs(spec, controllers, "single", False)
    if isinstance(seed, np.random.SeedSequence):
        root = seed
    elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool) and seed >= 0:
        root = np.random.SeedSequence(int(seed))
    else:
        raise InputError("seed", f"must be an int >= 0 or a SeedSequence, got {seed!r}")
    kids = root.spawn(6)
    racc = spec.acceptance_radius if spec.acceptance_radius is not None else turning_radius(spec, controllers)
    spec_r = spec.model_copy(update={"acceptance_radius": racc})
    cases = [(sc, cur) for cur in (False, True) for sc in SCENARIOS]

    def one(k: int) -> MissionResult:
        return run_mission(spec_r, controllers, cases[k][0], cases[k][1], kids[k])

    nt = kernel_threads(len(cases))
    if nt == 1:
        rows = [one(k) for k in range(len(cases))]
    else:
        with ThreadPoolExecutor(nt) as pool:
            rows = list(pool.map(one, range(len(cases))))
    return Table1Result(rows=tuple(rows), acceptance_radius=float(racc))
