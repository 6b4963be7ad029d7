"""The report's section registry (lqgltr.report.sections): order, numbering, plug-in sections."""

from __future__ import annotations

from pathlib import Path

import pytest

from lqgltr.errors import InputError
from lqgltr.report import sections as S

ROOT = Path(__file__).resolve().parent.parent


def test_built_in_sections_in_order():
    ids = [s.id for s in S.registered_sections()]
    assert ids[:3] == ["verdict", "summary", "paper-figures"]
    for a, b in (("summary", "design"), ("design", "margins"), ("margins", "mission"), ("claims", "assumptions"),
                 ("assumptions", "provenance")):
        assert ids.index(a) < ids.index(b)
    assert all(isinstance(s, S.Section) for s in S.registered_sections())


def test_register_refuses_bad_sections():
    with pytest.raises(InputError, match="section"):
        S.register_section(object())
    dup = S.FunctionSection("summary", "Again", 11, "x.html.j2", lambda inputs: S.SectionContent())
    with pytest.raises(InputError, match="already registered"):
        S.register_section(dup)
    with pytest.raises(InputError, match="order"):
        S.register_section(S.FunctionSection("odd", "Odd", 1.5, "x.html.j2", lambda inputs: S.SectionContent()))


def test_background_numerics_registry_and_in_process_fallback(monkeypatch):
    """The built-in sections declare their long numerics; a key is registered once; without a
    started process :meth:`SectionInputs.background` computes the parts here, once per build."""
    S.registered_sections()
    assert {"robustness", "margin_sweeps", "design_variants"} <= set(S._BACKGROUND)
    with pytest.raises(InputError, match="key"):
        S.register_background("", lambda cfg, design: [])
    with pytest.raises(InputError, match="parts"):
        S.register_background("extra-numerics", 3)
    with pytest.raises(InputError, match="already registered"):
        S.register_background("robustness", lambda cfg, design: [])
    with pytest.raises(InputError, match="no background numerics"):
        S.background_parts("nothing-here", None, None)
    calls = []
    monkeypatch.setitem(S._BACKGROUND, "extra-numerics",
                        lambda cfg, design: [lambda: calls.append(1) or (cfg, 1), lambda: (design, 2)])
    inputs = S.SectionInputs(cfg="c", design="d", record={}, rspec=None, provenance={})
    assert inputs.background("extra-numerics") == [("c", 1), ("d", 2)]
    assert inputs.background("extra-numerics") == [("c", 1), ("d", 2)] and calls == [1]
    ready = S.SectionInputs(cfg="c", design="d", record={}, rspec=None, provenance={},
                            _background={"extra-numerics": lambda: ["from a process"]})
    assert ready.background("extra-numerics") == ["from a process"] and calls == [1]


def test_build_must_return_section_content():
    s = S.FunctionSection("bad", "Bad", 1, "x.html.j2", lambda inputs: {"not": "content"})
    with pytest.raises(TypeError, match="SectionContent"):
        s.build(None)


def test_plugin_section_is_numbered_rendered_and_recorded(tmp_path, monkeypatch):
    """A section registered from outside the report core appears in the TOC with its number, its
    table takes the next table number, and its results reach results.json."""
    from lqgltr.config import load_study
    from lqgltr.report import build_report

    tdir = tmp_path / "tpl"
    tdir.mkdir()
    (tdir / "section_extra.html.j2").write_text(
        '{%- import "macros.html.j2" as m -%}\n<section id="extra"><h2>{{ number }}. Extra</h2>'
        '<p class="extra">{{ section.text }}</p>{{ m.table(section.table) }}</section>', encoding="utf-8")
    seen = {}

    def build(inputs):
        seen["first_table"] = inputs.first_table
        table = {"id": "tab-extra", "number": str(inputs.first_table), "title": "Extra", "header": [[{"text": "a"}]],
                 "rows": [{"cells": ["1"]}]}
        return S.SectionContent(context={"text": "hello from a plug-in", "table": table}, tables=1,
                                results={"extra": {"value": 1.0}}, summary=("Extra line.",))

    extra = S.FunctionSection("extra", "Extra analysis", 35, "section_extra.html.j2", build, templates=tdir)
    monkeypatch.setitem(S._REGISTRY, "extra", extra)
    cfg = load_study(ROOT / "studies" / "inverted_pendulum.yaml")
    art = build_report(cfg, tmp_path / "out", pdf=False)
    html = art.html.read_text(encoding="utf-8")
    assert '<li><a href="#extra">Extra analysis</a></li>' in html
    assert "<h2>4. Extra</h2>" in html  # after summary 1, design 2, margins 3
    assert "hello from a plug-in" in html and "<li>Extra line.</li>" in html
    assert f"Table {seen['first_table']}." in html
    assert f"Table {seen['first_table'] + 1}." in html  # the assumptions table follows
    assert art.results_data["extra"] == {"value": 1.0}


CORE = ("build", "render", "pdf", "figures", "provenance", "context", "sections", "core_sections", "design_view",
        "design_text", "margins_compact", "margins_view", "figure_step", "figures_design", "cells", "inputs")
PAPER = ("lqgltr.remus", "lqgltr.report.mission_view", "lqgltr.report.mission_tables", "lqgltr.report.mission_claims",
         "lqgltr.report.figures_mission", "lqgltr.report.fidelity_view", "lqgltr.report.mission_sweeps")


def _project_imports(module: str) -> set[str]:
    import ast

    path = ROOT / (module.replace(".", "/") + ".py")
    if not path.is_file():
        path = ROOT / module.replace(".", "/") / "__init__.py"
    if not path.is_file():
        return set()
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("lqgltr"):
            out |= {f"{node.module}.{a.name}" for a in node.names} | {node.module}
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("lqgltr")}
    return out


def test_report_core_imports_no_paper_value():
    """The report core reaches the paper's sections only through SECTION_MODULES (issue 20)."""
    seen, todo = set(), [f"lqgltr.report.{m}" for m in CORE]
    while todo:
        m = todo.pop()
        if m in seen:
            continue
        seen.add(m)
        bad = [i for i in _project_imports(m) if any(i == p or i.startswith(p + ".") for p in PAPER)]
        assert bad == [], f"{m} imports {bad}"
        todo.extend(i for i in _project_imports(m) if i.startswith("lqgltr.report."))
    assert "lqgltr.remus.report_sections" in S.SECTION_MODULES
