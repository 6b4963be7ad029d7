"""Canonical bytes: files that do not change with last-bit float noise (issue 19 point 8, issue 25
point 12).

Another BLAS kernel or CPU changes the last bits of every computed number. Figures must then
keep their bytes (data rounded to what is drawn, SVG ids numbered in order instead of hashed
from full-precision floats), ``campaign/summary.json`` is rounded like ``design.json``, and
``environment.json`` lists its BLAS libraries in a stable order. The end-to-end check under
forced OpenBLAS kernels is ``tests/test_blas_kernels.py``.
"""

from __future__ import annotations

import io
import json
import re

import numpy as np
import pytest
from matplotlib.figure import Figure
from test_campaign_standin import standin_batch

from lqgltr._io import (
    CANONICAL_DIGITS,
    canonical_svg_ids,
    figure_bytes,
    round_figure_data,
    save_figure,
)
from lqgltr.campaign.config import CampaignSpec, CaseSpec
from lqgltr.campaign.runner import monte_carlo
from lqgltr.errors import InputError
from lqgltr.report import provenance
from lqgltr.report.figures import figure_to_png, figure_to_svg, new_figure


def _draw(noise: float, *, report: bool = True) -> Figure:
    """A log-log and a linear panel whose data carry a relative perturbation ``noise``."""
    w = np.logspace(-2, 3, 400)
    y = 1.0 / np.abs(1j * w + 1.0) * (1.0 + noise)
    fig = new_figure(3.0) if report else Figure(figsize=(4, 3))
    ax1, ax2 = fig.subplots(1, 2)
    ax1.loglog(w, y, label="a")
    ax1.fill_between(w, y * 0.5, y, alpha=0.3)
    ax1.legend()
    ax2.plot(w[:50], 20 * np.log10(y[:50]) + 1e3 * noise, "o-")
    ax2.bar([0.5, 1.5], [1.0 + noise, 2.0 - noise], width=0.4)
    return fig


def test_svg_and_png_do_not_depend_on_last_bit_noise():
    """Data differing by 1e-9 (relative) give the same SVG and PNG bytes; without the
    canonicalization matplotlib's own SVG of the same figures differs (clip-path ids and
    coordinates hashed/printed from full-precision floats)."""
    assert figure_to_svg(_draw(0.0), "f") == figure_to_svg(_draw(1e-9), "f")
    assert figure_to_png(_draw(0.0), dpi=60) == figure_to_png(_draw(1e-9), dpi=60)

    def raw(fig: Figure) -> str:
        buf = io.StringIO()
        fig.savefig(buf, format="svg", metadata={"Date": None})
        return buf.getvalue()

    a, b = raw(_draw(0.0, report=False)), raw(_draw(3e-13, report=False))
    assert a != b  # the defect: the same drawing, other bytes


def test_save_figure_files_do_not_depend_on_last_bit_noise(tmp_path):
    save_figure(_draw(0.0, report=False), tmp_path / "a")
    save_figure(_draw(1e-14, report=False), tmp_path / "b")
    for ext in ("svg", "png"):
        assert (tmp_path / f"a.{ext}").read_bytes() == (tmp_path / f"b.{ext}").read_bytes()


def _constrained(noise: float = 0.0) -> Figure:
    fig = _draw(noise, report=False)
    fig.set_layout_engine("constrained")
    return fig


def test_figure_bytes_solves_the_layout_once_and_keeps_the_svg_of_a_figure_saved_alone():
    """The SVG is drawn first, laid out as if alone (the bytes of an SVG-only save, whatever
    order the formats are asked in); the PNG keeps its positions, so the layout engine runs once
    per figure, and is the figure's again afterwards."""
    alone = figure_bytes(_constrained(), ("svg",))["svg"]
    calls = []
    fig = _constrained()
    engine = fig.get_layout_engine()
    real = engine.execute
    engine.execute = lambda f: calls.append(f) or real(f)
    both = figure_bytes(fig, ("png", "svg"))
    assert list(both) == ["png", "svg"] and both["svg"] == alone
    assert both["png"].startswith(b"\x89PNG") and len(calls) == 1
    assert fig.get_layout_engine() is engine
    # the PNG is that of the SVG's layout, reproducibly
    assert figure_bytes(_constrained(), ("png", "svg"))["png"] == both["png"]
    with pytest.raises(InputError, match="formats"):
        figure_bytes(_constrained(), ("png", "jpg"))


def test_svg_ids_are_numbered_in_order_and_prefixed():
    """Hash-derived ids (clip paths p<hash>, markers m<hash>) become numbers in order of first
    appearance; every reference follows; readable ids keep their names (with the prefix)."""
    svg = figure_to_svg(_draw(0.0), "fig7")
    ids = re.findall(r'\bid="([^"]+)"', svg)
    assert ids and all(i.startswith("fig7-") for i in ids)
    assert not [i for i in ids if re.search(r"[0-9a-f]{10}$", i)]
    assert ids.index("fig7-mn1") < ids.index("fig7-mn2")  # numbered in order of appearance
    assert any(i.startswith("fig7-pn") for i in ids) and any(i.startswith("fig7-DejaVuSans-") for i in ids)
    refs = set(re.findall(r'(?:url\(#|href="#)([^")]+)', svg))
    assert refs <= set(ids)
    raw = '<svg><clipPath id="p0123456789"/><use xlink:href="#p0123456789"/><g id="axes_1"/></svg>'
    assert canonical_svg_ids(raw) == '<svg><clipPath id="pn1"/><use xlink:href="#pn1"/><g id="axes_1"/></svg>'


def test_round_figure_data_rounds_to_a_power_of_ten_grid_of_the_axis():
    fig = Figure()
    ax = fig.subplots()
    ax.plot([0.0, 1.234567891, 2.0], [10.0, 123.456789, 1000.0])
    ax.set_yscale("log")
    round_figure_data(fig)
    x, y = ax.lines[0].get_xdata(), ax.lines[0].get_ydata()
    lo, hi = ax.get_xlim()
    step = 10.0 ** np.floor(np.log10(hi - lo)) * 1e-3
    np.testing.assert_allclose(x / step, np.round(x / step), atol=1e-6)
    assert abs(x[1] - 1.234567891) <= step / 2 and abs(np.log10(y[1] / 123.456789)) <= 1e-3


def test_round_figure_data_keeps_its_limits_on_an_equal_aspect_datalim_axes(caplog):
    """An equal-aspect axes that meets its aspect by moving the limits (``adjustable="datalim"``,
    the report's Fig. 5) keeps the rounded limits when drawn: matplotlib would otherwise drop them
    at draw time ("Ignoring fixed y limits to fulfill fixed data aspect") and draw limits that were
    never rounded."""
    import io
    import logging

    fig = Figure(figsize=(6.0, 3.0))
    ax = fig.subplots()
    ax.plot([0.0, 101.234567], [0.0, 37.654321])
    ax.set_aspect("equal", adjustable="datalim")
    round_figure_data(fig)
    limits = (ax.get_xlim(), ax.get_ylim())
    with caplog.at_level(logging.WARNING, logger="matplotlib"):
        fig.savefig(io.BytesIO(), format="svg")
    assert not [r for r in caplog.records if "Ignoring fixed" in r.getMessage()]
    assert (ax.get_xlim(), ax.get_ylim()) == limits
    assert ax.get_ylim()[1] - ax.get_ylim()[0] > 37.6  # the aspect asked for more than the data's span
    assert ax.get_aspect() == 1.0


def test_environment_lists_blas_libraries_in_a_stable_order(monkeypatch):
    """threadpoolctl's order of the loaded libraries changes between runs; environment() sorts."""
    libs = [{"internal_api": "openblas", "version": "0.3.31", "num_threads": 1, "threading_layer": "pthreads",
             "filepath": name} for name in ("b.so", "a.so")]
    monkeypatch.setattr(provenance, "blas_info", lambda: list(libs))
    first = json.dumps(provenance.environment())
    monkeypatch.setattr(provenance, "blas_info", lambda: list(reversed(libs)))
    assert json.dumps(provenance.environment()) == first


def _significant(x: float) -> int:
    """Significant digits of the shortest repr of ``x`` (what the JSON file holds)."""
    return len(repr(abs(x)).split("e")[0].replace(".", "").strip("0")) if x else 0


def test_campaign_summary_json_is_rounded_like_design_json(tmp_path):
    camp = CampaignSpec(runs=6, seed=3, chunk_size=3, workers=1,
                        cases=[CaseSpec(scenario="single", current=False)])
    monte_carlo({}, None, camp, out_dir=tmp_path, batch_fn=standin_batch)
    floats: list[float] = []

    def walk(o):
        if isinstance(o, dict):
            for v in o.values():
                walk(v)
        elif isinstance(o, list):
            for v in o:
                walk(v)
        elif isinstance(o, float):
            floats.append(o)

    walk(json.loads((tmp_path / "summary.json").read_text()))
    assert floats and max(_significant(x) for x in floats) <= CANONICAL_DIGITS
