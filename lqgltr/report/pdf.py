"""Print the report's HTML to PDF with WeasyPrint, with the same bytes on every machine.

WeasyPrint embeds a subset of each font it uses. It subsets with the system library
HarfBuzz-Subset (``libharfbuzz-subset.so.0``) when the machine has it and with fontTools
otherwise, and the two give different font programs, so the same HTML printed on two machines
differed in the PDF's font streams (found on a fresh Debian machine: the committed report had
been printed where Debian's ``chromium`` package had pulled in ``libharfbuzz-subset0``; the
README command on a machine without it changed ``report.pdf`` and nothing else). fontTools,
moreover, stamps each subset font's ``head.modified`` with the time of the run, so the fontTools
path was not even reproducible run to run.

:func:`pdf_bytes` therefore always subsets with fontTools, a pinned Python package
(``requirements-lock.txt``), with ``SOURCE_DATE_EPOCH`` fixed while it runs (fontTools takes the
time stamp from it, ``fontTools.misc.timeTools.timestampNow``). A WeasyPrint that no longer has
the switch this relies on embeds whole fonts instead (``full_fonts``): a larger file, still
independent of the system's subsetting library. The PDF also gets no creation or modification
date, a fixed generator and a fixed ``/ID``.

The fonts themselves come from the system (fontconfig; DejaVu on the project's machines), and
the layout from its Pango: the byte-for-byte claim is for machines of the same kind
(docs/report.md, "Reproducing the committed report").
"""

from __future__ import annotations

import contextlib
import io
import logging
import os
import re
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lqgltr._io import atomic_write_bytes

__all__ = ["FIGURE_URL", "PDF_IDENTIFIER", "SOURCE_DATE_EPOCH", "PendingImages", "figure_url", "pdf_bytes", "png_idat",
           "preload", "write_pdf"]

#: The PDF's fixed ``/ID`` (WeasyPrint's ``pdf_identifier``).
PDF_IDENTIFIER = b"lqgltr-design-report"
#: The time stamp fontTools writes into each embedded font subset (seconds since 1970).
SOURCE_DATE_EPOCH = "0"

#: URL scheme of the report's figures in the HTML printed to PDF (``lqgltr-figure:<figure id>``): the
#: PNG bytes come from :func:`pdf_bytes`'s ``images``/``pending``, not from a file or a ``data:`` URI,
#: so the PDF does not depend on where the report is staged, and a figure may still be being
#: drawn while WeasyPrint lays the document out.
FIGURE_URL = "lqgltr-figure:"

#: WeasyPrint's message when it subsets with fontTools: expected here, not a warning to the user.
_FONTTOOLS_NOTICE = "Using fontTools instead of HarfBuzz-Subset"


class _DropNotice(logging.Filter):
    def filter(self, record: logging.LogRecord) -> bool:
        return _FONTTOOLS_NOTICE not in record.getMessage()


@contextlib.contextmanager
def _fonttools_subsetting() -> Iterator[bool]:
    """Make WeasyPrint subset fonts with fontTools, time-stamped ``SOURCE_DATE_EPOCH``.

    Yields True when the switch exists (WeasyPrint's ``pdf.fonts.harfbuzz_subset``, the handle
    of the system library it would use, looked up at each subset), False when it does not.
    Everything is restored on exit.
    """
    from weasyprint.pdf import fonts

    have_switch = hasattr(fonts, "harfbuzz_subset")
    saved_lib = getattr(fonts, "harfbuzz_subset", None)
    saved_epoch = os.environ.get("SOURCE_DATE_EPOCH")
    log = logging.getLogger("weasyprint")
    notice = _DropNotice()
    log.addFilter(notice)
    os.environ["SOURCE_DATE_EPOCH"] = SOURCE_DATE_EPOCH
    if have_switch:
        fonts.harfbuzz_subset = None
    try:
        yield have_switch
    finally:
        if have_switch:
            fonts.harfbuzz_subset = saved_lib
        if saved_epoch is None:
            os.environ.pop("SOURCE_DATE_EPOCH", None)
        else:
            os.environ["SOURCE_DATE_EPOCH"] = saved_epoch
        log.removeFilter(notice)


@contextlib.contextmanager
def _cached_language_fallback() -> Iterator[None]:
    """Memoize :func:`pyphen.language_fallback` while WeasyPrint lays the document out.

    WeasyPrint asks it for the hyphenation language of every line it cannot fit at once (about
    16,000 times for the paper's report), and each call rebuilds a dictionary of pyphen's hundred
    languages: ≈ 3 % of the PDF's CPU time. The function is pure (a language tag in, a name out),
    so the cached one returns the same values and the PDF's bytes do not change. Restored on exit.
    """
    import functools

    import pyphen

    saved = pyphen.language_fallback
    pyphen.language_fallback = functools.lru_cache(maxsize=None)(saved)
    try:
        yield
    finally:
        pyphen.language_fallback = saved


@contextlib.contextmanager
def _layout_tables_dropped_first() -> Iterator[None]:
    """Have fontTools drop the layout tables WeasyPrint asks it to drop before it reads them.

    WeasyPrint subsets with ``drop_tables`` += GSUB, GPOS (the PDF needs neither: the text is
    shaped already). fontTools 4.69's ``Subsetter.subset`` first converts the font's GDEF, GSUB
    and GPOS to their compact in-memory form (``fontTools.ttLib.beyond64k``), which decompiles the
    whole of them, and only then drops GSUB and GPOS: DejaVu's are large, and reading them was
    about 10 % of the PDF's CPU time (six faces, cProfile). Deleting them from the unread font
    first, with the legacy ``kern`` table that fontTools drops when the font has GPOS (its
    ``legacy_kern`` option), leaves the same subset: the PDF's bytes do not change (compared).
    Restored on exit.
    """
    from fontTools import subset

    saved = subset.Subsetter.subset

    def subset_(self: Any, font: Any) -> Any:
        drop = [t for t in ("GSUB", "GPOS") if t in self.options.drop_tables and t in font]
        if "GPOS" in drop and "kern" in font and not self.options.legacy_kern:
            drop.append("kern")
        for tag in drop:
            del font[tag]
        return saved(self, font)

    subset.Subsetter.subset = subset_
    try:
        yield
    finally:
        subset.Subsetter.subset = saved


_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def png_idat(data: bytes) -> bytes | None:
    """The compressed image data (the joined IDAT chunks) of an 8-bit RGB, non-interlaced PNG, or None.

    That data is a zlib stream of the PNG-filtered scanlines, which a PDF image reads as it is
    (``/FlateDecode`` with ``/Predictor 15``, ``/Colors 3``: ISO 32000-1, 7.4.4.4); see
    :func:`_png_passthrough`.
    """
    if not isinstance(data, (bytes, bytearray)) or len(data) < 33 or data[:8] != _PNG_SIGNATURE or data[12:16] != b"IHDR":
        return None
    depth, colour, _, _, interlace = data[24], data[25], data[26], data[27], data[28]
    if depth != 8 or colour != 2 or interlace != 0:
        return None
    chunks, i = [], 8
    while i + 8 <= len(data):
        n = int.from_bytes(data[i:i + 4], "big")
        kind = data[i + 4:i + 8]
        if kind == b"IDAT":
            chunks.append(bytes(data[i + 8:i + 8 + n]))
        elif kind == b"IEND":
            break
        i += 12 + n
    return b"".join(chunks) or None


@contextlib.contextmanager
def _png_passthrough() -> Iterator[None]:
    """Have WeasyPrint embed an 8-bit RGB PNG's compressed data as it is, instead of decoding it
    and compressing the pixels again.

    WeasyPrint (``RasterImage._get_png_data``) opens each PNG with Pillow, saves it again as PNG
    (zlib level 6) and embeds that file's IDAT data: for the report's 22 figures at 200 dpi about
    7 % of the PDF's CPU time, in the process whose layout is the report's critical path. The
    figures are already PNG (:func:`lqgltr.report.figures.figure_to_png`), so their own IDAT data
    (:func:`png_idat`) is embedded; any other image goes WeasyPrint's way. The PDF then carries the
    figures' pixels compressed as the figure step compressed them (deterministic: the same pixels
    give the same bytes). Restored on exit.
    """
    from weasyprint import images

    saved = images.RasterImage.__dict__["_get_png_data"]

    def get_png_data(pillow_image: Any) -> bytes:
        fp = getattr(pillow_image, "fp", None)
        idat = png_idat(fp.getvalue()) if isinstance(fp, io.BytesIO) and pillow_image.mode == "RGB" else None
        return idat if idat is not None else saved.__func__(pillow_image)

    images.RasterImage._get_png_data = staticmethod(get_png_data)
    try:
        yield
    finally:
        images.RasterImage._get_png_data = saved


def preload() -> None:
    """Import WeasyPrint and Pillow now (≈ 0.6 s), e.g. while this process would otherwise wait for
    another one (:func:`lqgltr.report.build.build_report` does so while the margin-vs-ρ data is
    computed), instead of at the start of :func:`pdf_bytes`."""
    import PIL.Image  # noqa: F401
    import weasyprint
    import weasyprint.urls  # noqa: F401


def figure_url(fig_id: str) -> str:
    """The URL under which the PDF's HTML references the PNG of figure ``fig_id`` (:data:`FIGURE_URL`)."""
    if not isinstance(fig_id, str) or not re.fullmatch(r"[A-Za-z][A-Za-z0-9_-]*", fig_id):
        raise ValueError(f"fig_id: must be a letter followed by letters, digits, - or _, got {fig_id!r}")
    return FIGURE_URL + fig_id


@dataclass(frozen=True)
class PendingImages:
    """PNG images of the document that may still be being drawn (in other processes).

    Attributes
    ----------
    sizes : mapping
        URL (:func:`figure_url`) -> ``(width, height)`` in pixels of its PNG (RGB, 8 bits, as
        :func:`lqgltr.report.figures.figure_to_png` writes).
    fetch : callable
        ``fetch()`` waits for every image and returns URL -> PNG bytes.
    """

    sizes: Mapping[str, tuple[int, int]]
    fetch: Callable[[], Mapping[str, bytes]]


def _fetcher(images: Mapping[str, bytes]) -> Any:
    """A WeasyPrint URL fetcher serving ``images`` (URL -> PNG bytes) for :data:`FIGURE_URL`
    URLs and fetching every other URL as WeasyPrint would."""
    from weasyprint.urls import FatalURLFetchingError, URLFetcher, URLFetcherResponse

    class _Figures(URLFetcher):
        def fetch(self, url: str, headers: Any = None) -> Any:
            if url.startswith(FIGURE_URL):
                if url not in images:  # stops the rendering (WeasyPrint would leave the figure out)
                    raise FatalURLFetchingError(f"images: no PNG for {url}")
                return URLFetcherResponse(url, images[url], {"Content-Type": "image/png"})
            return super().fetch(url, headers)

    return _Figures()


def _stand_in(url: str, size: tuple[int, int]) -> bytes:
    """A white RGB PNG of ``size`` that names ``url`` (so every stand-in's bytes are unique)."""
    from PIL import Image, PngImagePlugin

    info = PngImagePlugin.PngInfo()
    info.add_text("lqgltr-stand-in", url)
    buf = io.BytesIO()
    Image.new("RGB", size, (255, 255, 255)).save(buf, format="PNG", compress_level=1, pnginfo=info)
    return buf.getvalue()


def _png_size(data: bytes) -> tuple[int, int] | None:
    """``(width, height)`` of an 8-bit RGB PNG without transparency chunk, else None."""
    from PIL import Image

    with Image.open(io.BytesIO(data)) as im:
        ok = im.format == "PNG" and im.mode == "RGB" and "transparency" not in im.info
        return im.size if ok else None


def _put_images(cache: dict[Any, Any], stand_ins: Mapping[str, bytes], images: Mapping[str, bytes],
                sizes: Mapping[str, tuple[int, int]]) -> bool:
    """Replace, in WeasyPrint's image cache, the bytes of every stand-in image by its real image.

    WeasyPrint reads an image's header (size, mode) when it lays the document out and keeps its
    bytes in the ``cache`` it was given until it writes the PDF. True when every stand-in image
    was found there exactly once and every real image has its stand-in's size and mode;
    otherwise nothing is changed and the caller lays the document out again with the real images.
    """
    if set(images) != set(stand_ins) or any(_png_size(images[u]) != tuple(sizes[u]) for u in stand_ins):
        return False
    by_bytes = {data: url for url, data in stand_ins.items()}
    found = [(key, by_bytes[v]) for key, v in cache.items() if isinstance(v, bytes) and v in by_bytes]
    if sorted(url for _, url in found) != sorted(stand_ins):
        return False
    for key, url in found:
        cache[key] = images[url]
    return True


def pdf_bytes(html: str, *, base_url: str | Path, images: Mapping[str, bytes] | None = None,
              pending: PendingImages | None = None) -> bytes:
    """The PDF of ``html`` (``@media print`` rules), deterministic and machine-independent.

    Parameters
    ----------
    html : str
        The document; relative references (figures) resolve against ``base_url``.
    base_url : str or Path
        Directory the document's relative URLs refer to.
    images : mapping, optional
        URL (:func:`figure_url`) -> PNG bytes of the figures the document references so.
    pending : PendingImages, optional
        Instead of ``images``: figures still being drawn. The document is laid out with white
        stand-in images of the same pixel size (the layout reads only an image's size), then
        ``pending.fetch()`` waits for the figures, which take the stand-ins' place before the
        PDF is written; the bytes are those of a PDF printed from ``images`` (the layout is
        repeated with the real images if WeasyPrint did not keep the stand-in images where
        expected, or a figure's size differs from the announced one).

    Returns
    -------
    bytes
        The PDF: fonts subset by fontTools (see the module docstring), no dates, a fixed
        generator and ``/ID``.
    """
    if not isinstance(html, str):
        raise TypeError(f"html: expected a str, got {type(html).__name__}")
    if images is not None and pending is not None:
        raise ValueError("pending: give either images or pending, not both")
    import weasyprint

    def render(served: Mapping[str, bytes], cache: dict[Any, Any] | None = None) -> Any:
        return weasyprint.HTML(string=html, base_url=str(base_url), media_type="print",
                               url_fetcher=_fetcher(served)).render(cache=cache)

    with (_fonttools_subsetting() as subset, _cached_language_fallback(), _layout_tables_dropped_first(),
          _png_passthrough()):
        if pending is None:
            doc = render(images or {})
        else:
            stand_ins = {url: _stand_in(url, size) for url, size in pending.sizes.items()}
            cache: dict[Any, Any] = {}
            doc = render(stand_ins, cache)
            real = pending.fetch()
            if not _put_images(cache, stand_ins, real, pending.sizes):
                doc = render(real)
        doc.metadata.created = None
        doc.metadata.modified = None
        doc.metadata.generator = "lqgltr report (WeasyPrint)"
        return doc.write_pdf(pdf_identifier=PDF_IDENTIFIER, full_fonts=not subset)


def write_pdf(html: str, path: Path, *, base_url: Path, images: Mapping[str, bytes] | None = None,
              pending: PendingImages | None = None) -> Path:
    """Print ``html`` to ``path`` (atomically) with :func:`pdf_bytes` (``images``, ``pending``: see there)."""
    return atomic_write_bytes(path, pdf_bytes(html, base_url=base_url, images=images, pending=pending))
