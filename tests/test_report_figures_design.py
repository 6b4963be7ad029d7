"""The design figures draw what their captions say (issue 19, point 7).

* Fig. 3: the target's dashed curves are drawn above the recovered loop's solid ones (where LTR
  recovers the target they coincide, and a dashed curve under a solid one is invisible);
* a single-channel loop has one singular value: its legend does not list a max σ and a min σ;
* the per-channel disk-margin legend lies above the bars, never over one;
* every figure's SVG carries its own title as alternative text.
"""

from __future__ import annotations

import control
import numpy as np
from matplotlib.transforms import Bbox

from lqgltr.report.figure_step import titled_svg
from lqgltr.report.figures_design import fig_channel_margins, fig_recovery

W = np.geomspace(0.01, 100.0, 50)
#: diag(10/s, 1/s): singular values 10/w and 1/w
TWO = control.ss(np.zeros((2, 2)), np.eye(2), np.diag([10.0, 1.0]), 0)
ONE = control.ss(control.tf([10.0], [1.0, 0.0]))


def _lines(fig):
    """The curves (the 0 dB line aside)."""
    return [ln for ln in fig.axes[0].get_lines() if len(ln.get_xdata()) == W.size]


def test_target_dashed_is_drawn_above_the_recovered_solid():
    fig = fig_recovery(W, TWO, TWO, title="x", rho=1e3, lqg=0.5 * TWO)
    lines = _lines(fig)
    dashed = [ln for ln in lines if ln.get_linestyle() not in ("-", ":")]
    solid = [ln for ln in lines if ln.get_linestyle() == "-"]
    assert len(dashed) == 2 and len(solid) == 2
    assert min(ln.get_zorder() for ln in dashed) > max(ln.get_zorder() for ln in solid)
    assert max(lines.index(ln) for ln in solid) < min(lines.index(ln) for ln in dashed)  # and drawn after


def test_single_channel_legend_has_no_coinciding_max_and_min():
    fig = fig_recovery(W, ONE, ONE, title="x", rho=1e3, lqg=0.5 * ONE)
    labels = [x.get_text() for x in fig.axes[0].get_legend().get_texts()]
    assert labels == ["LQG/LTR (ρ = 1e+03) σ", "plain LQG (ρ = 0)", "TFL σ"]
    assert len(_lines(fig)) == 3
    two = fig_recovery(W, TWO, TWO, title="x")
    assert any("min σ" in x.get_text() for x in two.axes[0].get_legend().get_texts())


def test_channel_margin_legend_does_not_cover_a_bar():
    loops = [("LQR target", [2.0, 1.9, np.inf]), ("LQG (ρ = 0)", [0.3, 1.2, 0.8]), ("LQG/LTR", [1.8, 2.0, 1.95])]
    fig = fig_channel_margins(["a", "b", "c"], loops, title="t", side="input")
    fig.canvas.draw()
    ax = fig.axes[0]
    legend = ax.get_legend().get_window_extent()
    bars = [p.get_window_extent() for p in ax.patches]
    assert bars and not any(Bbox.intersection(legend, b) is not None and
                            Bbox.intersection(legend, b).width > 0 and Bbox.intersection(legend, b).height > 0
                            for b in bars)


def test_svg_title_is_the_figures_own():
    svg = '<?xml version="1.0"?>\n<svg xmlns="http://www.w3.org/2000/svg" version="1.1">\n <metadata/>\n</svg>\n'
    out = titled_svg(svg, "Fig. 3a. Singular values of A & B")
    assert '<svg xmlns="http://www.w3.org/2000/svg" version="1.1" role="img">\n <title>Fig. 3a. Singular values of A &amp; B</title>' in out
    assert out.endswith(" <metadata/>\n</svg>\n")


def test_draw_pool_runs_inherited_closures_in_workers_and_the_unstarted_ones_here(monkeypatch):
    """DrawPool (the report's figure step and ``lqgltr design``): jobs are inherited by forked
    workers, never pickled (a lambda over a system works), results come in job order and equal
    the serial ones; with LQGLTR_FIGURE_WORKERS=1 everything runs in the calling process (the
    calling process running the jobs no worker has started: test_report.py, the figure step)."""
    import os

    from lqgltr.report.figure_step import FIGURE_WORKERS_ENV, DrawPool

    jobs = [lambda k=k: (k, float(np.sum(TWO.A)) + k, os.getpid()) for k in range(6)]
    with DrawPool(jobs, workers=1) as serial:
        assert not serial.in_workers
        got = serial.results()
    assert [r[:2] for r in got] == [(k, float(k)) for k in range(6)] and {r[2] for r in got} == {os.getpid()}
    with DrawPool(jobs, workers=2) as pool:
        assert pool.in_workers
        pooled = pool.results(share=False)  # only waits: every job ran in a worker
    assert [r[:2] for r in pooled] == [r[:2] for r in got] and os.getpid() not in {r[2] for r in pooled}
    monkeypatch.setenv(FIGURE_WORKERS_ENV, "1")
    with DrawPool(jobs, beside=True) as here:
        assert not here.in_workers and {r[2] for r in here.results()} == {os.getpid()}
    monkeypatch.setenv(FIGURE_WORKERS_ENV, "2")
    with DrawPool(jobs[:1], beside=True) as one:  # one job: one worker beside this process
        assert one.in_workers and one.results()[0][:2] == (0, 0.0)
