"""The PDF's bytes do not depend on the machine's font-subsetting library or on the clock.

Found on a fresh machine (2026-12-21): WeasyPrint subsets fonts with HarfBuzz-Subset when the
system has ``libharfbuzz-subset.so.0`` (Debian's ``chromium`` pulls it in) and with fontTools
otherwise; the two embed different font programs, and fontTools stamps each subset with the time
of the run. ``lqgltr.report.pdf`` always uses fontTools with a fixed ``SOURCE_DATE_EPOCH``.
"""

from __future__ import annotations

import logging
import os
import time

import pytest

weasyprint = pytest.importorskip("weasyprint")
from weasyprint.pdf import fonts as wp_fonts

from lqgltr.report import pdf as P

HTML = """<!doctype html><html><head><style>
body { font-family: "DejaVu Serif", serif; } code { font-family: "DejaVu Sans Mono", monospace; }
p.s { font-family: "DejaVu Sans", sans-serif; font-weight: bold; }
</style></head><body><h1>Loop transfer recovery</h1><p>σ̄(K P) at ρ = 1129, α = 1.307</p>
<p class="s">Table 1 — σ<sub>tr</sub> [m]</p><code>lqgltr report studies/x.yaml</code></body></html>"""


def _bytes(tmp_path) -> bytes:
    return P.pdf_bytes(HTML, base_url=tmp_path)


def test_same_bytes_with_and_without_the_system_subsetter(tmp_path, monkeypatch):
    if getattr(wp_fonts, "harfbuzz_subset", None) is None:
        if os.environ.get("CI", "").lower() == "true":  # .ci/run installs chromium, which brings it
            pytest.fail("libharfbuzz-subset is missing in CI: the with/without comparison did not run")
        pytest.skip("libharfbuzz-subset is not on this machine (.ci/run installs chromium, which brings it)")
    with_lib = _bytes(tmp_path)
    monkeypatch.setattr(wp_fonts, "harfbuzz_subset", None)  # a machine without the library
    without_lib = _bytes(tmp_path)
    assert with_lib == without_lib


def test_same_bytes_at_another_time(tmp_path, monkeypatch):
    monkeypatch.setattr(time, "time", lambda: 1.0e9)
    a = _bytes(tmp_path)
    monkeypatch.setattr(time, "time", lambda: 2.0e9)
    b = _bytes(tmp_path)
    assert a == b


def test_fonts_are_subset_not_embedded_whole(tmp_path):
    # DejaVu Serif alone is ~380 kB; three subset fonts of a few glyphs are far smaller.
    assert len(_bytes(tmp_path)) < 100_000


def test_the_switch_exists_and_is_restored(tmp_path, monkeypatch):
    # If a WeasyPrint upgrade drops the module global, pdf_bytes falls back to whole fonts
    # (larger files); this test says so instead of letting the PDF grow silently.
    assert hasattr(wp_fonts, "harfbuzz_subset")
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1234")
    before = wp_fonts.harfbuzz_subset
    _bytes(tmp_path)
    assert wp_fonts.harfbuzz_subset is before
    assert os.environ["SOURCE_DATE_EPOCH"] == "1234"
    monkeypatch.delenv("SOURCE_DATE_EPOCH")
    _bytes(tmp_path)
    assert "SOURCE_DATE_EPOCH" not in os.environ


def test_without_the_switch_whole_fonts_are_still_reproducible(tmp_path, monkeypatch):
    monkeypatch.delattr(wp_fonts, "harfbuzz_subset")
    monkeypatch.setattr(time, "time", lambda: 1.0e9)
    a = _bytes(tmp_path)
    monkeypatch.setattr(time, "time", lambda: 2.0e9)
    assert _bytes(tmp_path) == a
    assert len(a) > 300_000  # whole fonts


def test_no_fonttools_notice_reaches_the_user(tmp_path, caplog):
    with caplog.at_level(logging.WARNING, logger="weasyprint"):
        _bytes(tmp_path)
    assert not [r for r in caplog.records if "fontTools" in r.getMessage()]


def test_html_must_be_text(tmp_path):
    with pytest.raises(TypeError, match="html"):
        P.pdf_bytes(b"<p>x</p>", base_url=tmp_path)


def _png(level: int | None, mode: str = "RGB", **kw) -> bytes:
    import io

    import numpy as np
    from PIL import Image

    rng = np.random.default_rng(7)
    px = (rng.random((40, 60, len(mode))) * 4).astype(np.uint8) * 60  # a few levels: compressible
    buf = io.BytesIO()
    opts = {} if level is None else {"compress_level": level}
    Image.fromarray(px, mode).save(buf, format="PNG", **opts, **kw)
    return buf.getvalue()


def test_png_idat_reads_rgb8_pngs_only():
    import zlib

    data = _png(1)
    idat = P.png_idat(data)
    assert idat is not None and len(zlib.decompress(idat)) == 40 * (1 + 3 * 60)  # a filter byte per row
    assert P.png_idat(_png(1, "RGBA")) is None
    assert P.png_idat(b"not a png") is None and P.png_idat(data[:20]) is None


def test_png_passthrough_gives_weasyprints_own_bytes_for_default_compression(monkeypatch):
    """An RGB PNG compressed as Pillow does by default is embedded with the bytes WeasyPrint's
    re-encoding gives; both the passthrough and the fontTools pre-drop of GSUB/GPOS leave the
    PDF's bytes as without them."""
    import contextlib

    url = P.figure_url("fig")
    html = (f'<html><body><p style="font-family: DejaVu Sans">Text, bold <b>AVAV</b> Wa</p>'
            f'<p style="font-family: DejaVu Serif"><i>italic</i></p><img src="{url}"></body></html>')
    images = {url: _png(None)}
    fast = P.pdf_bytes(html, base_url=".", images=images)
    monkeypatch.setattr(P, "_png_passthrough", contextlib.nullcontext)
    monkeypatch.setattr(P, "_layout_tables_dropped_first", contextlib.nullcontext)
    assert P.pdf_bytes(html, base_url=".", images=images) == fast
