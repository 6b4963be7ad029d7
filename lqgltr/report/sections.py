"""Report sections as plug-ins: the :class:`Section` protocol, :class:`SectionContent` and the registry.

A report is the ordered list of the registered sections that apply to a study. Each section is
built from the same :class:`SectionInputs` (the study, its design and record, the mission results
when there are any) into a :class:`SectionContent`: the context its template renders, the figures
it draws (:class:`ReportFigure` specs, drawn later by the figure step), the tables it numbers and
what it adds to ``results.json``. The report core (``build``, ``render``, ``pdf``, ``figures``,
``provenance``, ``context``) only iterates over them; it knows no section by name.

Adding a section (see ``docs/report.md``, "Adding a section")::

    from lqgltr.report.sections import FunctionSection, SectionContent, register_section

    def _build(inputs):
        table = {"id": "tab-robust", "number": str(inputs.first_table), ...}
        return SectionContent(context={"table": table}, tables=1, results={"robust": {...}})

    register_section(FunctionSection(
        id="robust", title="Robustness to parameter uncertainty", order=80,
        template="section_robust.html.j2", build_fn=_build,
        applies_fn=lambda inputs: getattr(inputs.cfg, "uncertainty", None) is not None,
        templates=Path(__file__).parent / "templates"))

and list the registering module in :data:`SECTION_MODULES` (imported on the first lookup, like a
package entry point). A section whose numerics are long and depend only on the study and its
design registers them with :func:`register_background` (a list of independent parts) and reads
them with :meth:`SectionInputs.background`: the report build starts every part in a process of
its own right after the design, beside the missions and the other sections
(``lqgltr.report.build``), and a build without those processes computes them in place. The template is rendered with ``section`` bound to
:attr:`SectionContent.context`, ``number`` to the section's number (``""`` when unnumbered) and
the report's globals (``figures``, ``secno``, ``sides``, ``provenance``); it imports the macros
itself (``{%- import "macros.html.j2" as m -%}``).

Orders of the built-in sections: verdict 5 (unnumbered), summary 10, design 20, margins 30,
mission 40, simulation 50, Table 1 60, claims 70, fidelity detail 75 (unnumbered), assumptions
900, definitions 950, provenance 1000. A new section takes an order in 76–899: after the paper's sections, whose
figures carry the paper's numbers (Figs. 4–10), so that its figure numbers follow them.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

from lqgltr.errors import InputError
from lqgltr.report.context import ReportFigure

__all__ = [
    "SECTION_MODULES",
    "BackgroundParts",
    "BuiltSection",
    "FunctionSection",
    "ReportFigure",
    "Section",
    "SectionContent",
    "SectionInputs",
    "background_parts",
    "build_sections",
    "register_background",
    "register_section",
    "registered_sections",
    "section_template_dirs",
]

#: Modules that register sections when imported; loaded once, on the first lookup. The report's
#: own sections first, then the paper's (mission, Table 1, claims, fidelity).
SECTION_MODULES: tuple[str, ...] = (
    "lqgltr.report.core_sections",
    "lqgltr.remus.report_sections",
    "lqgltr.report.robust_section",
)


@dataclass(frozen=True, eq=False)
class SectionInputs:
    """What every section is built from (one per report build, frozen).

    Attributes
    ----------
    cfg : lqgltr.config.StudyConfig
        The validated study.
    design : lqgltr.study.StudyDesign
        Its design (every plant's gains, sweep, margins).
    record : mapping
        The design record (:func:`lqgltr.record.design_record`), the ``design`` part of
        ``results.json``: the facts a section states about the design.
    rspec : lqgltr.report.ReportSpec
        The ``report:`` options in force.
    provenance : mapping
        :func:`lqgltr.report.provenance.provenance` of the run.
    simulation, counterpart : Table1Result or None
        The six Table 1 missions on the study's plant and on the other plant (None without a
        ``mission:`` section).
    campaign, fidelity : mapping or None
        ``summary.json`` of ``lqgltr sweep`` and ``fidelity.json`` of ``lqgltr calibrate``.
    first_table : int
        Number of the section's first table (the core advances it by :attr:`SectionContent.tables`).
    first_figure : int
        Number of the section's first figure (advanced by :attr:`SectionContent.figure_numbers`).
    """

    cfg: Any
    design: Any
    record: Mapping[str, Any]
    rspec: Any
    provenance: Mapping[str, Any]
    simulation: Any = None
    counterpart: Any = None
    campaign: Mapping[str, Any] | None = None
    fidelity: Mapping[str, Any] | None = None
    first_table: int = 1
    first_figure: int = 1
    _shared: dict[str, Any] = field(default_factory=dict, repr=False)
    _built: dict[str, SectionContent] = field(default_factory=dict, repr=False)
    _background: Mapping[str, Callable[[], list[Any]]] = field(default_factory=dict, repr=False)

    def shared(self, key: str, factory: Callable[[], Any]) -> Any:
        """``factory()`` computed once per report build and shared by the sections that ask for
        ``key`` (several sections rendering parts of one computation)."""
        if key not in self._shared:
            self._shared[key] = factory()
        return self._shared[key]

    def background(self, key: str) -> list[Any]:
        """The results of the parts registered under ``key`` (:func:`register_background`), in
        order: waited for when the build started them beside this process (``_background``: key
        -> a function that waits), else computed here; once per report build.

        Raises
        ------
        InputError
            ``key`` when no section registered it.
        """
        def make() -> list[Any]:
            wait = self._background.get(key)
            if wait is not None:
                return wait()
            return [part() for part in background_parts(key, self.cfg, self.design)]
        return self.shared(key, make)

    def built(self, section_id: str) -> SectionContent | None:
        """The content of an earlier section of this report (lower order), or None."""
        return self._built.get(section_id)


@dataclass(frozen=True)
class SectionContent:
    """What one section contributes to the report.

    Attributes
    ----------
    context : mapping
        The section template's ``section`` variable.
    figures : tuple of ReportFigure
        Figure specs, in document order (drawn by the figure step; ids unique in the report).
    results : mapping
        Top-level keys this section adds to ``results.json`` (unique across sections).
    tables : int
        How many numbered tables it uses, from :attr:`SectionInputs.first_table` on.
    figure_numbers : int
        How many whole figure numbers it uses, from :attr:`SectionInputs.first_figure` on.
    summary : tuple of str
        Lines it adds to the report's summary.
    """

    context: Mapping[str, Any] = field(default_factory=dict)
    figures: tuple[ReportFigure, ...] = ()
    results: Mapping[str, Any] = field(default_factory=dict)
    tables: int = 0
    figure_numbers: int = 0
    summary: tuple[str, ...] = ()


@runtime_checkable
class Section(Protocol):
    """A report section.

    ``id`` is its HTML anchor and registry key; ``title`` its heading and table-of-contents entry;
    ``order`` its place (ascending); ``numbered`` whether it gets a section number and a TOC entry;
    ``template`` the Jinja template that renders it; ``templates`` a directory searched for that
    template (None: the report's built-in templates). ``applies(inputs)`` says whether the study
    has this section; ``build(inputs)`` returns its :class:`SectionContent` (pure: no files).
    """

    id: str
    title: str
    order: int
    numbered: bool
    template: str
    templates: Path | None

    def applies(self, inputs: SectionInputs) -> bool: ...

    def build(self, inputs: SectionInputs) -> SectionContent: ...


@dataclass(frozen=True)
class FunctionSection:
    """A :class:`Section` made of two functions (the usual way to write one)."""

    id: str
    title: str
    order: int
    template: str
    build_fn: Callable[[SectionInputs], SectionContent]
    applies_fn: Callable[[SectionInputs], bool] = lambda inputs: True
    numbered: bool = True
    templates: Path | None = None

    def applies(self, inputs: SectionInputs) -> bool:
        """``applies_fn(inputs)``."""
        return bool(self.applies_fn(inputs))

    def build(self, inputs: SectionInputs) -> SectionContent:
        """``build_fn(inputs)``, checked to be a :class:`SectionContent`."""
        content = self.build_fn(inputs)
        if not isinstance(content, SectionContent):
            raise TypeError(f"section {self.id!r}: build returned {type(content).__name__}, not SectionContent")
        return content


#: A section's long numerics: ``parts(cfg, design)`` returns independent functions of no
#: argument (closures over the study and its design; an empty list when the section does not
#: apply), each returning a picklable result.
BackgroundParts = Callable[[Any, Any], list[Callable[[], Any]]]

_REGISTRY: dict[str, Section] = {}
_BACKGROUND: dict[str, BackgroundParts] = {}
_LOADED: list[bool] = [False]


def register_background(key: str, parts: BackgroundParts, *, replace: bool = False) -> BackgroundParts:
    """Declare numerics that a section reads with :meth:`SectionInputs.background` and that
    depend only on the study and its design, so that the report build may start them beside
    everything else (each part in a process of its own, nothing pickled but the results).

    Parameters
    ----------
    key : str
        The name the section reads the results under (unique).
    parts : callable
        ``parts(cfg, design)``: see :data:`BackgroundParts`.
    replace : bool
        Allow replacing the function registered under ``key``.

    Returns
    -------
    callable
        ``parts``.

    Raises
    ------
    InputError
        ``key`` when it is not a non-empty string or is taken by another function; ``parts``
        when it is not callable.
    """
    if not isinstance(key, str) or not key:
        raise InputError("key", f"expected a non-empty string, got {key!r}")
    if not callable(parts):
        raise InputError("parts", f"expected a callable, got {type(parts).__name__}")
    if not replace and _BACKGROUND.get(key, parts) is not parts:
        raise InputError("key", f"background numerics {key!r} are already registered")
    _BACKGROUND[key] = parts
    return parts


def background_parts(key: str | None, cfg: Any, design: Any) -> Any:
    """The parts registered under ``key`` for ``cfg`` and ``design`` (a list), or, with ``key``
    None, every key's (a dict key -> list, keys without parts left out), after importing
    :data:`SECTION_MODULES`.

    Raises
    ------
    InputError
        ``key`` when nothing is registered under it.
    """
    _load()
    if key is None:
        every = {k: list(fn(cfg, design)) for k, fn in _BACKGROUND.items()}
        return {k: v for k, v in every.items() if v}
    if key not in _BACKGROUND:
        raise InputError("key", f"no background numerics {key!r} registered (have: {', '.join(sorted(_BACKGROUND))})")
    return list(_BACKGROUND[key](cfg, design))


def register_section(section: Section, *, replace: bool = False) -> Section:
    """Add a section to the report.

    Parameters
    ----------
    section : Section
        Any object with the :class:`Section` attributes and methods (e.g. :class:`FunctionSection`).
    replace : bool
        Allow replacing a section registered under the same id.

    Returns
    -------
    Section
        ``section`` (so it can be used as a module-level assignment).

    Raises
    ------
    InputError
        ``section`` when it lacks an attribute of the protocol, or its id is taken (and not ``replace``).
    """
    missing = [a for a in ("id", "title", "order", "numbered", "template", "templates", "applies", "build")
               if not hasattr(section, a)]
    if missing:
        raise InputError("section", f"not a report Section: missing {', '.join(missing)}")
    if not isinstance(section.id, str) or not section.id:
        raise InputError("section", f"id must be a non-empty string, got {section.id!r}")
    if not isinstance(section.order, int) or isinstance(section.order, bool):
        raise InputError("section", f"order of {section.id!r} must be an int, got {section.order!r}")
    if section.id in _REGISTRY and not replace and _REGISTRY[section.id] is not section:
        raise InputError("section", f"a section {section.id!r} is already registered")
    _REGISTRY[section.id] = section
    return section


def _load() -> None:
    if not _LOADED[0]:
        _LOADED[0] = True
        for name in SECTION_MODULES:
            importlib.import_module(name)


def registered_sections() -> tuple[Section, ...]:
    """Every registered section, by ascending ``order`` (then id), after importing
    :data:`SECTION_MODULES`."""
    _load()
    return tuple(sorted(_REGISTRY.values(), key=lambda s: (s.order, s.id)))


def section_template_dirs() -> tuple[Path, ...]:
    """The template directories of the registered sections (searched after the built-in ones)."""
    seen: list[Path] = []
    for s in registered_sections():
        if s.templates is not None and Path(s.templates) not in seen:
            seen.append(Path(s.templates))
    return tuple(seen)


@dataclass(frozen=True)
class BuiltSection:
    """A section of one report: the section, its number (``""`` when unnumbered) and its content."""

    section: Section
    number: str
    content: SectionContent


def build_sections(inputs: SectionInputs) -> list[BuiltSection]:
    """Build every registered section that applies, in order, numbering sections, tables and
    figures as it goes (each section sees the numbers left by the ones before it).

    Raises
    ------
    InputError
        ``section`` when two sections add the same ``results.json`` key or figure id.
    """
    out: list[BuiltSection] = []
    table, figure, secno = inputs.first_table, inputs.first_figure, 0
    keys: dict[str, str] = {}
    fig_ids: dict[str, str] = {}
    for s in registered_sections():
        here = replace(inputs, first_table=table, first_figure=figure, _shared=inputs._shared, _built=inputs._built,
                       _background=inputs._background)
        if not s.applies(here):
            continue
        content = s.build(here)
        for k in content.results:
            if k in keys:
                raise InputError("section", f"{s.id!r} and {keys[k]!r} both write results.json key {k!r}")
            keys[k] = s.id
        for f in content.figures:
            if f.id in fig_ids:
                raise InputError("section", f"{s.id!r} and {fig_ids[f.id]!r} both draw figure {f.id!r}")
            fig_ids[f.id] = s.id
        table += content.tables
        figure += content.figure_numbers
        number = ""
        if s.numbered:
            secno += 1
            number = str(secno)
        inputs._built[s.id] = content
        out.append(BuiltSection(s, number, content))
    return out
