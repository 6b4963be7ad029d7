"""The report section "Robustness to parameter uncertainty" (registered through
:mod:`lqgltr.report.sections`; shown when a plant of the study has an ``uncertainty:`` box).

It states, per plant: the box (every parameter, its range and the reason given for it), the robust
stability margin bounds of the target loop, plain LQG and LQG/LTR with the critical frequency and
the destabilizing values, and their nominal and worst-case disk margins side by side
(:func:`lqgltr.robust_study.study_robustness`); a figure draws each loop's mixed-mu upper bound over
frequency and the exact closed loop along the line from the nominal to its destabilizing point. For a mission study whose box is on the
vehicle's named coefficients, one Table 1 mission (the platoon, with current) is flown on the
nonlinear plant at the nominal coefficients and at the worst case of the LQG/LTR loop
(:func:`worst_case_mission`). ``results.json`` gets the key ``robustness`` (``docs/record.md``).

The numerics (one :func:`lqgltr.robust_study.plant_robustness` per plant with a box, the first
plant's with its worst-case mission) are registered as background parts
(:func:`lqgltr.report.sections.register_background`, key :data:`BACKGROUND`): ``lqgltr report``
computes each plant's in a process of its own beside the rest of the report.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from lqgltr import mission
from lqgltr.report.figures import new_figure
from lqgltr.report.sections import (
    FunctionSection,
    ReportFigure,
    SectionContent,
    SectionInputs,
    register_background,
    register_section,
)
from lqgltr.robust_study import PlantRobustness, plant_robustness

__all__ = ["BACKGROUND", "MISSION", "fig_robustness", "robustness_parts", "robustness_tables", "worst_case_mission"]

#: Key of the section's background numerics (:meth:`SectionInputs.background`).
BACKGROUND = "robustness"

#: The Table 1 mission flown at the worst case: (scenario, current).
MISSION = ("multi", True)
_LOOP_STYLE = {"target": ":", "lqg": "--", "ltr": "-"}


def _g(x: float, digits: int = 3) -> str:
    return "–" if x is None or not np.isfinite(x) else f"{x:.{digits}g}"


def _change(values: Mapping[str, float], box: Sequence[Any]) -> str:
    """``name ×0.88`` per parameter of a point: the factor on its nominal (the value for a zero nominal)."""
    parts = []
    for u in box:
        if u.name not in values:
            continue
        v = values[u.name]
        parts.append(f"{u.name} ×{v / u.nominal:.3g}" if u.nominal != 0.0 else f"{u.name} = {v:.3g}")
    return ", ".join(parts) or "–"


def robustness_tables(rob: Sequence[PlantRobustness], first: int) -> list[dict[str, Any]]:
    """Two tables per report: the boxes, and the loops' margins (numbered from ``first``)."""
    box_rows, loop_rows = [], []
    groups: list[tuple[list[str], tuple[Any, ...]]] = []  # plants sharing one box are listed once
    for r in rob:
        same = [g for g in groups if [u.to_dict() for u in g[1]] == [u.to_dict() for u in r.box]]
        if same:
            same[0][0].append(r.plant)
        else:
            groups.append(([r.plant], r.box))
    for plants, box_ in groups:
        for u in box_:
            rng = f"±{u.percent:.3g} %" if u.percent is not None else f"[{u.low:.4g}, {u.high:.4g}]"
            box_rows.append({"cells": [", ".join(plants), u.name, f"{u.nominal:.4g}", rng, u.reason or "–"]})
    for r in rob:
        for lp in r.loops:
            loop_rows.append({"cells": [
                f"{r.plant}: {lp.name}", f"[{_g(lp.lower)}, {_g(lp.upper)}]", _g(lp.critical_frequency),
                _change(lp.destabilizing, r.box) + ("" if lp.verified or not lp.destabilizing else " (not verified)"),
                _g(lp.disk_nominal), f"[{_g(lp.disk_worst[0])}, {_g(lp.disk_worst[1])}]"]})
    head = [[{"text": t} for t in ("plant", "parameter", "nominal", "range", "why this range")]]
    box = {"id": "tab-robust-box", "number": str(first), "title": "The parameter box", "header": head,
           "rows": box_rows, "cls": "robust-box"}
    head2 = [[{"text": t} for t in ("loop", "robust stability margin", "critical ω [rad/s]",
                                    "destabilizing values (factor on the nominal)", "disk α nominal",
                                    "worst-case disk α over the box")]]
    note = ("Margins in normalized units: 1 is the declared box; the loop is stable for every parameter "
            "vector in the box scaled by less than the lower bound, and the destabilizing values, at the upper "
            "bound, put a closed-loop pole on the stability boundary.")
    disc = sorted({r.discretization for r in rob if r.discretization})
    if disc:
        note += f" Sampled plants: {'; '.join(disc)} (docs/robust.md, \"In a study\")."
    loops = {"id": "tab-robust-loops", "number": str(first + 1),
             "title": "Robust stability and worst-case disk margins: target, plain LQG and LQG/LTR",
             "header": head2, "rows": loop_rows, "note": note}
    return [box, loops]


def fig_robustness(curves: Sequence[tuple[str, str, Sequence[float], Sequence[float], Sequence[float],
                                           Sequence[float]]], discrete: bool) -> Figure:
    """Left: the mixed-mu upper bound over frequency of each loop (the robust stability margin's
    lower bound is ``1 / max``; above 1 the box may hold a destabilizing point). Right: the exact
    closed loop along each loop's line from the nominal to its destabilizing point.

    ``curves``: ``(label, loop key, omega, mu_upper, scales, boundary distances)``.
    """
    fig = new_figure(3.0)
    ax_mu, ax_ray = fig.subplots(1, 2)
    for label, key, w, mu, s, b in curves:
        style = _LOOP_STYLE.get(key, "-")
        if len(w):
            ax_mu.semilogx(w, mu, style, label=label)
        if len(s):
            ax_ray.plot(s, b, style, label=label)
    ax_mu.axhline(1.0, color="0.6", lw=0.8, ls="-.")
    ax_mu.set_xlabel("ω [rad/s]")
    ax_mu.set_ylabel("μ upper bound (1 / margin)")
    ax_mu.legend(fontsize="x-small")
    ax_ray.axhline(0.0, color="0.3", lw=0.8)
    ax_ray.axvline(1.0, color="0.6", lw=0.8, ls="-.")
    ax_ray.set_xlabel("scale of the box (worst direction)")
    ax_ray.set_ylabel("max |z| − 1" if discrete else "max Re s [rad/s]")
    return fig


def worst_case_mission(inputs: SectionInputs, r: PlantRobustness) -> dict[str, Any] | None:
    """The :data:`MISSION` on the nonlinear plant at the nominal coefficients and at the LQG/LTR
    loop's worst case (its destabilizing point when that lies in the box, else the worst-case
    disk-margin point), via the mission's ``coefficient_factors``; None when the study has no
    mission or the box is not on named coefficients of the mission's coefficient set."""
    return _worst_case(inputs.cfg, inputs.design, r)


def _worst_case(cfg: Any, design: Any, r: PlantRobustness) -> dict[str, Any] | None:
    """:func:`worst_case_mission` of the study ``cfg`` and its design."""
    if cfg.mission is None or any(u.entry is not None for u in r.box):
        return None
    lp = r.loop("ltr")
    worst = dict(lp.destabilizing) if lp.destabilizing and lp.upper <= 1.0 else dict(lp.disk_worst_values)
    if not worst:
        return None
    nominal = {u.name: u.nominal for u in r.box}
    factors = {k: v / nominal[k] for k, v in worst.items() if nominal[k] != 0.0}
    spec = cfg.mission_spec().model_copy(update={"plant": "nonlinear", "coefficients": "paper_consistent"})
    ctl = mission.controllers_from_design(design, leader=spec.leader_plant, follower=spec.follower_plant)
    scenario, current = MISSION
    rows = []
    for label, upd in (("nominal coefficients", {}), ("worst case", {"coefficient_factors": factors})):
        m = mission.run_mission(spec.model_copy(update=upd), ctl, scenario, current, cfg.seed).metrics
        rows.append({"label": label, "t_total_min": float(m["t_total_min"]),
                     "sigma_tr": [float(x) for x in m["sigma_tr"]], "convergence_mean_s": float(m["convergence_mean_s"]),
                     "overshoot_pct": float(m["overshoot_pct"][0])})
    return {"plant": r.plant, "scenario": scenario, "current": current, "factors": factors,
            "point": "destabilizing" if lp.upper <= 1.0 else "worst-case disk margin", "rows": rows}


def _mission_table(run: Mapping[str, Any], number: int) -> dict[str, Any]:
    rows = [{"cells": [row["label"], _g(row["t_total_min"], 4), ", ".join(_g(x) for x in row["sigma_tr"]),
                       _g(row["convergence_mean_s"]), _g(row["overshoot_pct"])]} for row in run["rows"]]
    head = [[{"text": t} for t in ("plant", "t_total [min]", "σ_tr per vehicle [m]", "mean convergence [s]",
                                   "leader overshoot [%]")]]
    fac = ", ".join(f"{k} ×{v:.3g}" for k, v in sorted(run["factors"].items()))
    return {"id": "tab-robust-mission", "number": str(number),
            "title": f"One Table 1 mission (the platoon, {'with' if run['current'] else 'without'} current) at the "
                     f"nominal and at the worst-case coefficients",
            "header": head, "rows": rows,
            "note": f"Nonlinear plant; worst case: the {run['point']} point of the {run['plant']}'s LQG/LTR loop "
                    f"({fac}), applied to every vehicle; the study's seed."}


def _plant_part(cfg: Any, design: Any, pd: Any, first: bool) -> tuple[PlantRobustness, dict[str, Any] | None]:
    """One plant's robustness (:func:`lqgltr.robust_study.plant_robustness`) and, for the first
    plant with a box, its :func:`worst_case_mission` (else None)."""
    r = plant_robustness(pd)
    return r, (_worst_case(cfg, design, r) if first else None)


def robustness_parts(cfg: Any, design: Any) -> list[Any]:
    """The section's background parts (:func:`lqgltr.report.sections.register_background`): one
    per plant of ``design`` with an ``uncertainty:`` box, in order (as
    :func:`lqgltr.robust_study.study_robustness`); each returns ``(PlantRobustness, mission)``."""
    plants = [pd for pd in design.plants if pd.data.uncertainty]
    return [functools.partial(_plant_part, cfg, design, pd, i == 0) for i, pd in enumerate(plants)]


def _build(inputs: SectionInputs) -> SectionContent:
    parts = inputs.background(BACKGROUND)
    rob = tuple(r for r, _ in parts)
    tables = robustness_tables(rob, inputs.first_table)
    results: dict[str, Any] = {"robustness": [r.to_dict() for r in rob]}
    run = parts[0][1] if parts else None
    if run is not None:
        tables.append(_mission_table(run, inputs.first_table + len(tables)))
        results["robustness_mission"] = run
    figs = []
    for i, r in enumerate(rob):
        curves = [(lp.name, lp.key, lp.omega, lp.mu_upper, lp.ray[0], lp.ray[1]) for lp in r.loops]
        if any(c[2] or c[4] for c in curves):
            discrete = inputs.design.plant(r.plant).dt is not None
            figs.append(ReportFigure(
                f"robust-rays-{r.plant}", f"{inputs.first_figure}{'abcdefgh'[i] if len(rob) > 1 else ''}",
                f"{r.plant}: robust stability of the three loops over the parameter box",
                "Left: mixed-μ upper bound over frequency (its peak is 1 / the lower bound of the margin; "
                "dash-dotted: the box). Right: the exact closed loop (on the exact ZOH plant for a sampled "
                "design) on the line from the nominal parameters to 1.25 times each loop's destabilizing point; "
                "target dotted, plain LQG dashed, LQG/LTR solid",
                fig_robustness, (curves, discrete)))
    summary = tuple(f"{r.plant}: LQG/LTR robustly stable over {_g(r.loop('ltr').lower)} × the parameter box "
                    f"(target {_g(r.loop('target').lower)}, plain LQG {_g(r.loop('lqg').lower)})" for r in rob)
    return SectionContent(context={"tables": tables, "plants": [r.plant for r in rob],
                                   "figure_ids": [f.id for f in figs]}, figures=tuple(figs),
                          results=results, tables=len(tables), figure_numbers=1 if figs else 0, summary=summary)


def _applies(inputs: SectionInputs) -> bool:
    return any(p.resolve().uncertainty for p in inputs.cfg.plants)


register_background(BACKGROUND, robustness_parts)
SECTION = register_section(FunctionSection(
    id="robust", title="Robustness to parameter uncertainty", order=65, template="section_robust.html.j2",
    build_fn=_build, applies_fn=_applies, templates=Path(__file__).parent / "templates"))
