"""The PDF's shorter attribution table (issue 23): one row per claim in the PDF, every row in the HTML.

The report prints its HTML to PDF from the same templates with ``pdf_print`` set
(:func:`lqgltr.report.build._linked`); the fidelity section then prints the attribution table one
row per claim not reproduced, with the causes that explain it, while ``report.html`` (and
``results.json``) keep every tested cause.
"""

from __future__ import annotations

import re

from lqgltr.report.build import _linked
from lqgltr.report.render import _environment


def _rows(claim: str, paper: str, ours: str, causes: list[tuple[str, str, str]]) -> list[dict]:
    return [{"cells": [claim, paper, ours, label, pi, "0.1 m", "reproduces" if ex == "yes" else "differs", ex]}
            for label, pi, ex in causes]


ATTRIBUTION = {
    "id": "tab-attribution", "number": "V3", "cls": "textual", "title": "Attribution: every tested cause",
    "header": [[{"text": h} for h in ("claim", "paper", "ours", "tested cause", "PI", "effect", "verdict",
                                      "explains")]],
    "rows": _rows("σ_tr vehicle 1", "0.56 m", "0.249 m", [("lanes end (measurement)", "[0.38, 0.46] m", "yes"),
                                                           ("noise <off> (sensors)", "0.25 m", "no"),
                                                           ("plant B (plant)", "[0.4, 0.5] m", "yes")])
    + _rows("σ_tr vehicle 0", "0.23 m", "0.0009 m", [("noise <off> (sensors)", "0.001 m", "no")]),
    "note": "Each cause alone.",
}
OTHER = {"id": "tab-interactions", "number": "V3b", "cls": "textual", "title": "Joint test",
         "header": [[{"text": "claim"}]], "rows": [{"cells": ["none"]}], "note": ""}


def _render(**extra) -> str:
    env = _environment(None)
    macros = env.get_template("macros.html.j2").make_module()
    return env.get_template("fidelity_detail.html.j2").render(
        section={"stale": False, "tables": [ATTRIBUTION, OTHER]}, m=macros, **extra)


def _table(html: str, tid: str) -> str:
    return re.search(rf'<table[^>]*id="{tid}">.*?</table>', html, re.DOTALL).group(0)


def test_html_keeps_every_tested_cause():
    for html in (_render(), _render(pdf_print=False)):
        table = _table(html, "tab-attribution")
        assert table.count("<tr") == 1 + 4 and "noise &lt;off&gt; (sensors)" in table
        assert "Each cause alone." in html and "Printed one row per claim" not in html


def test_pdf_prints_one_row_per_claim_with_the_causes_that_explain_it():
    html = _render(pdf_print=True)
    table = _table(html, "tab-attribution")
    body = re.findall(r"<tr><td.*?</tr>", table, re.DOTALL)
    cells = [re.findall(r"<td[^>]*>(.*?)</td>", r) for r in body]
    assert cells == [
        ["σ_tr vehicle 1", "0.56 m", "0.249 m", "3",
         "lanes end (measurement): [0.38, 0.46] m; plant B (plant): [0.4, 0.5] m"],
        ["σ_tr vehicle 0", "0.23 m", "0.0009 m", "1", "none"],
    ]
    assert "Table V3." in table and "the 4 rows of every tested cause" in html and "Each cause alone." in html
    assert _table(html, "tab-interactions") == _table(_render(), "tab-interactions")  # other tables whole


def test_only_the_pdf_context_asks_for_the_print_form():
    assert _linked({"figures": {}}, [])["pdf_print"] is True


def test_a_table_with_a_pdf_form_prints_it_in_the_pdf_only():
    short = {**OTHER, "title": "Joint test, the largest of each claim", "rows": [{"cells": ["one row"]}]}
    section = {"stale": False, "tables": [ATTRIBUTION, {**OTHER, "pdf": short}]}
    env = _environment(None)
    macros = env.get_template("macros.html.j2").make_module()
    template = env.get_template("fidelity_detail.html.j2")
    assert _table(template.render(section=section, m=macros), "tab-interactions") == _table(_render(), "tab-interactions")
    printed = _table(template.render(section=section, m=macros, pdf_print=True), "tab-interactions")
    assert "one row" in printed and "the largest of each claim" in printed


def test_joint_test_printed_one_row_per_claim_with_its_largest_interaction():
    """On the committed fidelity study: the PDF's joint test has one row per claim with an
    interaction that is not zero, their count, and the largest; the whole table keeps every one."""
    from pathlib import Path

    from lqgltr.config import load_study
    from lqgltr.report.fidelity_view import fidelity_section
    from lqgltr.report.inputs import load_fidelity
    from lqgltr.study import design_study

    root = Path(__file__).resolve().parents[1]
    data = load_fidelity(None, root / "reports" / "remus_platoon")
    if data is None:
        import pytest

        pytest.skip("no committed fidelity study")
    design = design_study(load_study(root / "studies" / "remus_platoon.yaml"), margins=False)
    table = next(t for t in fidelity_section(data, design)["tables"] if t["id"] == "tab-interactions")
    whole, short = table["rows"], table["pdf"]["rows"]
    claims = list(dict.fromkeys(r["cells"][0] for r in whole))
    assert [r["cells"][0] for r in short] == claims
    assert sum(int(r["cells"][1]) for r in short) == len(whole)
    for r in short:
        mine = [w for w in whole if w["cells"][0] == r["cells"][0]]
        assert [r["cells"][2], r["cells"][3]] in [w["cells"][1:] for w in mine]
    assert f"the {len(whole)} interactions" in table["pdf"]["note"]
