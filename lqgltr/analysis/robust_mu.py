"""Mixed real/complex mu upper bounds over frequency for the robust analyses.

The upper bound at one frequency is SLICOT's AB13MD (through slycot): the D-G scaling bound of
Fan, Tits & Doyle, "Robustness in the presence of mixed parametric uncertainty and unmodeled
dynamics", IEEE TAC 36(1), 1991 (Zhou, Doyle & Glover 1996, sec. 11.4; Skogestad &
Postlethwaite 2005, sec. 8.10). AB13MD takes real blocks of size one only, so a parameter
repeated ``r`` times is bounded as ``r`` independent real scalars: the bound stays valid
(a repeated scalar is one member of that larger set) and may be conservative, which the lower
bounds of :mod:`lqgltr.analysis.robust_search` expose as the reported gap. A single real scalar
is exact (``|m|`` when ``m`` is real, else 0). Complex scalar (disk) and full complex
(performance) blocks are passed to AB13MD as such.

Real-parameter mu is discontinuous in frequency (Packard & Pandey, "Continuity properties of
the real/complex structured singular value", IEEE TAC 38(3), 1993): its peak can be a spike
between grid points. The analyses evaluate the bound on a grid, refine the largest local maxima
(on a screened local grid, :func:`refine_screened`; golden-section steps on the reference path,
:func:`refine_peaks`), and always add the frequencies at which the verified worst-case
perturbation puts a pole on the stability boundary (the eigenvalue sweep of
:mod:`lqgltr.analysis.robust_search`), where the true mu attains at least the lower bound.

AB13MD is expensive (0.05 to 0.2 s for an 11x11 matrix, seconds on some): :func:`screen` runs it
only where no cheaper valid bound (the complex-mu bound, or a D-G scaling borrowed from another
frequency, :mod:`lqgltr.analysis.robust_dg`) already puts the point below the peak found.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from slycot import ab13md

from lqgltr.analysis.mu import _mu_upper_screened, _osborne_bound
from lqgltr.analysis.robust_dg import Scaling, congruence, dg_bound, from_ab13md
from lqgltr.lti import FreqResponse, default_grid, discrete_grid

__all__ = [
    "Structure",
    "balanced_upper",
    "freq_grid",
    "mu_upper",
    "mu_upper_curve",
    "mu_upper_scaled",
    "refine_peaks",
    "refine_screened",
    "round_out",
    "screen",
    "screened_upper",
]

def ab13md_budget(q: int) -> int:
    """Most AB13MD evaluations of one frequency sweep (its cost grows like ``q^3``); the other
    points keep the cheap bound, which is valid."""
    return int(min(60, max(10, 3000 // max(q, 1) ** 2)))


@dataclass(frozen=True)
class Structure:
    """A block structure: ``nreal`` real scalars, then complex scalars, then one full block.

    Attributes
    ----------
    nreal : int
        Real scalar channels (every repetition of every parameter).
    ncomplex : int
        Complex scalar channels (disk perturbations).
    full : int
        Size of one square full complex block (performance channel), 0 for none.
    reps : tuple of int
        How the real channels group into repeated scalars ``delta_i I_{r_i}`` (sums to
        ``nreal``; empty: all independent).
    """

    nreal: int
    ncomplex: int = 0
    full: int = 0
    reps: tuple[int, ...] = ()

    @property
    def size(self) -> int:
        return self.nreal + self.ncomplex + self.full

    def slycot(self) -> tuple[np.ndarray, np.ndarray]:
        nblock = [1] * (self.nreal + self.ncomplex) + ([self.full] if self.full else [])
        itype = [1] * self.nreal + [2] * (self.ncomplex + (1 if self.full else 0))
        return np.array(nblock, dtype=int), np.array(itype, dtype=int)


def _ab13md(M: np.ndarray, s: Structure) -> tuple[float, Scaling | None]:
    """AB13MD's bound and its D-G scaling (:mod:`lqgltr.analysis.robust_dg`), or ``sigma_max``
    (the scaling ``D = I, G = 0``) when that is smaller or AB13MD fails."""
    nblock, itype = s.slycot()
    try:
        bound, d, g, _ = ab13md(M, nblock, itype)
        bound, S = float(bound), from_ab13md(d, g)
    except Exception:  # noqa: BLE001 - slycot raises its own arithmetic errors
        bound, S = math.inf, None  # a failed scaling search; sigma_max below is always a bound
    smax = float(np.linalg.svd(M, compute_uv=False)[0])
    if smax < bound or S is None:
        n = M.shape[0]
        return min(bound, smax), Scaling(np.eye(n, dtype=complex), np.zeros((n, n), dtype=complex))
    return bound, S


def _decoupled(M: np.ndarray, s: Structure) -> np.ndarray | None:
    """``T`` block diagonal (the decoupled matrix is ``T M T^-1``): per repeated block the inverse eigenvector matrix
    of its diagonal block of ``M`` (identity elsewhere); ``None`` if ill-conditioned.

    ``T`` commutes with every ``delta_i I_{r_i}``, so ``det(I - M Delta) = det(I - T M T^-1
    Delta)``: the repeated-scalar mu is unchanged, while AB13MD (which sees the repetitions as
    independent reals) is given a matrix whose blocks are diagonal, where that relaxation is
    exact for one parameter (``mu = max |real eigenvalue|``).
    """
    n = M.shape[0]
    T = np.eye(n, dtype=complex)
    i = 0
    for r in s.reps:
        if r > 1:
            _, V = np.linalg.eig(M[i:i + r, i:i + r])
            if not np.all(np.isfinite(V)) or np.linalg.cond(V) > 1e8:
                return None
            T[i:i + r, i:i + r] = np.linalg.inv(V)
        i += r
    if i == 0 or np.allclose(T, np.eye(n)):
        return None
    return T


def mu_upper(M: np.ndarray, s: Structure, target: float = -math.inf) -> float:
    """Mixed-mu upper bound of one complex matrix: AB13MD, also on the block-decoupled matrix
    when parameters repeat (:func:`_decoupled`; the smaller bound holds); exact for one real
    scalar. With a finite ``target`` (the caller only needs to know whether the bound is at or
    below it) AB13MD runs on the plain matrix first and the decoupled one only when that bound
    exceeds ``target``."""
    return mu_upper_scaled(M, s, target)[0]


def mu_upper_scaled(M: np.ndarray, s: Structure, target: float = -math.inf) -> tuple[float, Scaling | None]:
    """:func:`mu_upper` and the D-G scaling that certifies it for ``M`` (``None`` for the exact
    one-real-scalar and zero cases), to be borrowed at other matrices (:func:`screen`)."""
    M = np.asarray(M, dtype=complex)
    if s.size == 0:
        return 0.0, None
    if s.size == 1 and s.nreal == 1:
        m = complex(M[0, 0])
        return (abs(m.real) if abs(m.imag) <= 1e-12 * max(abs(m), 1e-300) else 0.0), None
    if not np.all(np.isfinite(M)):
        return math.inf, None
    if np.max(np.abs(M)) == 0.0:
        return 0.0, None
    T = _decoupled(M, s) if any(r > 1 for r in s.reps) else None
    if T is None:
        return _ab13md(M, s)
    if math.isfinite(target):  # a decision: the plain matrix first (AB13MD can take seconds on
        b2, S2 = _ab13md(M, s)  # a decoupled one), the decoupled one only if it cannot decide
        if b2 <= target:
            return b2, S2
    bound, S = _ab13md(T @ M @ np.linalg.inv(T), s)
    S = None if S is None else congruence(S, T)
    if bound <= target:
        return bound, S
    if not math.isfinite(target):
        b2, S2 = _ab13md(M, s)
    return (bound, S) if bound <= b2 else (b2, S2)


def mu_upper_curve(stack: np.ndarray, s: Structure) -> np.ndarray:
    """:func:`mu_upper` of every matrix of a (k, q, q) stack."""
    return np.array([mu_upper(M, s) for M in stack])


def cheap_upper(stack: np.ndarray, s: Structure, optimize: bool = True) -> np.ndarray:
    """A valid, vectorized upper bound of the mixed mu of every matrix of a stack: the D-scaled
    bound for complex scalars (:mod:`lqgltr.analysis.mu`; a real scalar is a special complex
    one) when there is no full block, else ``sigma_max``. ``optimize=False``: ``sigma_max`` of the
    Osborne-balanced matrix only (one D scaling, :func:`lqgltr.analysis.mu._osborne_bound`),
    cheaper and larger."""
    if stack.shape[0] == 0:
        return np.zeros(0)
    finite = np.all(np.isfinite(stack), axis=(1, 2))
    out = np.full(stack.shape[0], math.inf)
    if s.full or s.size == 1:
        out[finite] = np.linalg.svd(stack[finite], compute_uv=False)[:, 0]
    elif np.any(finite):
        out[finite] = _mu_upper_screened(stack[finite])[0] if optimize else _osborne_bound(stack[finite])
    return out


def balanced_upper(stack: np.ndarray, s: Structure) -> np.ndarray:
    """:func:`cheap_upper` without the optimization: the start of :func:`screen`, whose borrowed
    D-G certificates then do the tightening."""
    return cheap_upper(stack, s, optimize=False)


def screened_upper(stack: np.ndarray, s: Structure, floor: float = 0.0,
                   budget: int | None = None) -> np.ndarray:
    """The bounds of :func:`screen` (borrowing scalings)."""
    return screen(stack, s, floor, budget)[0]


def screen(stack: np.ndarray, s: Structure, floor: float = 0.0, budget: int | None = None,
           scalings: Sequence[Scaling] = (), borrow: bool = True,
           known_values: Mapping[int, float] | None = None) -> tuple[np.ndarray, list[Scaling]]:
    """Upper bounds of every matrix of a stack whose maximum equals that of the AB13MD curve.

    Every point starts at a valid vectorized bound: with ``borrow`` :func:`balanced_upper` and the
    certificate of every D-G scaling known (``scalings``, then each AB13MD result's own:
    :func:`lqgltr.analysis.robust_dg.dg_bound`, one batched eigenvalue per scaling). AB13MD then
    runs at the open point of largest bound, as long as that bound exceeds the largest AB13MD
    value found (or ``floor``, a value the maximum is known to reach); each run's scaling lowers
    the bounds of all open points at once. A point whose bound lies at or below that value cannot
    hold the peak (its true mu is below its bound), so the maximum of the result is the maximum
    of the AB13MD curve (without ``borrow``: the same algorithm on the optimized complex-mu bound
    :func:`cheap_upper` alone, the reference path). At most ``budget`` AB13MD runs; points left keep their valid, possibly
    conservative, bound. ``known_values``: index -> the :func:`mu_upper_scaled` value already
    computed for that matrix (its scaling among ``scalings``), taken as is instead of running
    AB13MD there again. Returns ``(bounds, scalings)`` (the given ones and the new ones).
    """
    res = balanced_upper(stack, s) if borrow else cheap_upper(stack, s)
    k = res.size
    known = list(scalings)
    if borrow:
        for S in known:
            res = np.minimum(res, dg_bound(stack, S))
    budget = ab13md_budget(s.size) if budget is None else budget
    best = floor
    done = np.zeros(k, dtype=bool)
    for i, v in (known_values or {}).items():
        res[i] = min(res[i], v)
        done[i] = True
        best = max(best, res[i])
    while budget > 0:
        cand = np.where(~done & (res > best), res, -math.inf)
        i = int(np.argmax(cand)) if k else 0
        if not k or cand[i] == -math.inf:
            break
        v, S = mu_upper_scaled(stack[i], s, best)
        res[i] = min(res[i], v)
        done[i] = True
        best = max(best, res[i])
        budget -= 1
        if borrow and S is not None:
            known.append(S)
            open_ = np.flatnonzero(~done & (res > best))
            if open_.size:
                res[open_] = np.minimum(res[open_], dg_bound(stack[open_], S))
    return res, known


def round_out(x: float, digits: int, up: bool) -> float:
    """``x`` rounded outward (``up``: towards +inf) to ``digits`` significant digits.

    A bisected bound is only as accurate as its stopping width; rounding it outward to that
    accuracy keeps it a valid bound and makes it independent of the last-bit differences of
    the BLAS/LAPACK kernel (same numbers on every CPU).
    """
    if not math.isfinite(x) or x == 0.0:
        return x
    e = math.floor(math.log10(abs(x))) - digits + 1
    q = x / 10.0**e
    return (math.ceil(q) if up else math.floor(q)) * 10.0**e


def freq_grid(A: np.ndarray, dt: float | None, num: int = 60, extra: Sequence[float] = ()) -> np.ndarray:
    """Frequencies for the bound: the project's pole-based grid (:mod:`lqgltr.lti`), thinned to
    ``num`` points plus 0 (and Nyquist for ``dt``) and the ``extra`` frequencies."""
    poles = np.linalg.eigvals(A) if A.size else np.zeros(0)
    g = discrete_grid(poles, None, dt, num=num) if dt else default_grid(poles, None, num=num)
    if g.size > num:
        g = g[np.unique(np.linspace(0, g.size - 1, num).round().astype(int))]
    pts = [0.0, *g, *[float(w) for w in extra if math.isfinite(w)]]
    if dt:
        pts = [w for w in pts if w <= math.pi / dt] + [math.pi / dt]
    return np.unique(np.asarray(pts, dtype=float))


def _peaks(mu: np.ndarray, npeaks: int) -> list[int]:
    order = np.argsort(-mu)
    return [int(i) for i in order
            if (i == 0 or mu[i] >= mu[i - 1]) and (i == mu.size - 1 or mu[i] >= mu[i + 1])][:npeaks]


def _bracket(w: np.ndarray, i: int, dt: float | None) -> tuple[float, float]:
    top = math.pi / dt if dt else math.inf
    a = w[i - 1] if i > 0 else w[i]
    b = w[i + 1] if i < w.size - 1 else min(w[i] * 2.0, top)
    return float(a), float(b)


def refine_screened(f: FreqResponse, s: Structure, w: np.ndarray, mu: np.ndarray, transform,
                    dt: float | None, scalings: Sequence[Scaling] = (), npeaks: int = 2, points: int = 12,
                    levels: int = 2) -> tuple[np.ndarray, np.ndarray, list[Scaling]]:
    """Local refinement of the ``npeaks`` largest local maxima of a sampled bound by screening.

    Per level, ``points`` equally spaced frequencies inside the bracket of each peak (its grid
    neighbours) are bounded by :func:`screen` with the peak so far as its floor: AB13MD runs only
    where a borrowed certificate cannot already put the point below the peak. Two levels resolve
    a peak to about ``2 / (points + 1)^2`` of its bracket (golden-section refinement, which needs
    AB13MD at every step, does ``0.618^8``). Returns the grid, values and scalings, extended.
    """
    ws, ms, known = np.asarray(w, dtype=float), np.asarray(mu, dtype=float), list(scalings)
    for _ in range(levels):
        new = []
        for i in _peaks(ms, npeaks):
            a, b = _bracket(ws, i, dt)
            if not (math.isfinite(a) and math.isfinite(b)) or b <= a:
                continue
            new.extend(np.linspace(a, b, points + 2)[1:-1])
        x = np.setdiff1d(np.unique(np.asarray(new, dtype=float)), ws)
        if x.size == 0:
            break
        v, known = screen(transform(f(x)), s, float(ms.max()), scalings=known)
        ws, ms = np.concatenate([ws, x]), np.concatenate([ms, v])
        o = np.argsort(ws)
        ws, ms = ws[o], ms[o]
    return ws, ms, known


def refine_peaks(f: FreqResponse, s: Structure, w: np.ndarray, mu: np.ndarray, transform,
                 dt: float | None, npeaks: int = 2, steps: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """Golden-section refinement of the ``npeaks`` largest local maxima of a sampled bound
    (AB13MD at every step: the reference path of :func:`refine_screened`).

    ``transform`` maps a (k, ., .) frequency response to the matrices whose bound is taken.
    Returns the grid and values with the refined points added.
    """
    peaks = _peaks(mu, npeaks)
    ws, ms = list(w), list(mu)
    g = (math.sqrt(5.0) - 1.0) / 2.0

    def val(x: float) -> float:
        v = mu_upper(transform(f(np.array([x])))[0], s)
        ws.append(x)
        ms.append(v)
        return v

    for i in peaks:
        a, b = _bracket(w, i, dt)
        if not (math.isfinite(a) and math.isfinite(b)) or b <= a:
            continue
        c, d = b - g * (b - a), a + g * (b - a)
        fc, fd = val(c), val(d)
        for _ in range(steps):
            if fc >= fd:
                b, d, fd = d, c, fc
                c = b - g * (b - a)
                fc = val(c)
            else:
                a, c, fc = c, d, fd
                d = a + g * (b - a)
                fd = val(d)
    o = np.argsort(ws)
    return np.asarray(ws)[o], np.asarray(ms)[o]
