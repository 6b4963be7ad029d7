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
import logging
import os
from collections.abc import Iterator
from pathlib import Path

from lqgltr._io import atomic_write_bytes

__all__ = ["PDF_IDENTIFIER", "SOURCE_DATE_EPOCH", "pdf_bytes", "write_pdf"]

#: The PDF's fixed ``/ID`` (WeasyPrint's ``pdf_identifier``).
PDF_IDENTIFIER = b"lqgltr-design-report"
#: The time stamp fontTools writes into each embedded font subset (seconds since 1970).
SOURCE_DATE_EPOCH = "0"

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


def pdf_bytes(html: str, *, base_url: str | Path) -> bytes:
    """The PDF of ``html`` (``@media print`` rules), deterministic and machine-independent.

    Parameters
    ----------
    html : str
        The document; relative references (figures) resolve against ``base_url``.
    base_url : str or Path
        Directory the document's relative URLs refer to.

    Returns
    -------
    bytes
        The PDF: fonts subset by fontTools (see the module docstring), no dates, a fixed
        generator and ``/ID``.
    """
    if not isinstance(html, str):
        raise TypeError(f"html: expected a str, got {type(html).__name__}")
    import weasyprint

    with _fonttools_subsetting() as subset:
        doc = weasyprint.HTML(string=html, base_url=str(base_url), media_type="print").render()
        doc.metadata.created = None
        doc.metadata.modified = None
        doc.metadata.generator = "lqgltr report (WeasyPrint)"
        return doc.write_pdf(pdf_identifier=PDF_IDENTIFIER, full_fonts=not subset)


def write_pdf(html: str, path: Path, *, base_url: Path) -> Path:
    """Print ``html`` to ``path`` (atomically) with :func:`pdf_bytes`."""
    return atomic_write_bytes(path, pdf_bytes(html, base_url=base_url))
