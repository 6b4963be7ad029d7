"""The paper's report sections (Okamoto et al. 2004), registered through :mod:`lqgltr.report.sections`.

A study with a ``mission:`` section gets the paper's figure numbering (Figs. 1–2 of the paper,
the vehicle and the block diagram, are not redrawn; the design is Fig. 3), the formation
(Figs. 4–5), the mission simulation (Figs. 6–9 and the coverage), Table 1 with the nonlinear
plant and the campaign sweeps, the paper's quantitative claims, and, with ``fidelity.json`` of
``lqgltr calibrate``, the verdict (above the summary) and its attribution and calibration tables;
then the continuous design beside the sampled one and plain LQG under physically derived noise
(:mod:`lqgltr.remus.design_variants`, recorded as ``design_variants``, viewed by
:mod:`lqgltr.remus.variants_view`).

The views are :mod:`lqgltr.report.mission_view` (with :mod:`lqgltr.report.mission_tables`,
:mod:`lqgltr.report.mission_claims`, :mod:`lqgltr.report.figures_mission`) and
:mod:`lqgltr.report.fidelity_view`; the paper's numbers come from :mod:`lqgltr.remus.paper_values`
through them. The report core imports none of this: it lists this module in
:data:`lqgltr.report.sections.SECTION_MODULES`.
"""

from __future__ import annotations

import functools
from typing import Any

from lqgltr.fidelity.config import study_digest
from lqgltr.mission.config import MissionSpec
from lqgltr.remus.design_variants import design_variants
from lqgltr.remus.variants_view import variants_section
from lqgltr.report.fidelity_view import fidelity_section
from lqgltr.report.mission_view import mission_section
from lqgltr.report.sections import (
    FunctionSection,
    SectionContent,
    SectionInputs,
    register_background,
    register_section,
)

__all__ = ["DESIGN_VARIANTS", "PAPER_FIGURES_BEFORE_DESIGN", "design_variant_parts", "mission_context"]

#: Key of :func:`lqgltr.remus.design_variants.design_variants` among the background numerics
#: (:func:`lqgltr.report.sections.register_background`; ``lqgltr report`` computes it beside the
#: missions).
DESIGN_VARIANTS = "design_variants"

#: Figures of the paper before the design's Fig. 3 (the vehicle, the block diagram), not redrawn:
#: their numbers are kept free so that the report's figures carry the paper's numbers.
PAPER_FIGURES_BEFORE_DESIGN = 2


def _has_mission(inputs: SectionInputs) -> bool:
    return inputs.simulation is not None


def _has_fidelity(inputs: SectionInputs) -> bool:
    return inputs.fidelity is not None and inputs.simulation is not None


def mission_context(inputs: SectionInputs) -> dict[str, Any]:
    """The mission view (:func:`lqgltr.report.mission_view.mission_section`), computed once per
    report and shared by the four mission sections; tables numbered from the first one's."""
    spec = inputs.cfg.mission if inputs.cfg.mission is not None else MissionSpec()
    return inputs.shared("mission", lambda: mission_section(
        spec, inputs.simulation, inputs.campaign, table0=inputs.first_table, counterpart=inputs.counterpart,
        seed=inputs.cfg.seed))


def _sampled_input_plants(design: Any) -> bool:
    return any(p.dt is not None and p.data.side == "input" for p in design.plants)


def design_variant_parts(cfg: Any, design: Any) -> list[Any]:
    """The background part of :data:`DESIGN_VARIANTS`: the study's design variants, for a mission
    study with a plant designed at a rate on the input side (the design-variants section's case),
    else none."""
    if getattr(cfg, "mission", None) is None or not _sampled_input_plants(design):
        return []
    return [functools.partial(design_variants, cfg, design)]


def _design_variants(inputs: SectionInputs) -> Any:
    """:func:`lqgltr.remus.design_variants.design_variants` of the study, computed once per report
    (in the background when the build started it, :func:`design_variant_parts`)."""
    got = inputs.background(DESIGN_VARIANTS)
    return got[0] if got else inputs.shared("design_variants (here)",
                                                    lambda: design_variants(inputs.cfg, inputs.design))


def _fidelity_context(inputs: SectionInputs) -> dict[str, Any]:
    return inputs.shared("fidelity", lambda: fidelity_section(
        inputs.fidelity, inputs.design, stale=inputs.fidelity.get("study_digest") != study_digest(inputs.cfg),
        variants=_design_variants(inputs).to_json_dict() if _has_variants(inputs) else None))


def _has_variants(inputs: SectionInputs) -> bool:
    return _has_mission(inputs) and _sampled_input_plants(inputs.design)


def _variants(inputs: SectionInputs) -> SectionContent:
    # the continuous design beside the sampled one, and plain LQG under physical noise: computed
    # once (lqgltr.remus.design_variants), recorded in results.json, and the view reads the record
    v = _design_variants(inputs)
    rec = v.to_json_dict()
    ctx, figs, n_tables = variants_section(rec, v, table0=inputs.first_table, figure0=inputs.first_figure)
    return SectionContent(context=ctx, figures=figs, results={"design_variants": rec}, tables=n_tables,
                          figure_numbers=1 if figs else 0)


def _reserved(inputs: SectionInputs) -> SectionContent:
    return SectionContent(figure_numbers=PAPER_FIGURES_BEFORE_DESIGN)


def _mission(inputs: SectionInputs) -> SectionContent:
    mctx = mission_context(inputs)
    results = dict(mctx["results"])
    if _has_fidelity(inputs) and "claims" in _fidelity_context(inputs)["results"]:
        results.pop("claims", None)  # the fidelity study's claims (with intervals and status) replace them
    # Figs. 4 to 10 (the coverage): seven numbers after the design's Fig. 3
    return SectionContent(context=mctx, figures=tuple(mctx["figures"]), results=results, tables=mctx["n_tables"],
                          figure_numbers=7, summary=tuple(mctx["summary"]))


def _part(inputs: SectionInputs) -> SectionContent:
    return SectionContent(context=mission_context(inputs))


def _verdict(inputs: SectionInputs) -> SectionContent:
    fctx = _fidelity_context(inputs)
    # the one-figure verdict (Fig. V, numbered by the view, not by the registry)
    return SectionContent(context=fctx, results=fctx["results"], figures=tuple(fctx.get("figures", ())))


def _detail(inputs: SectionInputs) -> SectionContent:
    return SectionContent(context=_fidelity_context(inputs))


for _s in (
    FunctionSection("verdict", "Verdict: reproduction fidelity", 5, "fidelity.html.j2", _verdict, _has_fidelity,
                    numbered=False),
    FunctionSection("paper-figures", "Figures 1–2 of the paper", 15, "section_none.html.j2", _reserved, _has_mission,
                    numbered=False),
    FunctionSection("mission", "Formation and formation swap", 40, "section_mission.html.j2", _mission, _has_mission),
    FunctionSection("simulation", "Mission simulation", 50, "section_simulation.html.j2", _part, _has_mission),
    FunctionSection("table1", "Table 1 reproduced", 60, "section_table1.html.j2", _part, _has_mission),
    FunctionSection("claims", "Quantitative claims of the paper", 70, "section_claims.html.j2", _part, _has_mission),
    FunctionSection("fidelity-detail", "Attribution and calibration", 75, "fidelity_detail.html.j2", _detail,
                    _has_fidelity, numbered=False),
    FunctionSection("design-variants", "The continuous design and physically derived noise", 80,
                    "section_design_variants.html.j2", _variants, _has_variants),
):
    register_section(_s)
register_background(DESIGN_VARIANTS, design_variant_parts)
