"""Loop plots from the API, named as python-control's ``*_plot`` and MATLAB's ``loopview``.

The one set of plot functions of lqgltr; the report draws its Fig. 3, its ρ family and its
margin-vs-ρ figure with them (:mod:`lqgltr.report.figures_design`,
:mod:`lqgltr.report.margins_compact`), so a figure made here looks as the report's. Each returns a
:class:`matplotlib.figure.Figure` and, like python-control, draws into ``ax=`` when given (then it
returns the figure that holds ``ax``). No pyplot state is touched (figures are built with
``matplotlib.figure.Figure``, which works with the Agg backend); nothing is shown or saved here.

* :func:`sigma_plot` -- target (dashed) and recovered (solid) singular values, Okamoto et al.
  (2004) Fig. 3, optionally the plain LQG loop (dotted);
* :func:`rho_family_plot` -- the loops of an LTR sweep over ``rho``, darker for larger ``rho``
  (Doyle & Stein 1981, Fig. 9 style);
* :func:`diskmargin_plot` -- disk gain and phase margins over frequency, loop-at-a-time and
  multiloop (MATLAB ``diskmarginplot``; Seiler, Packard & Gahinet 2020);
* :func:`margin_sweep_plot` -- multiloop disk margin ``alpha`` at the plant input and output
  against ``rho`` (:func:`lqgltr.analysis.sweep.margin_sweep`);
* :func:`loopview` -- MATLAB ``loopview(P, C)``: sensitivity and complementary sensitivity at the
  plant output and input, with the classical and disk margins (Skogestad & Postlethwaite 2005,
  sec. 3.3 and 9.2).

Systems may be state-space models or frequency-response data (measured loops,
:mod:`lqgltr.analysis.frd`), which are drawn on their own grid.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from lqgltr.analysis.diskmargin import (
    DiskMarginResult,
    DiskMarginsIO,
    disk_gain_phase,
    disk_margins,
)
from lqgltr.analysis.frd import is_frd
from lqgltr.analysis.loopsens import loopsens
from lqgltr.analysis.margins import loop_margins
from lqgltr.analysis.sigma import check_omega, sigma, system_grid
from lqgltr.analysis.sweep import MarginSweep
from lqgltr.errors import InputError
from lqgltr.lti import sampled_ss_data

__all__ = ["diskmargin_plot", "loopview", "margin_sweep_plot", "rho_family_plot", "sigma_plot"]

_TARGET_DASH = (0, (4, 3))


def _axes(ax: Any, count: int, figsize: tuple[float, float], **grid: Any) -> tuple[Any, list[Axes]]:
    """The figure and ``count`` axes to draw on: ``ax`` (one Axes, or a sequence of ``count``) or a
    new constrained-layout figure of ``figsize`` with a column of ``count`` axes."""
    if ax is None:
        fig = Figure(figsize=figsize, layout="constrained")
        axes = fig.subplots(count, 1, squeeze=False, **grid)[:, 0] if count > 1 else [fig.add_subplot()]
        return fig, list(axes)
    axes = [ax] if isinstance(ax, Axes) else list(ax) if isinstance(ax, (list, tuple, np.ndarray)) else None
    if axes is None or len(axes) != count or not all(isinstance(a, Axes) for a in axes):
        want = "a matplotlib Axes" if count == 1 else f"a sequence of {count} matplotlib Axes"
        raise InputError("ax", f"must be {want}, got {type(ax).__name__}")
    return axes[0].figure, axes


def _db(x: np.ndarray) -> np.ndarray:
    return 20.0 * np.log10(np.maximum(np.asarray(x, dtype=float), 1e-300))


def _grid(systems: Sequence[tuple[str, Any]], omega: Any) -> np.ndarray:
    """``omega`` validated, or a grid covering the dynamics of all ``systems`` (argument name,
    system); frequency-response data fix the grid (all of them must share it)."""
    data = [(name, s) for name, s in systems if is_frd(s)]
    if data:
        w = np.asarray(data[0][1].omega, dtype=float)
        for name, d in data[1:]:
            if not np.array_equal(np.asarray(d.omega), w):
                raise InputError(name, f"frequency-response data must share one grid with {data[0][0]}")
        return w
    mats = [sampled_ss_data(name, s) for name, s in systems]  # a refusal names the argument
    if omega is not None:
        return check_omega(omega)
    ws = []
    for *m, dt in mats:  # continuous or sampled loops (a sampled grid stops below Nyquist)
        ws.append(system_grid(*m, num=400, dt=dt))
    lo = min(w.min() for w in ws)
    hi = max(w.max() for w in ws)
    return np.unique(np.concatenate([np.geomspace(lo, hi, 600)] + ws))


def _sv(sys: Any, w: np.ndarray) -> np.ndarray:
    """Singular values of ``sys`` (checked by :func:`_grid`) on ``w`` (data: on their own grid,
    which is ``w``), floored.

    Below 1e-15 of the largest value a singular value is round-off (it changes with the BLAS
    kernel by tens of dB): drawn at that floor, so the figure's bytes do not depend on it.
    """
    arr = np.asarray(sigma(sys)[0] if is_frd(sys) else sigma(sys, w)[0], dtype=float)
    top = float(np.max(arr, initial=0.0, where=np.isfinite(arr)))
    return np.maximum(arr, 1e-15 * top) if top > 0 else arr


def _rho_label(r: float) -> str:
    return "ρ = 0" if r == 0 else f"ρ = {r:.3g}"


def _finish_sv_axes(ax: Axes, omega: np.ndarray) -> None:
    """0 dB line and a log frequency axis labelled 0.01, 0.1, 1, 10 (plain text: no mathtext)."""
    from matplotlib.ticker import FuncFormatter, NullFormatter

    ax.axhline(0.0, color="black", linewidth=0.6)
    ax.set_xscale("log")
    ax.set_xlim(omega[0], omega[-1])
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("frequency [rad/s]")
    ax.set_ylabel("singular values [dB]")


def _is_ltr_result(x: Any) -> bool:
    # getattr_static: reading LTRResult.target_loop would build its python-control system
    return all(_has_static(x, a) for a in ("target_loop", "loops", "rho"))


def _has_static(x: Any, name: str) -> bool:
    try:
        inspect.getattr_static(x, name)
    except AttributeError:
        return False
    return True


def sigma_plot(target: Any, recovered: Any, omega: Any = None, *, rho: float | None = None, lqg: Any = None,
               ax: Any = None, title: str | None = None, figsize: tuple[float, float] = (6.4, 4.2)) -> Figure:
    """Singular values of a target loop (dashed) and of a recovered loop (solid), Okamoto et al.
    (2004) Fig. 3a/3b.

    The maximum and minimum singular values (one curve for a single-channel loop), the target
    drawn last, on top, where LTR makes the two coincide; 0 dB line and log frequency axis.

    Parameters
    ----------
    target, recovered : StateSpace, TransferFunction or FrequencyResponseData
        The target feedback loop (e.g. :attr:`LTRResult.target_loop
        <lqgltr.design.ltr.LTRResult>`) and the loop with the compensator (``K P`` at the input,
        ``P K`` at the output).
    omega : array_like, optional
        Frequencies [rad/s] (state-space systems; data keep their grid). Default: a grid covering
        the dynamics of the loops; pass ``LTRResult.omega`` for the grid of an LTR design.
    rho : float, optional
        Recovery parameter of ``recovered``, for the legend.
    lqg : system, optional
        The plain LQG loop (rho = 0), dotted.
    ax : matplotlib.axes.Axes, optional
        Draw into this axes instead of a new figure.
    title : str, optional
        Axes title.
    figsize : (float, float)
        Size [in] of a new figure.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import numpy as np, lqgltr
    >>> A, B, C = np.array([[0, 1.0], [-2, -3]]), np.array([[0], [1.0]]), np.array([[1.0, 1]])
    >>> res = lqgltr.ltr((A, B, C), lqgltr.lqr(A, B, np.eye(2), 1.0), np.eye(2), 1.0, [0, 1e4])
    >>> fig = sigma_plot(res.target_loop, res.loops[-1], res.omega, rho=1e4)
    >>> len(fig.axes)
    1
    """
    fig, (ax,) = _axes(ax, 1, figsize)
    loops = [("target", target), ("recovered", recovered)] + ([] if lqg is None else [("lqg", lqg)])
    w = _grid(loops, omega)
    t, r = _sv(target, w), _sv(recovered, w)
    one = t.shape[1] == 1 and r.shape[1] == 1  # one singular value (max = min): one curve, labelled σ
    lab = "LQG/LTR" + (f" ({_rho_label(float(rho))})" if rho is not None else "")
    ax.plot(w, _db(r[:, 0]), "-", color="#1f4e79", linewidth=1.6, zorder=2, label=lab + (" σ" if one else " max σ"))
    if not one:
        ax.plot(w, _db(r[:, -1]), "-", color="#c0504d", linewidth=1.6, zorder=2, label=lab + " min σ")
    if lqg is not None:
        q = _sv(lqg, w)
        ax.plot(w, _db(q[:, 0]), ":", color="#7f7f7f", zorder=1, label="plain LQG (ρ = 0)")
        if not one:
            ax.plot(w, _db(q[:, -1]), ":", color="#7f7f7f", zorder=1)
    ax.plot(w, _db(t[:, 0]), linestyle=_TARGET_DASH, color="black", linewidth=1.1, zorder=3,
            label="TFL σ" if one else "TFL max σ, min σ")
    if not one:
        ax.plot(w, _db(t[:, -1]), linestyle=_TARGET_DASH, color="black", linewidth=1.1, zorder=3)
    _finish_sv_axes(ax, w)
    ax.legend(loc="lower left")
    ax.set_title(title or "Target loop (dashed) and recovered loop (solid)")
    return fig


def rho_family_plot(result: Any, omega: Any = None, *, index: Sequence[int] | None = None, which: str = "both",
                    ax: Any = None, title: str | None = None, figsize: tuple[float, float] = (6.4, 4.2)) -> Figure:
    """Singular values of the loops of an LTR sweep over ``rho``, target dashed, darker curves for
    larger ``rho`` (Doyle & Stein 1981, Fig. 9 style).

    Parameters
    ----------
    result : LTRResult
        A sweep of :func:`lqgltr.ltr` (its ``target_loop``, ``loops`` and ``rho``).
    omega : array_like, optional
        Frequencies [rad/s]; default the sweep's own grid ``result.omega`` (plant and target
        features: a grid built from the compensated loops' ill-conditioned zeros would change
        with the BLAS kernel).
    index : sequence of int, optional
        The members of the sweep to draw (default all).
    which : {"both", "max", "min"}
        Which singular values to draw.
    ax, title, figsize
        As in :func:`sigma_plot`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib as mpl

    if not _is_ltr_result(result):
        raise InputError("result", f"must be an LTRResult of lqgltr.ltr, got {type(result).__name__}")
    if which not in ("both", "max", "min"):
        raise InputError("which", f"must be 'both', 'max' or 'min', got {which!r}")
    # the members as matrices (LTRResult.loop_system): no python-control system is built to draw them
    as_data = hasattr(result, "loop_system") and hasattr(result, "target_system")
    loops = [result.loop_system(i) for i in range(len(result.loops))] if as_data else list(result.loops)
    rhos = [float(r) for r in np.atleast_1d(result.rho)]
    if not loops:
        raise InputError("result", "has no loops")
    idx = list(range(len(loops))) if index is None else [int(i) for i in index]
    if not idx or any(not -len(loops) <= i < len(loops) for i in idx):
        raise InputError("index", f"must select members of the sweep of {len(loops)} loops, got {index!r}")
    fig, (ax,) = _axes(ax, 1, figsize)
    if omega is None and getattr(result, "omega", None) is not None:
        omega = result.omega
    target = result.target_system() if as_data else result.target_loop
    w = _grid([("result.target_loop", target), ("result.loops", loops[-1])], omega)
    cmap = mpl.colormaps["viridis"]
    n = max(len(idx) - 1, 1)
    cols = {"both": (0, -1), "max": (0,), "min": (-1,)}[which]
    for k, i in enumerate(idx):
        sv = _sv(loops[i], w)
        for j, col in enumerate(cols if sv.shape[1] > 1 else (0,)):
            ax.plot(w, _db(sv[:, col]), "-", color=cmap(0.9 * (1 - k / n)), linewidth=0.9,
                    label=_rho_label(rhos[i]) if j == 0 else None)
    t = _sv(target, w)
    for j, col in enumerate(cols if t.shape[1] > 1 else (0,)):
        ax.plot(w, _db(t[:, col]), linestyle=_TARGET_DASH, color="black", zorder=3,
                label="target (TFL)" if j == 0 else None)
    _finish_sv_axes(ax, w)
    ax.legend(loc="lower left", ncol=2 if len(idx) > 4 else 1)
    ax.set_title(title or "Loop transfer recovery over ρ (target dashed)")
    return fig


def _curves(alpha: np.ndarray, skew: float) -> tuple[np.ndarray, np.ndarray]:
    """Disk gain margin ``min(g_max, 1/g_min)`` [dB] and phase margin [deg] per alpha."""
    gm = np.empty(alpha.shape)
    pm = np.empty(alpha.shape)
    for idx, a in np.ndenumerate(alpha):
        lo, hi, p = disk_gain_phase(float(a) if np.isfinite(a) else math.inf, skew)
        gm[idx] = min(hi, 1.0 / lo if lo > 0 else math.inf)
        pm[idx] = p
    return _db(gm), pm


def diskmargin_plot(L: Any, skew: float = 0.0, omega: Any = None, *, ax: Any = None, title: str | None = None,
                    figsize: tuple[float, float] = (6.4, 5.0)) -> Figure:
    """Disk-based gain [dB] and phase [deg] margins over frequency (MATLAB ``diskmarginplot``).

    Parameters
    ----------
    L : StateSpace, FrequencyResponseData, DiskMarginResult or DiskMarginsIO
        Square loop, a result of :func:`lqgltr.analysis.diskmargin.disk_margins`, or the
        :class:`DiskMarginsIO` of ``disk_margins(P, C)`` (its input-side result is drawn).
    skew : float
        Skew (ignored for a result, which carries its own).
    omega : array_like, optional
        Frequencies [rad/s] (ignored for a result).
    ax : sequence of two matplotlib.axes.Axes, optional
        Draw the gain and the phase margins into these instead of a new figure.
    title, figsize
        As in :func:`sigma_plot`.

    Returns
    -------
    matplotlib.figure.Figure
        Top: gain margin ``min(g_max, 1/g_min)`` in dB; bottom: phase margin. Thin lines are
        loop-at-a-time margins per channel, the thick line the multiloop margin; the refined
        worst case is marked.
    """
    if isinstance(L, DiskMarginsIO):
        L = L.input
    res = L if isinstance(L, DiskMarginResult) else disk_margins(L, skew=skew, omega=omega)
    fig, (ax1, ax2) = _axes(ax, 2, figsize, sharex=True)
    w = res.omega
    for i in range(res.alpha_loops.shape[1]):
        g, p = _curves(res.alpha_loops[:, i], res.skew)
        ax1.semilogx(w, g, lw=0.9, label=f"loop {i} (others closed)")
        ax2.semilogx(w, p, lw=0.9)
    g, p = _curves(res.alpha_multiloop, res.skew)
    ax1.semilogx(w, g, "k-", lw=2.0, label="multiloop")
    ax2.semilogx(w, p, "k-", lw=2.0)
    mm = res.multiloop
    if math.isfinite(mm.frequency) and mm.frequency > 0:
        gw, pw = _curves(np.array([mm.alpha]), res.skew)
        ax1.plot([mm.frequency], gw, "ro", label=f"worst case α = {mm.alpha:.3g}")
        ax2.plot([mm.frequency], pw, "ro")
    gmax = np.nanmax(np.where(np.isfinite(g), g, np.nan)) if np.any(np.isfinite(g)) else 60.0
    ax1.set_ylim(0.0, min(60.0, max(6.0, 1.1 * float(gmax))))  # near-infinite margins clip at 60 dB
    ax1.set_ylabel("disk gain margin [dB]")
    ax2.set_ylabel("disk phase margin [deg]")
    ax2.set_xlabel("frequency [rad/s]")
    ax1.set_title(title or f"Disk margins (skew σ = {res.skew:g})")
    for a in (ax1, ax2):
        a.grid(True, which="both", alpha=0.3)
    ax1.legend(fontsize="small")
    return fig


def margin_sweep_plot(result: MarginSweep, *, chosen_rho: float | None = None, ax: Any = None,
                      title: str | None = None, figsize: tuple[float, float] = (6.4, 3.6)) -> Figure:
    """Multiloop disk margin ``alpha`` against ``rho`` (log axis) for an LTR sweep.

    Solid: plant input (``K P``); dashed: plant output (``P K``); thin horizontal lines: the
    target loop's ``alpha`` (black, dotted) and plain LQG's at the input and output (grey).
    ``rho = 0`` (plain LQG) has no place on a log axis and is drawn only as the reference lines.

    Parameters
    ----------
    result : MarginSweep
        From :func:`lqgltr.analysis.sweep.margin_sweep`.
    chosen_rho : float, optional
        The design's rho, marked with a vertical line.
    ax, title, figsize
        As in :func:`sigma_plot`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if not isinstance(result, MarginSweep):
        raise InputError("result", f"must be a MarginSweep, got {type(result).__name__}")
    fig, (ax,) = _axes(ax, 1, figsize)
    pos = result.rho > 0
    r = result.rho[pos]
    rate = "" if result.dt is None else f", sampled at {1.0 / result.dt:g} Hz"
    ax.semilogx(r, result.alpha_input[pos], "o-", color="C0", ms=3, label="LTR, plant input")
    ax.semilogx(r, result.alpha_output[pos], "s--", color="C1", ms=3, label="LTR, plant output")
    ax.axhline(result.target_alpha, color="black", ls=":", lw=1.2,
               label=f"target ({result.side}) α = {result.target_alpha:.3g}")
    for val, ls, where in ((result.lqg_alpha_input, "-", "input"), (result.lqg_alpha_output, "--", "output")):
        if math.isfinite(val):
            ax.axhline(val, color="0.55", ls=ls, lw=0.9, label=f"plain LQG, {where} α = {val:.3g}")
    if chosen_rho is not None:
        ax.axvline(float(chosen_rho), color="C3", lw=0.9, label=f"chosen ρ = {float(chosen_rho):.3g}")
    ax.set_xlabel("ρ")
    ax.set_ylabel("multiloop disk margin α")
    ax.set_title(title or f"Disk margin vs ρ (skew σ = {result.skew:g}{rate})")
    ax.set_ylim(bottom=0.0)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small")
    return fig


def _sens_axes(ax: Axes, w: np.ndarray, S: Any, T: Any, where: str) -> None:
    for sys, style, name in ((S, "-", "S"), (T, "--", "T")):
        ax.plot(w, _db(_sv(sys, w)[:, 0]), style, color="#1f4e79" if name == "S" else "#c0504d",
                label=f"max σ({name}{where})")
    _finish_sv_axes(ax, w)
    ax.legend(loc="lower left", fontsize="small")


def _fmt(x: float) -> str:
    return "inf" if math.isinf(x) else ("—" if math.isnan(x) else f"{x:.3g}")


def loopview(P: Any, K: Any, omega: Any = None, *, ax: Any = None, title: str | None = None,
             figsize: tuple[float, float] = (9.0, 6.0)) -> Figure:
    """MATLAB ``loopview(P, C)`` for the loop ``u = -K y``: S and T at both breaking points and
    the margins.

    Top: ``max σ`` of the sensitivity ``S`` and complementary sensitivity ``T`` at the plant
    output and at the plant input (:func:`~lqgltr.analysis.loopsens.loopsens`). Bottom: the
    loop-at-a-time classical margins and the disk margins of each side.

    Parameters
    ----------
    P, K : StateSpace, TransferFunction or FrequencyResponseData
        Plant and negative-feedback compensator (one of them may be data).
    omega : array_like, optional
        Frequencies [rad/s] for state-space loops.
    ax : sequence of three matplotlib.axes.Axes, optional
        Axes for the output side, the input side and the margins table, instead of a new figure.
    title, figsize
        As in :func:`sigma_plot` (the title is the figure's).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import control, lqgltr
    >>> P = control.ss(control.tf([1], [1, 1, 0]))
    >>> fig = loopview(P, control.ss([], [], [], [[2.0]]))
    >>> len(fig.axes)
    3
    """
    ls = loopsens(P, K)
    w = _grid([("P", ls.So)], omega)
    if ax is None:
        fig = Figure(figsize=figsize, layout="constrained")
        gs = fig.add_gridspec(2, 2, height_ratios=[3, 2])
        axes = [fig.add_subplot(gs[0, 0]), fig.add_subplot(gs[0, 1]), fig.add_subplot(gs[1, :])]
    else:
        fig, axes = _axes(ax, 3, figsize)
    _sens_axes(axes[0], w, ls.So, ls.To, "o")
    axes[0].set_title("plant output")
    _sens_axes(axes[1], w, ls.Si, ls.Ti, "i")
    axes[1].set_title("plant input")
    tab = axes[2]
    tab.axis("off")
    rows = []
    for side, L in (("output", ls.Lo), ("input", ls.Li)):
        dm = disk_margins(L)
        for c, d in zip(loop_margins(L), dm.loop_at_a_time):
            rows.append([side, str(c.channel), f"[{_fmt(c.gain_margin[0])}, {_fmt(c.gain_margin[1])}]",
                         _fmt(c.phase_margin), _fmt(c.delay_margin), _fmt(d.alpha), _fmt(d.phase_margin)])
        rows.append([side, "all", "", "", "", _fmt(dm.multiloop.alpha), _fmt(dm.multiloop.phase_margin)])
    t = tab.table(cellText=rows, colLabels=["side", "channel", "gain margin", "PM [deg]", "delay margin",
                                            "disk α", "disk PM [deg]"], bbox=(0.0, 0.0, 1.0, 1.0))
    # in the axes' box (a table placed at its centre overflows onto the plots above when the loop
    # has several channels)
    t.auto_set_font_size(False)
    t.set_fontsize(8)
    fig.suptitle(title or f"Loop view (closed loop {'stable' if ls.stable else 'UNSTABLE'})")
    return fig
