"""Worst-case disk margins over a parameter box (MATLAB ``wcdiskmargin(P, C)``).

The loop ``u = -K y`` around an uncertain plant is broken at the plant input (``L = K P``) or
output (``L = P K``). A disk perturbation ``f = (1 + a delta_c)/(1 - b delta_c)`` per channel
(``a = (1 - sigma)/2``, ``b = (1 + sigma)/2``, ``sigma`` the skew) keeps the loop stable for all
``|delta_c| < alpha`` iff ``alpha mu(M) < 1`` at every frequency, ``M = S + (sigma - 1)/2 I``,
``S = (I + L)^{-1}`` (Seiler, Packard & Gahinet, "An introduction to disk margins", IEEE CSM
40(5), 2020, eq. (12) and the MIMO section; :mod:`lqgltr.analysis.diskmargin`). With the
plant uncertain, ``M`` is an uncertain system ``F_u(H, Delta_r)`` and the worst-case disk margin
over the box is the largest ``alpha`` with

    mu_{[Delta_r real, delta_c complex]}(H(jw) diag(I, alpha I)) < 1   for all w,

a skewed mixed-mu problem (Skogestad & Postlethwaite 2005, sec. 8.10.3) bounded by AB13MD
(:mod:`lqgltr.analysis.robust_mu`): ``lower`` is the bisected ``alpha`` (guaranteed, up to the
grid), ``upper`` the exact disk margin (:func:`lqgltr.analysis.diskmargin.disk_margins`) of the
worst plant found by a local search on the box (which therefore lies inside the box).
Loop-at-a-time perturbs one channel (the others closed); multiloop all at once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import minimize

from lqgltr.analysis.diskmargin import disk_gain_phase, disk_margins
from lqgltr.analysis.mu import _mu_upper_peak
from lqgltr.analysis.robust import RobStabResult, robstab
from lqgltr.analysis.robust_dg import Scaling, dg_alpha
from lqgltr.analysis.robust_mu import (
    Structure,
    balanced_upper,
    freq_grid,
    mu_upper_scaled,
    round_out,
)
from lqgltr.analysis.robust_search import Pieces, pieces
from lqgltr.errors import InputError
from lqgltr.lti import FreqResponse, SystemData
from lqgltr.uncertain.systems import USS, as_system, as_uss, feedback

__all__ = ["WCDiskMargin", "WCDiskMargins", "WCDiskMarginsIO", "wcdiskmargin"]


@dataclass(frozen=True)
class WCDiskMargin:
    """Bounds on one worst-case disk margin.

    Attributes
    ----------
    lower, upper : float
        ``lower <= worst-case alpha <= upper``; ``upper`` is the disk margin of the plant at
        ``worst``.
    gain_margin : tuple of float
        Disk-based gain interval of ``lower`` (guaranteed over the box).
    phase_margin : float
        Disk-based phase margin [deg] of ``lower``.
    critical_frequency : float
        Where the margin of the worst plant is attained [rad/s].
    worst : dict of str to float
        Parameter values of the worst plant found.
    channel : int or None
        The perturbed channel (``None``: multiloop).
    """

    lower: float
    upper: float
    gain_margin: tuple[float, float]
    phase_margin: float
    critical_frequency: float
    worst: dict[str, float]
    channel: int | None


@dataclass(frozen=True)
class WCDiskMargins:
    """Worst-case margins at one loop-breaking point."""

    loop_at_a_time: tuple[WCDiskMargin, ...]
    multiloop: WCDiskMargin


@dataclass(frozen=True)
class WCDiskMarginsIO:
    """``input`` (``L = K P``) and ``output`` (``L = P K``) worst-case margins (``None`` when not
    asked for)."""

    input: WCDiskMargins | None
    output: WCDiskMargins | None
    skew: float


#: Relative width at which the bisection of one frequency's alpha stops.
ALPHA_RTOL = 1e-6


def _alpha_bound(Hw: np.ndarray, q: int, chans: list[int], alpha0: float, reps: tuple[int, ...] = (),
                 screening: bool = True) -> float:
    """Largest ``alpha <= alpha0`` with ``mu(H diag(I, alpha I)) < 1`` on every grid matrix.

    Per frequency, ``alpha`` is bisected with AB13MD (:func:`mu_upper_scaled`). With
    ``screening``: a frequency is skipped when the balanced complex-mu bound (a mixed-mu upper
    bound, :func:`lqgltr.analysis.robust_mu.balanced_upper`) or a D-G scaling known from another frequency
    (:func:`lqgltr.analysis.robust_dg.dg_alpha`) already certifies the current ``alpha`` there;
    the frequencies left are taken in decreasing order of that complex bound (the likely worst
    first, so ``alpha`` falls early and certifies more of the rest); and inside a bisection
    every AB13MD scaling raises the certified end to its own ``dg_alpha`` (a jump, not a halving).
    Every skipped or raised value is a certificate, so the result is a valid lower bound like the
    reference path's (``screening=False``: bisection at every frequency), to within
    :data:`ALPHA_RTOL`.
    """
    idx = list(range(q)) + [q + c for c in chans]
    s = Structure(q, len(chans), 0, reps)
    Ms = Hw[:, idx][:, :, idx]
    if not np.all(np.isfinite(Ms)):
        return 0.0
    col = np.ones(q + len(chans))

    def at(M: np.ndarray, alpha: float) -> np.ndarray:
        col[q:] = alpha
        return M * col[None, :] if M.ndim == 2 else M * col[None, None, :]

    best = float(alpha0)
    known: list[Scaling] = []

    def certified(M: np.ndarray) -> float:
        return max([float(dg_alpha(M[None], S, q)[0]) for S in known], default=0.0)

    def one(M: np.ndarray, best: float) -> float:
        lo, hi = (min(certified(M), best) if screening else 0.0), best
        if lo >= hi:
            return best
        v, S = mu_upper_scaled(at(M, best), s, 1.0)
        if v < 1.0:
            if screening and S is not None:
                known.append(S)
            return best
        while hi - lo > ALPHA_RTOL * max(hi, 1e-12):
            mid = 0.5 * (lo + hi)
            v, S = mu_upper_scaled(at(M, mid), s, 1.0)
            if v < 1.0:
                lo = mid
            else:
                hi = mid
            if screening and S is not None:
                known.append(S)
                lo = max(lo, min(float(dg_alpha(M[None], S, q)[0]), hi))
        return lo

    if not screening:
        for M in Ms:
            best = one(M, best)
            if best <= 0.0:
                return 0.0
        return best
    # Each row's balanced bound depends on alpha only, and its certified alpha on the scaling
    # only (both are evaluated row by row): they are kept, and computed again only for a new
    # alpha or a new scaling.
    open_ = np.ones(Ms.shape[0], dtype=bool)
    cu, cu_alpha = np.full(Ms.shape[0], -math.inf), math.nan
    cert, ncert = np.full(Ms.shape[0], -math.inf), 0  # best certified alpha of the first ncert scalings
    while np.any(open_):
        if best != cu_alpha:
            cu = np.full(Ms.shape[0], -math.inf)
            cu[open_] = balanced_upper(at(Ms[open_], best), s)
            cu_alpha = best
        else:
            cu[~open_] = -math.inf
        open_ &= cu >= 1.0  # the complex bound certifies alpha there
        for S in known[ncert:]:
            if np.any(open_):
                sel = np.flatnonzero(open_)
                cert[sel] = np.maximum(cert[sel], dg_alpha(Ms[sel], S, q))
        ncert = len(known)
        open_ &= ~(cert >= best)  # a known scaling certifies alpha there
        if not np.any(open_):
            break
        i = int(np.argmax(np.where(open_, cu, -math.inf)))
        open_[i] = False
        best = min(best, one(Ms[i], best))
        if best <= 0.0:
            return 0.0
    return best


def _witness_alpha(P: Pieces, d: np.ndarray, w: np.ndarray, chans: list[int]) -> float:
    """Disk margin of ``M(delta)`` on the grid: ``1/max|M_ii|`` or ``1/max mu_complex``."""
    if P.abscissa(d) >= 0.0:  # the closed loop at delta is already unstable
        return 0.0
    Mw = FreqResponse(*P.usys.matrices_at(P.values(d)), P.dt)(w)
    sub = Mw[:, chans][:, :, chans]
    if len(chans) == 1:
        peak = float(np.max(np.abs(sub[:, 0, 0])))
    else:
        peak = _mu_upper_peak(sub)  # max of the optimized complex-mu curve
    return 1.0 / peak if peak > 0 else math.inf


def _search(P: Pieces, w: np.ndarray, chans: list[int]) -> np.ndarray:
    """Box point minimizing the grid disk margin: vertices and centre, then Nelder-Mead."""
    m = len(P.names)
    if m == 0:  # a certain plant: the worst case is the nominal
        return np.zeros(0)
    if m <= 6:
        starts = [np.array(v) for v in np.array(np.meshgrid(*[[-1.0, 1.0]] * m, indexing="ij")).reshape(m, -1).T]
    else:
        rng = np.random.default_rng(0)
        starts = [rng.choice([-1.0, 1.0], size=m) for _ in range(64)]
    starts.append(np.zeros(m))
    scored = sorted(((_witness_alpha(P, d, w, chans), i) for i, d in enumerate(starts)))
    d0 = starts[scored[0][1]]
    res = minimize(lambda x: _witness_alpha(P, np.clip(x, -1, 1), w, chans), d0, method="Nelder-Mead",
                   options={"maxiter": 40 * m + 40, "xatol": 1e-5, "fatol": 1e-9})
    d1 = np.clip(res.x, -1, 1)
    return d1 if float(res.fun) <= scored[0][0] else d0


def _side(P_unc: USS, K: Any, side: str, skew: float, omega: Any, loop_at_a_time: bool = True,
          rs: RobStabResult | None = None, screening: bool = True) -> WCDiskMargins:
    L = as_uss(K, "K", P_unc.dt) * P_unc if side == "input" else P_unc * as_uss(K, "K", P_unc.dt)
    m = L.noutputs
    Msys = feedback(np.eye(m), L) + (skew - 1.0) / 2.0 * np.eye(m)
    P = pieces(Msys)
    if rs is None:
        rs = robstab(Msys, omega=omega, screening=screening)
    w = freq_grid(P.A, P.dt) if omega is None else np.asarray(omega, dtype=float)
    H = FreqResponse(P.A, np.hstack([P.Bw, P.Bu]), np.vstack([P.Cz, P.Cy]),
                     np.block([[P.Dzw, P.Dzu], [P.Dyw, P.Dyu]]), P.dt)
    Hw = H(w)

    cache: dict[tuple, Any] = {}

    def one(chans: list[int], channel: int | None) -> WCDiskMargin:
        if rs.upper <= 1.0:  # a plant in the box is unstable in closed loop
            return WCDiskMargin(0.0, 0.0, disk_gain_phase(0.0, skew)[:2], 0.0, rs.critical_frequency,
                                rs.destabilizing, channel)
        d = _search(P, w, chans)
        worst = P.values(d)
        key = tuple(sorted(worst.items()))
        if key not in cache:  # the exact margins of the worst loop (SPG20 via disk_margins)
            cache[key] = disk_margins(SystemData(*L.matrices_at(worst), L.dt), skew=skew)
        res = cache[key]
        margin = res.loop_at_a_time[channel] if channel is not None else res.multiloop
        upper = float(margin.alpha)
        lower = (round_out(_alpha_bound(Hw, P.q, chans, upper, P.reps, screening), 6, up=False)
                 if rs.lower > 1.0 else 0.0)
        gmin, gmax, pm = disk_gain_phase(lower, skew)
        return WCDiskMargin(lower, upper, (gmin, gmax), pm, float(margin.frequency), worst, channel)

    loops = tuple(one([i], i) for i in range(m)) if loop_at_a_time or m == 1 else ()
    if m == 1:  # one channel: the multiloop margin is the loop margin
        l0 = loops[0]
        multi = WCDiskMargin(l0.lower, l0.upper, l0.gain_margin, l0.phase_margin, l0.critical_frequency,
                             l0.worst, None)
        loops = loops if loop_at_a_time else ()
    else:
        multi = one(list(range(m)), None)
    return WCDiskMargins(loops, multi)


def wcdiskmargin(P_unc: Any, K: Any, *, side: str = "both", skew: float = 0.0, omega: Any = None,
                 loop_at_a_time: bool = True, stability: RobStabResult | None = None,
                 screening: bool = True) -> WCDiskMarginsIO:
    """Worst-case disk margins of the loop ``u = -K y`` over the plant's parameter box.

    MATLAB ``[wcDMi, wcDMo] = wcdiskmargin(P, C)``: loop-at-a-time and multiloop, at the plant
    input and output.

    Parameters
    ----------
    P_unc : USS
        Uncertain plant (``p`` outputs, ``m`` inputs).
    K : control.StateSpace or USS
        Compensator (``m`` outputs, ``p`` inputs), negative feedback.
    side : {"both", "input", "output"}
    skew : float
        Disk skew ``sigma`` (0: balanced, as MATLAB's default).
    omega : array_like, optional
        Frequency grid for the mu bound (default from the nominal closed-loop poles).
    loop_at_a_time : bool
        Also the margin of each channel alone (default True); ``False`` computes the multiloop
        margin only (``WCDiskMargins.loop_at_a_time`` is then empty).
    stability : RobStabResult, optional
        :func:`lqgltr.robstab` of the closed loop ``feedback(P_unc, K)``, when already computed:
        its verdict is reused (the disk-margin system ``(I + L)^-1`` has the same closed-loop
        poles at every parameter value) instead of a second robust stability analysis.
    screening : bool
        Skip AB13MD where a cheaper certificate suffices (``docs/robust.md``, "Speed"); ``False``
        is the reference path.

    Returns
    -------
    WCDiskMarginsIO
    """
    if side not in ("both", "input", "output"):
        raise InputError("side", f"must be 'both', 'input' or 'output', got {side!r}")
    if not isinstance(skew, (int, float)) or isinstance(skew, bool) or not math.isfinite(skew):
        raise InputError("skew", f"must be a finite number, got {skew!r}")
    for name, flag in (("loop_at_a_time", loop_at_a_time), ("screening", screening)):
        if not isinstance(flag, bool):
            raise InputError(name, f"must be True or False, got {flag!r}")
    if stability is not None and not isinstance(stability, RobStabResult):
        raise InputError("stability", f"expected a RobStabResult (lqgltr.robstab), got {type(stability).__name__}")
    Pu = as_system(P_unc, "P_unc")
    Ku = as_uss(K, "K", Pu.dt)
    if (Ku.noutputs, Ku.ninputs) != (Pu.ninputs, Pu.noutputs) and (Ku.noutputs, Ku.ninputs) != (1, 1):
        raise InputError("K", f"must have {Pu.ninputs} outputs and {Pu.noutputs} inputs (P_unc's inputs "
                              f"and outputs), got {Ku.noutputs} and {Ku.ninputs}")
    kw = {"loop_at_a_time": loop_at_a_time, "rs": stability, "screening": screening}
    inp = _side(Pu, K, "input", float(skew), omega, **kw) if side in ("both", "input") else None
    out = _side(Pu, K, "output", float(skew), omega, **kw) if side in ("both", "output") else None
    return WCDiskMarginsIO(inp, out, float(skew))
