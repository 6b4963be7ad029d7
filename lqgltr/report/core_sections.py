"""The report's own sections, registered through :mod:`lqgltr.report.sections`: summary, design,
margins, assumptions, definitions (the theory the report uses, so that it needs no other document)
and provenance (every study has them; the margins only with margins).

The design and margins sections render two parts of one computation, the design view
(:func:`lqgltr.report.design_view.design_section` with the compact margins table and the
margin-vs-ρ figure of :mod:`lqgltr.report.margins_compact`), shared through
:meth:`SectionInputs.shared`.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any

from lqgltr.report import context as C
from lqgltr.report.design_view import design_section, figure_letter
from lqgltr.report.margins_compact import (
    MARGIN_SWEEP_POINTS,
    compact_margins_table,
    fig_margin_sweep,
    plant_margin_sweep,
)
from lqgltr.report.provenance import provenance_rows
from lqgltr.report.sections import (
    FunctionSection,
    SectionContent,
    SectionInputs,
    register_background,
    register_section,
)

__all__ = ["MARGIN_SWEEPS", "compact_margins", "design_context", "margin_sweep_parts"]

#: Key of the margin-vs-ρ data of every plant among the background numerics
#: (:func:`lqgltr.report.sections.register_background`: one part per plant, computed beside the
#: missions by ``lqgltr report``).
MARGIN_SWEEPS = "margin_sweeps"


def _has_margins(design: Any) -> bool:
    return all(pd.margins is not None for pd in design.plants)


def margin_sweep_parts(cfg: Any, design: Any) -> list[Callable[[], Any]]:
    """The background parts of :data:`MARGIN_SWEEPS`: :func:`plant_margin_sweep` of every plant,
    in order (none when a plant was designed without margins)."""
    return [functools.partial(plant_margin_sweep, pd) for pd in design.plants] if _has_margins(design) else []


def compact_margins(dctx: dict[str, Any], design: Any, sweeps: Callable[[], list[Any]] | None = None) -> None:
    """Replace the per-plant, per-side margins tables of ``dctx`` by one compact table and add the
    margin-vs-ρ figure (:mod:`lqgltr.report.margins_compact`); the full tables stay in
    ``results.json`` (``design.<plant>.margins``). In place.

    ``sweeps``: a function returning the margin-vs-ρ data of every plant, else computed here."""
    old = dctx["margin_tables"]
    if not old:
        return
    first = int(old[0]["number"])
    # from the record (its margins rows carry their loop kind)
    table, verdicts = compact_margins_table({name: rec["margins"] for name, rec in dctx["results"].items()}, str(first))
    dctx["margin_tables"] = [table]
    dctx["next_table"] = first + 1
    dctx["margin_verdicts"] = verdicts
    data = sweeps() if sweeps is not None else [plant_margin_sweep(pd) for pd in design.plants]
    sweeps_ = [(pd.name, ms, float(pd.choice.rho)) for pd, ms in zip(design.plants, data)]
    many = len(design.plants) > 1
    prefix = str(dctx["figures"][0].number).rstrip("abcdefghijklmnopqrstuvwxyz") if dctx["figures"] else "1"
    number = f"{prefix}{figure_letter(len(design.plants))}" if many else f"{prefix}‴"
    dctx["figures"].append(C.ReportFigure(
        "margins-rho", number,
        "Multiloop disk margin against ρ",
        f"α of K_ρ P (plant input, solid) and P K_ρ (plant output, dashed) at {MARGIN_SWEEP_POINTS} values of the "
        "ρ sweep and the chosen one, beside the target "
        "loop's α (dotted) and plain LQG's (grey); the chosen ρ is marked",
        fig_margin_sweep, (sweeps_,)))


def design_context(inputs: SectionInputs) -> dict[str, Any]:
    """The design view of the study, computed once per report (shared by the design and margins
    sections): figures numbered from :attr:`SectionInputs.first_figure` of the design section."""
    def make() -> dict[str, Any]:
        dctx = design_section(inputs.design, rho_family=inputs.rspec.rho_family,
                              figure_prefix=str(inputs.first_figure))
        sweeps = (lambda: inputs.background(MARGIN_SWEEPS)) if _has_margins(inputs.design) else None
        compact_margins(dctx, inputs.design, sweeps)
        return dctx
    return inputs.shared("design", make)


def _design(inputs: SectionInputs) -> SectionContent:
    dctx = design_context(inputs)
    return SectionContent(
        context={"plants": dctx["plants"], "sides": dctx["sides"], "domains": dctx["domains"]}, figures=tuple(dctx["figures"]), results={"design": dctx["results"]},
        tables=dctx["next_table"] - inputs.first_table, figure_numbers=1, summary=tuple(dctx["summary"]))


def _margins(inputs: SectionInputs) -> SectionContent:
    return SectionContent(context={"tables": design_context(inputs)["margin_tables"]})


def _summary(inputs: SectionInputs) -> SectionContent:
    return SectionContent(context={"description": inputs.cfg.description})


def _has_mission(inputs: SectionInputs) -> bool:
    return inputs.simulation is not None


def _assumptions(inputs: SectionInputs) -> SectionContent:
    cfg = inputs.cfg
    mission = _has_mission(inputs)
    atable, adata = C.assumptions_table([("mission", getattr(cfg, "mission", None))] if mission else [],
                                        str(inputs.first_table))
    if not mission:
        atable["title"] = "Design choices of the study"
        atable["note"] = "Every value is set in the study file."
    atable["rows"] = C.plant_assumptions(inputs.design) + atable["rows"]
    return SectionContent(context={"table": atable, "mission": mission}, results={"assumptions": adata}, tables=1)


def _definitions(inputs: SectionInputs) -> SectionContent:
    return SectionContent(context={"domains": design_context(inputs)["domains"]})


def _provenance(inputs: SectionInputs) -> SectionContent:
    prov = inputs.provenance
    return SectionContent(context={"rows": provenance_rows(prov), "command": prov["command"]},
                          results={"provenance": dict(prov)})


for _s in (
    FunctionSection("summary", "Summary", 10, "section_summary.html.j2", _summary),
    FunctionSection("design", "Plants and LQG/LTR design", 20, "section_design.html.j2", _design),
    FunctionSection("margins", "Robustness margins", 30, "section_margins.html.j2", _margins,
                    lambda inputs: bool(design_context(inputs)["margin_tables"])),
    FunctionSection("assumptions", "Assumptions", 900, "section_assumptions.html.j2", _assumptions),
    FunctionSection("definitions", "Definitions", 950, "section_definitions.html.j2", _definitions),
    FunctionSection("provenance", "Provenance", 1000, "section_provenance.html.j2", _provenance),
):
    register_section(_s)
register_background(MARGIN_SWEEPS, margin_sweep_parts)
