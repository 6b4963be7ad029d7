"""The report's figure step: every figure spec drawn and serialized, in worker processes.

The context builders name the figures (:class:`lqgltr.report.context.ReportFigure`); this step
draws each one whole from its spec, serializes it to SVG (for the HTML and ``figures/``) and, for
the PDF, to PNG (:data:`PDF_DPI`), and frees it. Figures are independent, so they are drawn in
forked worker processes (:data:`FIGURE_WORKERS_ENV`); the bytes do not depend on the number of
workers.

:class:`FigureStep` starts the drawing and returns at once, so the calling process can do other
work meanwhile: :func:`lqgltr.report.build.build_report` lays the PDF out while the figures are
drawn (:meth:`FigureStep.pending`, :class:`lqgltr.report.pdf.PendingImages`); the layout needs
only each PNG's pixel size, which :meth:`FigureStep.png_sizes` gets from each figure function
without drawing (:func:`lqgltr.report.figures.figure_size`). :func:`draw_figures` is the step run to completion.

The pool itself, :class:`DrawPool`, runs any zero-argument drawing jobs so; ``lqgltr design``
draws its plots with it while it computes the robust stability margin (:mod:`lqgltr.cli`).
"""

from __future__ import annotations

import concurrent.futures
import functools
import html
import itertools
import multiprocessing
import os
import re
from collections.abc import Callable, Sequence
from typing import Any, Generic, Self, TypeVar

from lqgltr._cpus import usable_cpus
from lqgltr._lazy import lazy_module
from lqgltr._procs import die_with_parent
from lqgltr.errors import InputError
from lqgltr.report.context import ReportFigure
from lqgltr.report.pdf import PendingImages, figure_url

# matplotlib: loaded by the first figure drawn, not by a DrawPool alone (``lqgltr design``)
_figures = lazy_module("lqgltr.report.figures")

__all__ = ["FIGURE_WORKERS_ENV", "FIGURE_WORKERS_MAX", "PDF_DPI", "DrawPool", "FigureStep", "draw_figures",
           "figure_workers"]

#: Resolution of the PNG figures of the PDF [dots per inch] (the figures are 6.4 in wide).
PDF_DPI = 200
#: Most processes the figure step draws in (figures are independent; see :func:`draw_figures`).
FIGURE_WORKERS_MAX = 4
#: Environment variable that sets the figure step's processes (a positive integer); ``1`` draws
#: every figure in the calling process, for a machine whose cores are already busy (CI runs the
#: test suite on both cores, ``.ci/run``).
FIGURE_WORKERS_ENV = "LQGLTR_FIGURE_WORKERS"


#: The jobs of the draw pools under way, by pool number. Forked workers inherit them and run a job
#: by its index (:func:`_run_inherited`): a job may hold systems (the design figures take the
#: loops, :mod:`lqgltr.report.figures_design`), which python-control cannot pickle.
_JOBS: dict[int, list[Callable[[], Any]]] = {}
_POOL_NUMBERS = itertools.count()

T = TypeVar("T")


def _run_inherited(pool: int, k: int) -> Any:
    """In a forked worker: run job ``k`` of draw pool ``pool`` (:data:`_JOBS`)."""
    return _JOBS[pool][k]()


def _draw_one(spec: ReportFigure, png: bool) -> tuple[str, bytes | None]:
    """Draw one figure spec; return its SVG document and (for the PDF) its PNG bytes."""
    fig = spec.render()
    svg = titled_svg(_figures.figure_to_svg(fig, spec.id), f"Fig. {spec.number}. {spec.title}")
    data = None
    if png:
        # the SVG draw ran the constrained layout; keep its positions for the PNG (the layout is
        # in figure fractions and points, independent of the dpi) instead of solving it again,
        # which is half of a figure's drawing time
        fig.set_layout_engine("none")
        data = _figures.figure_to_png(fig, dpi=PDF_DPI)
    fig.clear()
    return svg, data


def figure_workers(count: int, *, beside: bool = False) -> int:
    """Processes for ``count`` figures: :data:`FIGURE_WORKERS_ENV` if set, else one per usable
    core (``beside``: one core fewer, at least 1, for the work the calling process does
    meanwhile), at most :data:`FIGURE_WORKERS_MAX`."""
    env = os.environ.get(FIGURE_WORKERS_ENV, "").strip()
    if env:
        if not env.isdigit() or int(env) < 1:
            raise InputError(FIGURE_WORKERS_ENV, f"expected a positive integer, got {env!r}")
        return max(1, min(count, int(env)))
    cpus = usable_cpus()
    return max(1, min(count, cpus - 1 if beside else cpus, FIGURE_WORKERS_MAX))


def titled_svg(svg: str, title: str) -> str:
    """``svg`` with its accessible name: ``role="img"`` and a ``<title>`` (the figure's number and
    title) as the first child of ``<svg>``, which screen readers and browsers show as the figure's
    alternative text (instead of the metadata's creator)."""
    start = svg.index("<svg")
    end = svg.index(">", start)
    return f'{svg[:end]} role="img">\n <title>{html.escape(title, quote=False)}</title>{svg[end + 1:]}'


def _inline_svg(svg: str) -> str:
    """Strip the XML prolog and size attributes so the SVG scales with its container."""
    body = svg[svg.index("<svg"):]
    return re.sub(r'^<svg([^>]*?) width="[^"]*" height="[^"]*"', r"<svg\1", body, count=1)


class DrawPool(Generic[T]):
    """Zero-argument drawing jobs run in forked worker processes: started on construction,
    collected by :meth:`results`.

    Parameters
    ----------
    jobs : sequence of callables
        Each returns a picklable result (the bytes of a figure); each must depend only on what it
        holds, so that the results do not depend on the process that runs it.
    workers : int, optional
        Processes to run in (default: the environment variable :data:`FIGURE_WORKERS_ENV` if set,
        else the usable cores, at most :data:`FIGURE_WORKERS_MAX`); with 1 (or one job)
        everything runs in the calling process, by :meth:`results`. Worker processes are forked
        (POSIX), so they start with this process's imports and the jobs (nothing of a job is
        pickled); they start at once, in order.
    beside : bool
        The calling process keeps working meanwhile: by default one worker process fewer than
        the cores, and a worker process even when that leaves one (with :data:`FIGURE_WORKERS_ENV`
        = 1 everything still runs in the calling process).

    Use as a context manager (or call :meth:`close`) so that the workers end on an error too.
    """

    def __init__(self, jobs: Sequence[Callable[[], T]], *, workers: int | None = None, beside: bool = False):
        self.jobs = list(jobs)
        pooled_min = 2
        if workers is None:
            workers = figure_workers(len(self.jobs), beside=beside)
            if beside and os.environ.get(FIGURE_WORKERS_ENV, "").strip() != "1":
                pooled_min = 1
        if not isinstance(workers, int) or isinstance(workers, bool) or workers < 1:
            raise InputError("workers", f"expected a positive integer, got {workers!r}")
        self._pool: concurrent.futures.ProcessPoolExecutor | None = None
        self._futures: list[concurrent.futures.Future[T]] = []
        self._results: list[T] | None = None
        self._number = next(_POOL_NUMBERS)
        if workers >= pooled_min and self.jobs and "fork" in multiprocessing.get_all_start_methods():
            ctx = multiprocessing.get_context("fork")
            _JOBS[self._number] = self.jobs  # before the pool forks its workers (at the first submit)
            self._pool = concurrent.futures.ProcessPoolExecutor(max_workers=min(workers, len(self.jobs)),
                                                                mp_context=ctx, initializer=die_with_parent,
                                                                initargs=(os.getpid(),))
            self._futures = [self._pool.submit(_run_inherited, self._number, k) for k in range(len(self.jobs))]

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """End the worker processes (jobs not yet started are dropped)."""
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
        _JOBS.pop(self._number, None)

    @property
    def in_workers(self) -> bool:
        """True when the jobs are being run in worker processes (else :meth:`results` runs them)."""
        return self._pool is not None or (bool(self._futures) and self._results is None)

    def results(self, *, share: bool = True) -> list[T]:
        """The jobs' results, in order; waits for the workers, running the jobs that none has
        started yet in this process meanwhile (``share=False``: only waits)."""
        if self._results is None:
            if self._pool is not None:
                done: list[Any] = [None] * len(self.jobs)
                ran = [False] * len(self.jobs)
                # the workers take the jobs from the front; this process, now free, runs the ones
                # no worker has started, from the back
                for k in range(len(self.jobs) - 1, -1, -1):
                    if not share or not self._futures[k].cancel():
                        break
                    done[k], ran[k] = self.jobs[k](), True
                self._results = [d if r else fut.result() for d, r, fut in zip(done, ran, self._futures)]
                self.close()
            else:
                self._results = [job() for job in self.jobs]
        return self._results


class FigureStep:
    """Figure specs being drawn: started on construction, collected by :meth:`result`.

    Parameters
    ----------
    specs : sequence of ReportFigure
        The figures of the context, in document order (:meth:`ReportFigure.render` draws one).
    png : bool
        Also render each figure to PNG (:data:`PDF_DPI`), for the PDF.
    workers, beside
        As for :class:`DrawPool`, which draws the figures: each is drawn whole in one process
        from its spec alone, so the bytes do not depend on the number of workers.

    Use as a context manager (or call :meth:`close`) so that the workers end on an error too.
    """

    def __init__(self, specs: Sequence[ReportFigure], *, png: bool, workers: int | None = None,
                 beside: bool = False):
        self.specs = list(specs)
        self.png = bool(png)
        self._draws: DrawPool[tuple[str, bytes | None]] = DrawPool(
            [functools.partial(_draw_one, s, self.png) for s in self.specs], workers=workers, beside=beside)
        self._result: dict[str, dict[str, Any]] | None = None

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """End the worker processes (figures not yet drawn are dropped)."""
        self._draws.close()

    @property
    def in_workers(self) -> bool:
        """True when the figures are being drawn in worker processes (else :meth:`result` draws them)."""
        return self._draws.in_workers

    @property
    def _futures(self) -> list[concurrent.futures.Future[tuple[str, bytes | None]]]:
        return self._draws._futures

    def png_sizes(self) -> dict[str, tuple[int, int]]:
        """Figure id -> ``(width, height)`` in pixels of its PNG, from each figure's size
        (:func:`lqgltr.report.figures.figure_size`: nothing is drawn here)."""
        sizes = {}
        for f in self.specs:
            w, h = _figures.figure_size(f.render)
            sizes[f.id] = (int(w * PDF_DPI), int(h * PDF_DPI))  # the Agg canvas truncates, as here
        return sizes

    def pending(self) -> PendingImages:
        """The PNGs as :class:`lqgltr.report.pdf.PendingImages` (URLs :func:`lqgltr.report.pdf.figure_url`)."""
        if not self.png:
            raise ValueError("png: the figure step was started without PNGs")
        sizes = {figure_url(k): v for k, v in self.png_sizes().items()}
        return PendingImages(sizes=sizes, fetch=self.png_images)

    def png_images(self) -> dict[str, bytes]:
        """Figure URL (:func:`lqgltr.report.pdf.figure_url`) -> PNG bytes; waits for the drawing."""
        return {figure_url(k): f["_png"] for k, f in self.result().items() if f["_png"] is not None}

    def result(self, *, share: bool = True) -> dict[str, dict[str, Any]]:
        """Figure id -> ``{"id", "number", "title", "caption", "svg"`` (inlined markup)``, "file",
        "_svg_file"`` (the SVG document)``, "_png"}``, in document order; waits for the workers,
        drawing the figures that none has started yet in this process meanwhile (``share=False``:
        only waits)."""
        if self._result is None:
            drawn = self._draws.results(share=share)
            self._result = {
                f.id: {"id": f.id, "number": f.number, "title": f.title, "caption": f.caption,
                       "svg": _inline_svg(svg), "file": f"figures/{f.id}.svg", "_svg_file": svg, "_png": data}
                for f, (svg, data) in zip(self.specs, drawn)}
        return self._result


def draw_figures(specs: Sequence[ReportFigure], *, png: bool, workers: int | None = None) -> dict[str, dict[str, Any]]:
    """The report's figure step run to completion: draw every figure spec and serialize it (SVG,
    and PNG for the PDF); see :class:`FigureStep` for ``workers``.

    Returns
    -------
    dict
        Figure id -> ``{"id", "number", "title", "caption", "svg"`` (inlined markup)``, "file",
        "_svg_file"`` (the SVG document)``, "_png"}``, in document order.
    """
    with FigureStep(specs, png=png, workers=workers) as step:
        return step.result()
