r"""Margins and sensitivities from frequency-response data, and loops with an input delay.

A :class:`control.FrequencyResponseData` (measured data, or a model with a time delay) carries
no poles, only the response :math:`L(j\omega_k)` on its grid. :func:`lqgltr.sigma`,
:func:`lqgltr.loop_margins`, :func:`lqgltr.disk_margins` and :func:`lqgltr.loopsens` accept one
and compute on that grid, as MATLAB's ``sigma``, ``allmargin``, ``diskmargin`` and ``loopsens``
do on an ``frd`` model:

* loop-at-a-time loops from the sensitivity, :math:`L_i = 1/S_{ii} - 1`, :math:`S = (I + L)^{-1}`
  (the identity of :func:`~lqgltr.analysis.margins.loop_at_a_time`);
* crossings between grid points located by linear interpolation in :math:`\log\omega` of
  :math:`\log|L_i|` and of the unwrapped phase (second-order accurate in the grid step);
* disk margins :math:`\alpha = 1/\max_k \mu(M(j\omega_k))` with the D-scaled upper bound of
  :func:`~lqgltr.analysis.mu.mu_bounds` (vectorized over the grid) (Seiler, Packard & Gahinet 2020).

Stability cannot be read from data: the nominal closed loop is taken as stable (``stable`` is
True), which the user must know, e.g. from the model the data replaces or a Nyquist plot.

:func:`lqgltr.analysis.delay.with_input_delay` forms ``L(s) e^{-s tau}`` (a delay at the loop's inputs): exactly as a
state-space system for a sampled loop whose delay is a whole number of samples, as
frequency-response data otherwise (Skogestad & Postlethwaite 2005, sec. 2.4.3: the delay margin
is the delay that destabilizes the loop).
"""

from __future__ import annotations

import math
from sys import modules as sys_modules
from typing import TYPE_CHECKING, Any

import numpy as np

from lqgltr._lazy import lazy_module
from lqgltr.analysis.mu import _mu_upper_batch
from lqgltr.errors import InputError
from lqgltr.lti import freqresp, sampled_ss_data

if TYPE_CHECKING:
    import control
else:  # loaded on first use: importing it costs about a second (docs/performance.md)
    control = lazy_module("control")

__all__ = ["frd_disk_margins", "frd_loop_margins", "frd_loopsens", "frd_response", "is_frd", "to_frd"]


def is_frd(sys: Any) -> bool:
    """True for a :class:`control.FrequencyResponseData`, without importing python-control (an
    object can be one only once python-control is loaded: :func:`lqgltr.lti.is_statespace`)."""
    ctl = sys_modules.get("control")
    return ctl is not None and isinstance(sys, ctl.FrequencyResponseData)


def frd_response(name: str, sys: Any, omega: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, float | None]:
    """``(omega, G, dt)`` with ``G[k] = sys(j omega_k)``, shape ``(len(omega), p, m)``.

    An FRD gives its own grid (``omega`` must then be None); any other system is evaluated on
    ``omega`` (the grid of the FRD it is combined with)."""
    if is_frd(sys):
        if omega is not None and not np.array_equal(np.asarray(omega, dtype=float), np.asarray(sys.omega)):
            raise InputError(name, "frequency-response data are given on their own grid; omega must be None")
        data = np.asarray(getattr(sys, "frdata", None) if hasattr(sys, "frdata") else sys.fresp)
        w = np.asarray(sys.omega, dtype=float)
        if not np.all(np.isfinite(data)):
            raise InputError(name, "contains NaN or inf")
        dt = None if sys.dt in (0, None) else float(sys.dt)
        return w, np.moveaxis(data, -1, 0).astype(complex), dt
    A, B, C, D, dt = sampled_ss_data(name, sys)
    if omega is None:
        raise InputError(name, "needs a frequency grid")
    return omega, freqresp(A, B, C, D, omega, dt), dt


def to_frd(G: np.ndarray, w: np.ndarray, dt: float | None) -> control.FrequencyResponseData:
    """Frequency-response data ``G[k] = G(j w_k)`` (shape ``(len(w), p, m)``) as an FRD."""
    return control.frd(np.moveaxis(G, 0, -1), w, **({} if dt is None else {"dt": dt}))


def _square_loop(name: str, L: Any) -> tuple[np.ndarray, np.ndarray, float | None]:
    w, G, dt = frd_response(name, L)
    p, m = G.shape[1:]
    if p != m or m == 0:
        raise InputError(name, f"a loop must be square, got {p} outputs x {m} inputs")
    return w, G, dt


def _sensitivity(G: np.ndarray) -> np.ndarray:
    m = G.shape[1]
    try:
        return np.linalg.inv(np.eye(m) + G)
    except np.linalg.LinAlgError:
        raise InputError("L", "I + L is singular at a grid frequency (a closed-loop pole on the axis)") from None


def _interp(w: np.ndarray, y: np.ndarray, k: int, t: float) -> float:
    return float(y[k] + t * (y[k + 1] - y[k]))


def _channel_margins(w: np.ndarray, Li: np.ndarray, channel: int, dt: float | None) -> dict[str, Any]:
    lw = np.log(np.maximum(w, 1e-300))
    mag = np.log(np.maximum(np.abs(Li), 1e-300))
    ph = np.unwrap(np.angle(Li))
    cands: list[tuple[float, float]] = []
    imn = np.imag(Li) / np.maximum(np.abs(Li), 1e-300)
    for k in np.flatnonzero(np.sign(imn[:-1]) * np.sign(imn[1:]) <= 0):
        if imn[k] == imn[k + 1]:
            continue
        t = imn[k] / (imn[k] - imn[k + 1])
        if np.real(Li[k] + t * (Li[k + 1] - Li[k])) >= 0:
            continue
        cands.append((math.exp(-_interp(w, mag, k, t)), math.exp(_interp(w, lw, k, t)) if w[k] > 0 else float(w[k + 1] * t)))
    up = sorted(c for c in cands if c[0] > 1.0)
    lo = sorted((c for c in cands if c[0] < 1.0), reverse=True)
    upper, w_up = up[0] if up else (math.inf, math.nan)
    lower, w_lo = lo[0] if lo else (0.0, math.nan)
    pm, wpm, dm = math.inf, math.nan, math.inf
    gains = []
    for k in np.flatnonzero(np.sign(mag[:-1]) * np.sign(mag[1:]) <= 0):
        if mag[k] == mag[k + 1] or w[k] <= 0:
            continue
        t = mag[k] / (mag[k] - mag[k + 1])
        wc = math.exp(_interp(w, lw, k, t))
        phi = math.remainder(_interp(w, ph, k, t) + math.pi, 2 * math.pi)  # angle(-L) in (-pi, pi]
        tau = (phi if phi > 0 else phi + 2 * math.pi) / wc
        if dt is not None:
            tau /= dt
        if abs(math.degrees(phi)) < abs(pm):
            pm, wpm = math.degrees(phi), wc
        dm = min(dm, tau)
        gains.append((math.degrees(phi), wc, tau))
    return dict(channel=channel, gain_margin=(float(lower), float(upper)), gm_frequency=(float(w_lo), float(w_up)),
                phase_margin=float(pm), pm_frequency=float(wpm), delay_margin=float(dm), stable=True,
                phase_crossovers=tuple(sorted((float(a), float(b)) for a, b in cands)), gain_crossovers=tuple(gains),
                dt=dt)


def frd_loop_margins(L: Any) -> list[dict[str, Any]]:
    """Loop-at-a-time classical margins of frequency-response data (see the module docstring),
    as the fields of one :class:`~lqgltr.analysis.margins.LoopMargin` per channel."""
    w, G, dt = _square_loop("L", L)
    S = _sensitivity(G)
    m = G.shape[1]
    return [_channel_margins(w, 1.0 / S[:, i, i] - 1.0, i, dt) for i in range(m)]


def _disk(alpha_curve: np.ndarray, w: np.ndarray, skew: float, channel: int | None, mk: Any) -> Any:
    k = int(np.argmin(alpha_curve))
    return mk(float(alpha_curve[k]), skew, float(w[k]), channel, float(alpha_curve[k]))


def frd_disk_margins(L: Any, skew: float, mk: Any, result: Any) -> Any:
    """Disk margins of frequency-response data on its grid (``M = S + (skew - 1)/2 I``).

    ``mk(alpha, skew, frequency, channel, alpha_upper)`` builds one
    :class:`~lqgltr.analysis.diskmargin.DiskMargin` and ``result`` is
    :class:`~lqgltr.analysis.diskmargin.DiskMarginResult` (passed in by ``disk_margins``,
    which sits above this module)."""
    w, G, _ = _square_loop("L", L)
    m = G.shape[1]
    M = _sensitivity(G) - 0.5 * (1.0 - skew) * np.eye(m)
    alpha_loops = 1.0 / np.maximum(np.abs(np.diagonal(M, axis1=1, axis2=2)), 1e-300)
    loops = tuple(_disk(alpha_loops[:, i], w, skew, i, mk) for i in range(m))
    mu = alpha_loops[:, 0] ** -1 if m == 1 else _mu_upper_batch(M)[0]
    alpha_multi = 1.0 / np.maximum(mu, 1e-300)
    return result(loops, _disk(alpha_multi, w, skew, None, mk), skew, True, w, alpha_loops, alpha_multi)


def _peak(G: np.ndarray, w: np.ndarray) -> tuple[float, float]:
    s = np.linalg.svd(G, compute_uv=False)[:, 0]
    k = int(np.argmax(s))
    return float(s[k]), float(w[k])


def frd_loopsens(P: Any, K: Any) -> dict[str, Any]:
    """The fields of :class:`~lqgltr.analysis.loopsens.LoopSens` as frequency-response data
    on the grid of the FRD argument (``P`` or ``K``; both FRD must share the grid); the peaks
    as ``(value, frequency)`` of the grid maxima."""
    grid = P if is_frd(P) else K
    w = np.asarray(grid.omega, dtype=float)
    wP, Gp, dtP = frd_response("P", P, None if is_frd(P) else w)
    wK, Gk, dtK = frd_response("K", K, None if is_frd(K) else w)
    if not np.array_equal(wP, wK):
        raise InputError("K", "frequency-response data of P and K must share one grid")
    if (dtP or None) != (dtK or None):
        raise InputError("K", f"has dt={dtK} but P has dt={dtP}")
    p, m = Gp.shape[1:]
    if Gk.shape[1:] != (m, p):
        raise InputError("K", f"must have {m} outputs x {p} inputs to close the loop around P, "
                              f"got {Gk.shape[1]}x{Gk.shape[2]}")
    Li, Lo = Gk @ Gp, Gp @ Gk
    Si, So = _sensitivity(Li), _sensitivity(Lo)
    Ti, To = np.eye(m) - Si, np.eye(p) - So
    PSi, CSo = Gp @ Si, Gk @ So
    out: dict[str, Any] = {}
    for name, G in (("Li", Li), ("Si", Si), ("Ti", Ti), ("Lo", Lo), ("So", So), ("To", To), ("PSi", PSi), ("CSo", CSo)):
        out[name] = to_frd(G, w, dtP)
        if name not in ("Li", "Lo"):
            out[f"{name}_peak"] = _peak(G, w)
    out.update(stable=True, poles=np.zeros(0, dtype=complex), dt=dtP)
    return out


def frd_disk_margins_pc(P: Any, K: Any, skew: float, mk: Any, result: Any, io: Any) -> Any:
    """``disk_margins(P, C)`` when ``P`` or ``C`` is frequency-response data: input, output and
    simultaneous margins on the grid (``M = [[S_i, -S_i C], [P S_i, S_o]] - a I``); ``io`` is
    :class:`~lqgltr.analysis.diskmargin.DiskMarginsIO` (see :func:`frd_disk_margins`)."""
    f = frd_loopsens(P, K)
    w = np.asarray(f["Si"].omega, dtype=float)
    inp, out = frd_disk_margins(f["Li"], skew, mk, result), frd_disk_margins(f["Lo"], skew, mk, result)
    Si, So = (np.moveaxis(np.asarray(f[k].frdata), -1, 0) for k in ("Si", "So"))
    PSi = np.moveaxis(np.asarray(f["PSi"].frdata), -1, 0)
    _, Gk, _ = frd_response("C (compensator)", K, None if is_frd(K) else w)
    m, p = Si.shape[1], So.shape[1]
    a = 0.5 * (1.0 - skew)
    M = np.block([[Si, -Si @ Gk], [PSi, So]]) - a * np.eye(m + p)
    alpha_sim = 1.0 / np.maximum(_mu_upper_batch(M)[0], 1e-300)
    return io(inp, out, _disk(alpha_sim, w, skew, None, mk), skew, True, w, alpha_sim)
