"""Render the design report: ``report.html``, ``report.pdf``, ``results.json`` and ``figures/``.

:func:`build_report` runs what is missing (the design of every plant, the six Table 1 missions),
turns the results into the template context (:mod:`lqgltr.report.context`,
:mod:`lqgltr.report.mission_view`), renders the jinja2 template with autoescaping (the study's
text is untrusted input), and prints the same HTML to PDF with WeasyPrint, whose ``@media print``
stylesheet adds page numbers and keeps tables and figures whole.

Everything written is deterministic: SVGs carry no date and fixed ids (see
:func:`lqgltr.report.figures.figure_to_svg`), the HTML no time stamp, JSON is written with sorted
keys, and the PDF gets a fixed identifier and no creation date. Two runs on the same inputs give
byte-identical files.

All files are staged by :func:`lqgltr._io.atomic_output_dir`: a run that fails leaves the previous
report exactly as it was.
"""

from __future__ import annotations

import contextlib
import functools
import multiprocessing
import os
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lqgltr import mission, study
from lqgltr._blas import pinned_blas
from lqgltr._io import atomic_output_dir, atomic_write_text, dumps_json
from lqgltr._procs import die_with_parent
from lqgltr.mission.config import MissionSpec
from lqgltr.report import context as C
from lqgltr.report.config import ReportSpec
from lqgltr.report.figure_step import FigureStep, draw_figures, figure_workers
from lqgltr.report.inputs import load_campaign, load_fidelity
from lqgltr.report.pdf import figure_url, write_pdf
from lqgltr.report.pdf import preload as preload_pdf
from lqgltr.report.provenance import environment, provenance, report_command
from lqgltr.report.render import render_html, resolve_template_dir, stylesheet
from lqgltr.report.sections import SectionInputs, background_parts, build_sections

__all__ = ["ReportArtifacts", "build_report", "make_context"]

#: Significant digits of the numbers in results.json (as printed in the report).
RESULTS_DIGITS = 4
#: Matrix entries below this fraction of their matrix's largest entry are written as 0 in
#: results.json: round-off (``1e-16`` in a dummy column or a gain) differs between BLAS builds.
RESULTS_CLEAN = 1e-12
#: The machine side of the run (versions, BLAS), beside the report; git ignores it and the drift
#: gate does not compare it (:func:`lqgltr.report.provenance.environment`).
ENVIRONMENT_FILE = "environment.json"


@dataclass(frozen=True)
class ReportArtifacts:
    """Files written by :func:`build_report` (paths inside the output directory).

    Iterating yields every written file relative to ``out_dir``.
    """

    out_dir: Path
    html: Path
    pdf: Path | None
    results: Path
    figures: tuple[Path, ...]
    results_data: Mapping[str, Any]
    environment: Path | None = None

    def __iter__(self) -> Iterator[Path]:
        for p in (self.html, self.pdf, self.results, self.environment, *self.figures):
            if p is not None:
                yield p.relative_to(self.out_dir)


def _mission_spec(cfg: Any) -> Any:
    return cfg.mission if cfg.mission is not None else MissionSpec()


def _simulate(cfg: Any, design: Any) -> Any:
    """Table 1 on the study's plant and on the other plant, same seed (``run_table1_both``)."""
    spec = _mission_spec(cfg)
    controllers = mission.controllers_from_design(design, leader=spec.leader_plant, follower=spec.follower_plant)
    return mission.run_table1_both(spec, controllers, cfg.seed)


def _simulate_counterpart(cfg: Any, design: Any) -> Any:
    """Table 1 on the other plant only (the study plant's result was given)."""
    spec = _mission_spec(cfg)
    controllers = mission.controllers_from_design(design, leader=spec.leader_plant, follower=spec.follower_plant)
    return mission.run_table1(mission.counterpart_spec(spec), controllers, cfg.seed)


def build_report(
    cfg: Any,
    out_dir: str | os.PathLike[str] | Any,
    *args: Any,
    design: Any = None,
    simulation: Any = None,
    counterpart_simulation: Any = None,
    campaign: Any = None,
    template_dir: str | os.PathLike[str] | None = None,
    config_path: str | os.PathLike[str] | None = None,
    existing: str | os.PathLike[str] | None = None,
    pdf: bool | None = None,
    fidelity: Any = None,
) -> ReportArtifacts:
    """Design, simulate and write the report of a study into ``out_dir``, atomically.

    Parameters
    ----------
    cfg : lqgltr.config.StudyConfig
        The validated study.
    out_dir : path
        Output directory (created if missing). Files are staged and published in one step; on
        any error the directory is left as it was. ``build_report(cfg, design, out_dir)`` is
        accepted too.
    design : lqgltr.study.StudyDesign, optional
        Computed with :func:`lqgltr.study.design_study` when missing.
    simulation : Table1Result, optional
        Computed with :func:`lqgltr.mission.run_table1` (seed ``cfg.seed``) when missing and the
        study has a ``mission`` section; without one the report is design-only.
    counterpart_simulation : Table1Result, optional
        The same six missions on the other plant — the nonlinear Prestero (2001) model when
        ``mission.plant`` is ``"linear"`` (the design model (2.1)), else (2.1) — with the same
        seed (:func:`lqgltr.mission.run_table1_both`); shown as "Search time and σ_tr on the nonlinear REMUS
        plant" and stored as ``table1_nonlinear``. Computed when missing (seed ``cfg.seed``).
    campaign : CampaignResult, mapping or path, optional
        Monte Carlo summary (``lqgltr sweep``); Table 1 is then also shown with 95 % intervals.
        Default: ``cfg.report.campaign_results``, else ``campaign.json``/``summary.json`` in
        ``existing``.
    template_dir : path, optional
        Template directory overriding the built-in one (anywhere; default
        ``cfg.report.template_dir``, relative to the folder of ``config_path`` and confined to
        it, see :func:`resolve_template_dir`). User templates render sandboxed.
    config_path : path, optional
        The study file, for the "regenerate with" line.
    existing : path, optional
        The final report directory when ``out_dir`` is a staging directory (the CLI's case).
    pdf : bool, optional
        Override ``cfg.report.pdf`` (e.g. ``False`` for a fast HTML-only build). The HTML does
        not depend on it.
    fidelity : FidelityResult, mapping or path, optional
        Claims, attribution and calibration (``lqgltr calibrate``); shown first, as the verdict.
        Default: ``fidelity/fidelity.json`` in ``existing`` (the report directory).

    Returns
    -------
    ReportArtifacts

    Notes
    -----
    The numerics run with one BLAS thread (:func:`lqgltr._blas.pinned_blas`), so the report's
    bytes do not depend on ``OPENBLAS_NUM_THREADS``. Besides the report, ``environment.json``
    records the package versions and BLAS of the run (see :mod:`lqgltr.report.provenance`).

    Raises
    ------
    ValueError
        With the field name first, for a bad template directory or campaign file.
    """
    with pinned_blas():
        return _build_report(cfg, out_dir, *args, design=design, simulation=simulation,
                             counterpart_simulation=counterpart_simulation, campaign=campaign,
                             template_dir=template_dir, config_path=config_path, existing=existing, pdf=pdf,
                             fidelity=fidelity)


def _build_report(cfg: Any, out_dir: Any, *args: Any, design: Any, simulation: Any, counterpart_simulation: Any,
                  campaign: Any, template_dir: Any, config_path: Any, existing: Any, pdf: bool | None,
                  fidelity: Any = None) -> ReportArtifacts:
    """:func:`build_report` under pinned BLAS threads."""
    if args:
        if len(args) != 1 or design is not None:
            raise TypeError("build_report: expected (cfg, out_dir) or (cfg, design, out_dir)")
        design, out_dir = out_dir, args[0]
    if not isinstance(out_dir, (str, os.PathLike)):
        raise ValueError(f"out_dir: expected a path, got {type(out_dir).__name__}")
    tdir = resolve_template_dir(cfg, config_path, template_dir)
    tfield = "template_dir" if template_dir is not None else "report.template_dir"
    rspec = cfg.report
    if rspec is None:
        rspec = ReportSpec()
    if pdf is not None:
        if not isinstance(pdf, bool):
            raise ValueError(f"pdf: expected True or False, got {pdf!r}")
        rspec = rspec.model_copy(update={"pdf": pdf})

    if design is None:
        design = study.design_study(cfg)
    # the sections' long numerics (robustness, margin-vs-ρ data, design variants) in forked
    # processes, while the missions and the other sections are computed here
    with _background(cfg, design) as background:
        return _publish(cfg, out_dir, design=design, simulation=simulation,
                        counterpart_simulation=counterpart_simulation, campaign=campaign, tdir=tdir, tfield=tfield,
                        rspec=rspec, config_path=config_path, existing=existing, fidelity=fidelity,
                        background=background)


def _publish(cfg: Any, out_dir: Any, *, design: Any, simulation: Any, counterpart_simulation: Any, campaign: Any,
             tdir: Any, tfield: str, rspec: Any, config_path: Any, existing: Any, fidelity: Any,
             background: Mapping[str, Callable[[], list[Any]]]) -> ReportArtifacts:
    """:func:`_build_report` after the design: the missions, the context, the figures, PDF and HTML."""
    if _has_mission(cfg, design):
        if simulation is None and counterpart_simulation is None:
            both = _simulate(cfg, design)
            simulation, counterpart_simulation = both.study, both.counterpart
        elif simulation is None:
            raise ValueError("counterpart_simulation: given without simulation (the study plant's Table1Result)")
        elif counterpart_simulation is None:
            counterpart_simulation = _simulate_counterpart(cfg, design)
    camp = load_campaign(campaign, cfg, Path(existing) if existing is not None else Path(out_dir))
    fid = load_fidelity(fidelity, Path(existing) if existing is not None else Path(out_dir))
    if rspec.pdf and background:
        preload_pdf()  # while the background numerics are still being computed beside this process

    context, results, specs = _context(cfg, design, simulation, camp, rspec=rspec, template_dir=tdir,
                                       out=existing if existing is not None else out_dir,
                                       config_path=config_path, counterpart=counterpart_simulation, fidelity=fid,
                                       background=background)
    final = Path(out_dir)
    # the figures are drawn in worker processes (FigureStep; one core fewer than the machine has,
    # at least one) while this process lays the PDF out (write_pdf's ``pending``: the layout needs
    # only each PNG's size); the HTML waits for the SVGs
    with FigureStep(specs, png=rspec.pdf, beside=rspec.pdf) as step, atomic_output_dir(final) as stage:
        if rspec.pdf:
            # The PDF is printed from the same template, with the figures as PNG images (see _linked).
            linked = render_html(_linked(context, specs), template_dir=tdir, template_field=tfield)
            if step.in_workers:
                write_pdf(linked, stage / "report.pdf", base_url=stage, pending=step.pending())
            else:
                write_pdf(linked, stage / "report.pdf", base_url=stage, images=step.png_images())
        context["figures"] = step.result()
        fig_paths = []
        (stage / "figures").mkdir()
        for fig_id, f in context["figures"].items():
            p = atomic_write_text(stage / "figures" / f"{fig_id}.svg", f["_svg_file"])
            fig_paths.append(Path("figures") / p.name)
            if rspec.figures == "files":
                f["svg"] = None
        html = render_html(context, template_dir=tdir, template_field=tfield)
        atomic_write_text(stage / "report.html", html)
        atomic_write_text(stage / "results.json", dumps_json(results, digits=RESULTS_DIGITS, clean=RESULTS_CLEAN))
        atomic_write_text(stage / ENVIRONMENT_FILE, dumps_json(environment(config_path)))
    return ReportArtifacts(
        out_dir=final,
        html=final / "report.html",
        pdf=final / "report.pdf" if rspec.pdf else None,
        results=final / "results.json",
        environment=final / ENVIRONMENT_FILE,
        figures=tuple(final / p for p in fig_paths),
        results_data=results,
    )


def _linked(context: Mapping[str, Any], specs: Sequence[C.ReportFigure]) -> dict[str, Any]:
    """The context for the PDF: every figure of ``specs`` referenced as its PNG rendering
    (:func:`lqgltr.report.pdf.figure_url`, served by :func:`lqgltr.report.pdf.pdf_bytes`) instead
    of inlined; needs no drawn figure.

    WeasyPrint draws an SVG with its own pure-Python renderer, coordinate by coordinate (about 1 s
    per figure of this report on a quiet 2-core machine, most of the PDF's time); a PNG is placed
    as an image. The HTML keeps the SVGs.

    ``pdf_print`` is set for the templates that print a shorter form of a table in the PDF (the
    fidelity section's attribution table: one row per claim; the HTML keeps every row).
    """
    ctx = dict(context)
    ctx["pdf_print"] = True
    ctx["figures"] = {f.id: {"id": f.id, "number": f.number, "title": f.title, "caption": f.caption, "svg": None,
                             "file": figure_url(f.id)} for f in specs}
    return ctx


#: At most this many forked processes for the background parts; a study with more parts (many
#: plants) shares them out, round robin, each process computing its parts one after the other.
BACKGROUND_PROCESSES_MAX = 8


def _parts_child(parts: Sequence[Callable[[], Any]], conn: Any, parent: int) -> None:
    """In a forked process of :func:`_background`: compute each part and send ``("ok", value)``,
    or ``("error", message)`` when it fails or its value cannot be pickled, one message per part in
    order; exit (or die with the parent)."""
    die_with_parent(parent)
    try:
        with pinned_blas():
            for part in parts:
                try:
                    conn.send(("ok", part()))  # pickled whole before a byte is sent
                except Exception as exc:  # noqa: BLE001 (a failed or unpicklable part: the parent computes it)
                    conn.send(("error", f"{type(exc).__name__}: {exc}"))
    finally:
        conn.close()


class _Forked:
    """Background parts computing in one forked process; :meth:`result` waits for them once (and
    computes here a part whose computation or process failed); :meth:`close` ends a process whose
    results were not asked for."""

    def __init__(self, mp: Any, parts: Sequence[Callable[[], Any]]) -> None:
        self.parts = list(parts)
        self.recv, send = mp.Pipe(duplex=False)
        self.child = mp.Process(target=_parts_child, args=(self.parts, send, os.getpid()),
                                daemon=True)  # fork: nothing pickled
        self.child.start()
        send.close()
        self.values: list[Any] | None = None

    def result(self, j: int) -> Any:
        """The value of part ``j``."""
        if self.values is None:
            got: list[tuple[str, Any]] = []
            try:
                while len(got) < len(self.parts):
                    got.append(self.recv.recv())  # one message per part, in order
            except EOFError:
                pass  # the process ended early: the parts it did not send are computed here
            finally:
                self.recv.close()
                self.child.join()
            got += [("error", "no result")] * (len(self.parts) - len(got))
            self.values = [v if status == "ok" else part() for (status, v), part in zip(got, self.parts)]
        return self.values[j]

    def close(self) -> None:
        if self.values is None and self.child.pid is not None and not self.recv.closed:
            self.child.terminate()  # its results were not asked for (a failed build)
            self.recv.close()
            self.child.join()


@contextlib.contextmanager
def _background(cfg: Any, design: Any) -> Iterator[dict[str, Callable[[], list[Any]]]]:
    """Start the sections' background numerics (:func:`lqgltr.report.sections.background_parts`:
    the robustness analysis of every plant with a box, the margin-vs-ρ data of every plant, the
    design variants) in forked processes, one per part (at most :data:`BACKGROUND_PROCESSES_MAX`),
    so that they run while this process simulates the missions and builds the other sections;
    yields key -> a function that waits for that key's results (:attr:`SectionInputs._background`).
    Nothing is started (the sections compute their numerics here) when only one figure worker is
    allowed (:data:`lqgltr.report.figure_step.FIGURE_WORKERS_ENV` = 1) or without fork; a part
    whose computation or process fails is computed here. Processes still running on exit are
    ended."""
    parts = background_parts(None, cfg, design)
    if not parts or figure_workers(2) < 2 or "fork" not in multiprocessing.get_all_start_methods():
        yield {}
        return
    mp = multiprocessing.get_context("fork")
    flat = [(key, part) for key, ps in parts.items() for part in ps]
    n = min(len(flat), BACKGROUND_PROCESSES_MAX)
    where: dict[str, list[tuple[int, int]]] = {key: [] for key in parts}  # key -> (process, index in it)
    for i, (key, _) in enumerate(flat):
        where[key].append((i % n, i // n))
    forked: list[_Forked] = []
    try:
        for g in range(n):
            forked.append(_Forked(mp, [part for _, part in flat[g::n]]))
        yield {key: functools.partial(lambda at: [forked[g].result(j) for g, j in at], at) for key, at in where.items()}
    finally:
        for f in forked:
            f.close()


def _has_mission(cfg: Any, design: Any) -> bool:
    """A study has a mission when it has a ``mission:`` section (plant names mean nothing here)."""
    return getattr(cfg, "mission", None) is not None


def make_context(
    cfg: Any,
    design: Any,
    simulation: Any,
    campaign: Mapping[str, Any] | None,
    *,
    rspec: Any,
    template_dir: Path | None = None,
    config_path: str | os.PathLike[str] | None = None,
    counterpart: Any = None,
    fidelity: Mapping[str, Any] | None = None,
) -> tuple[dict[str, Any], dict[str, Any]]:
    """The template context (figures drawn by :func:`draw_figures`, as SVG) and the ``results.json`` content.

    ``counterpart``: Table 1 on the other plant (see :func:`build_report`), or None.
    ``fidelity``: content of ``fidelity.json`` (``lqgltr calibrate``), or None.
    """
    ctx, results, specs = _context(cfg, design, simulation, campaign, rspec=rspec, template_dir=template_dir,
                                   config_path=config_path, counterpart=counterpart, fidelity=fidelity)
    ctx["figures"] = draw_figures(specs, png=rspec.pdf)
    return ctx, results


def _context(
    cfg: Any,
    design: Any,
    simulation: Any,
    campaign: Mapping[str, Any] | None,
    *,
    rspec: Any,
    template_dir: Path | None,
    config_path: str | os.PathLike[str] | None,
    counterpart: Any,
    fidelity: Mapping[str, Any] | None,
    background: Mapping[str, Callable[[], list[Any]]] | None = None,
    out: Any = None,
) -> tuple[dict[str, Any], dict[str, Any], list[C.ReportFigure]]:
    """:func:`make_context` without the figure step: the context (no ``figures`` yet), the
    ``results.json`` content and the figure specs, in document order (``background``: the
    sections' numerics started beside this process, see :func:`_background`; ``out``: the report
    directory as given, for the provenance's command)."""
    out = out if out is not None else f"reports/{cfg.name}"
    prov = provenance(cfg, seed=cfg.seed, command=report_command(cfg, config_path, out, template_dir=template_dir),
                      config_path=config_path,
                      campaign_command=None if campaign is None else
                      report_command(cfg, config_path, out, subcommand="sweep"),
                      fidelity_command=None if fidelity is None else
                      report_command(cfg, config_path, out, subcommand="calibrate"))
    inputs = SectionInputs(cfg=cfg, design=design, record={}, rspec=rspec, provenance=prov, simulation=simulation,
                           counterpart=counterpart, campaign=campaign, fidelity=fidelity,
                           _background=dict(background or {}))
    built = build_sections(inputs)
    ctx = C.assemble(cfg=cfg, built=built, provenance=prov, css=stylesheet(template_dir),
                     mission=simulation is not None)
    specs = list(ctx.pop("figure_list"))
    results: dict[str, Any] = {"study": cfg.name, **ctx.pop("results")}
    return ctx, results, specs
