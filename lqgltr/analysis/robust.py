"""Robust stability margin and worst-case gain over a parameter box (MATLAB ``robstab``, ``wcgain``).

Margins are in normalized units (MATLAB semantics): a margin ``r`` means stability for every
parameter with normalized value ``|delta| < r``; ``r = 1`` is the declared box, ``r > 1`` robust
stability over the box. For ``F_u(H, Delta)`` with ``M(s) = Dzw + Cz (sI - A0)^{-1} Bw`` the
margin is ``1 / sup_w mu_Delta(M(jw))`` (with ``M(inf) = Dzw`` for well-posedness) when the
nominal system is stable (Zhou, Doyle & Glover 1996, Theorem 11.8; Skogestad & Postlethwaite
2005, sec. 8.5):

* ``lower``: ``1 / max`` of the mixed-mu upper bound (:mod:`lqgltr.analysis.robust_mu`), over a
  grid, its refined peaks and the witness frequencies;
* ``upper``: ``||delta*||_inf`` of a destabilizing perturbation found by the eigenvalue sweep and
  local search of :mod:`lqgltr.analysis.robust_search`, and *verified*: the pole of the system at
  ``delta*`` closest to the boundary is on it within :data:`VERIFY_TOL`.

The true margin lies in ``[lower, upper]`` (up to the frequency coverage of the grid for
``lower``, see the module docstring of :mod:`lqgltr.analysis.robust_mu`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import minimize

from lqgltr.analysis.robust_dg import Scaling, dg_bound, polish
from lqgltr.analysis.robust_mu import (
    Structure,
    cheap_upper,
    freq_grid,
    mu_upper,
    mu_upper_scaled,
    refine_peaks,
    refine_screened,
    round_out,
    screen,
)
from lqgltr.analysis.robust_search import Pieces, pieces, worst_direction
from lqgltr.analysis.sigma import check_omega, peak_gain
from lqgltr.errors import InputError
from lqgltr.lti import FreqResponse

__all__ = ["RobStabResult", "WCGainResult", "robstab", "wcgain"]

#: A verified destabilizing pole satisfies ``|Re lambda| <= VERIFY_TOL * max(1, |lambda|)``
#: (``| |lambda| - 1 | <= VERIFY_TOL`` in discrete time).
VERIFY_TOL = 1e-7


@dataclass(frozen=True)
class RobStabResult:
    """Robust stability margin bounds (MATLAB ``robstab``'s ``stabmarg``).

    Attributes
    ----------
    lower, upper : float
        Bounds on the margin in normalized units (1 = the declared box). ``upper`` is
        ``inf`` when no destabilizing perturbation was found.
    critical_frequency : float
        Frequency [rad/s] of the boundary pole at ``destabilizing`` (``inf``: through infinity).
    destabilizing : dict of str to float
        Actual parameter values of the smallest destabilizing perturbation found.
    verified : bool
        The system at ``destabilizing`` has a pole on the boundary within ``tolerance``.
    boundary_pole : complex
        That pole.
    tolerance : float
        :data:`VERIFY_TOL`.
    nominal_stable : bool
    omega, mu_upper : ndarray
        Frequencies and the mixed-mu upper bound there (the curve behind ``lower``).
    """

    lower: float
    upper: float
    critical_frequency: float
    destabilizing: dict[str, float]
    verified: bool
    boundary_pole: complex = complex(math.nan)
    tolerance: float = VERIFY_TOL
    nominal_stable: bool = True
    omega: np.ndarray = field(default_factory=lambda: np.zeros(0))
    mu_upper: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def gap(self) -> float:
        """``upper / lower`` (1 when the bounds meet)."""
        return self.upper / self.lower if self.lower > 0 else math.inf


@dataclass(frozen=True)
class WCGainResult:
    """Worst-case peak gain over the declared box (MATLAB ``wcgain``'s ``wcg``).

    Attributes
    ----------
    lower, upper : float
        Bounds on ``max over the box of ||G(delta)||_inf``; ``lower`` is the exact peak gain of the
        system at ``worst``.
    critical_frequency : float
        Frequency [rad/s] of that peak.
    worst : dict of str to float
        Actual parameter values of the worst case found.
    """

    lower: float
    upper: float
    critical_frequency: float
    worst: dict[str, float]


def _on_boundary(P: Pieces, lam: complex, delta: np.ndarray) -> bool:
    """The verification of a destabilizing point: its boundary pole within :data:`VERIFY_TOL`;
    a pole through infinity (the LFT loses well-posedness) when ``det(I - Dzw Delta)`` is 0
    within :data:`VERIFY_TOL` (it is 1 at the nominal point)."""
    if not np.isfinite(lam):
        E = np.eye(P.q) - P.Dzw * P.diag(delta)[None, :]
        return bool(P.q) and abs(float(np.linalg.det(E))) <= VERIFY_TOL
    if P.dt:
        return abs(abs(lam) - 1.0) <= VERIFY_TOL
    return abs(lam.real) <= VERIFY_TOL * max(1.0, abs(lam))


#: Relative gap between the bounds above which robstab polishes the peak with full-block scalings.
POLISH_GAP = 1e-3
#: Most peak points polished.
POLISH_POINTS = 4


def _polished(f: FreqResponse, s: Structure, P: Pieces, w: np.ndarray, mu: np.ndarray,
              known: list[Scaling]) -> np.ndarray:
    """The bound lowered at its largest points by full-block D-G scalings
    (:func:`lqgltr.analysis.robust_dg.polish`), started from the best known scaling there, until
    the largest point is one already polished (at most :data:`POLISH_POINTS`)."""
    mu = mu.copy()
    done = np.zeros(mu.size, dtype=bool)
    for _ in range(POLISH_POINTS):
        i = int(np.argmax(mu))
        if done[i] or not math.isfinite(mu[i]) or not known:
            break
        M = f(np.array([w[i]]))[0]
        S0 = min(known, key=lambda S: float(dg_bound(M[None], S)[0]))
        v, S1 = polish(M, P.rows, S0)
        mu[i], done[i] = min(mu[i], v), True
        known.append(S1)
    return mu


def _grid(P: Pieces, omega: Any, extra: list[float]) -> np.ndarray:
    if omega is None:
        return freq_grid(P.A, P.dt, extra=extra)
    w = check_omega(omega, P.dt)
    return np.unique(np.concatenate([w, [w_ for w_ in extra if math.isfinite(w_)]]))


def robstab(usys: Any, *, omega: Any = None, screening: bool = True) -> RobStabResult:
    """Robust stability margin of an uncertain system, MATLAB ``[stabmarg, wcu] = robstab(usys)``.

    Parameters
    ----------
    usys : USS or control.StateSpace
        Usually a closed loop (``lqgltr.feedback(P_unc * K, 1)``), continuous or discrete.
    omega : array_like, optional
        Frequencies [rad/s] for the mu upper bound (default from the nominal poles); the witness
        frequencies and refined peaks are always added.
    screening : bool
        Skip AB13MD wherever a D-G scaling borrowed from another frequency already certifies a
        bound below the peak (:func:`lqgltr.analysis.robust_mu.screen`; the same ``lower``, see
        ``docs/robust.md``, "Speed"), and refine the peaks on a screened local grid. ``False``:
        the reference path (AB13MD at every point above the cheap complex-mu bound,
        golden-section refinement).

    Returns
    -------
    RobStabResult

    Examples
    --------
    >>> import lqgltr
    >>> a = lqgltr.ureal("a", -1.0, plusminus=0.5)
    >>> r = lqgltr.robstab(lqgltr.uss(a, 1.0, 1.0, 0.0))
    >>> round(r.lower, 6), round(r.upper, 6), r.destabilizing["a"] == 0.0, r.verified
    (2.0, 2.0, True, True)
    """
    if not isinstance(screening, bool):
        raise InputError("screening", f"must be True or False, got {screening!r}")
    P = pieces(usys)
    a0 = P.abscissa(np.zeros(len(P.names)))
    if a0 >= 0.0:
        lam = P.boundary_pole(np.zeros(len(P.names)))
        return RobStabResult(0.0, 0.0, P.frequency(lam), P.values(np.zeros(len(P.names))),
                             True, lam, VERIFY_TOL, False)
    if P.q == 0:
        return RobStabResult(math.inf, math.inf, math.nan, {}, False)
    s = Structure(P.q, reps=P.reps)
    f = FreqResponse(P.A, P.Bw, P.Cz, P.Dzw, P.dt)
    w0 = _grid(P, omega, [])
    # M(inf) = Dzw: its AB13MD bound is needed only if its cheap bound can exceed the peak
    mu_inf = float(cheap_upper(P.Dzw[None], s)[0]) if screening else mu_upper(P.Dzw, s)
    peak0 = max(float(cheap_upper(f(w0), s).max()), mu_inf)
    t_max = max(4.0, 4.0 / peak0) if peak0 > 0 else 64.0
    t_star, d_star = worst_direction(P, t_max)
    if math.isfinite(t_star):
        delta = t_star * d_star
        lam = P.boundary_pole(delta)
        wc = P.frequency(lam)
    else:
        delta, lam, wc = np.zeros(len(P.names)), complex(math.nan), math.nan
    # the witness frequency first: mu there is at least 1 / t_star (the crossing is there)
    extra = [wc] if math.isfinite(wc) else []
    seeds = [mu_upper_scaled(M, s) for M in f(np.array(extra))]
    floor = max([v for v, _ in seeds], default=0.0)
    if screening and mu_inf > floor:
        mu_inf = mu_upper(P.Dzw, s, floor)
    floor = max(floor, mu_inf)  # (a cheap bound at or below the floor leaves it unchanged)
    w = np.unique(np.concatenate([w0, extra]))
    npeaks = 2 if P.q <= 8 else 1
    if screening:
        # the witness frequencies' values are those of the seeds, AB13MD is not run there again
        # (a seed below the floor would be recomputed against it, and may then come out as the
        # plain matrix's bound: left to the screen)
        at = {int(np.searchsorted(w, x)): v for x, (v, _) in zip(extra, seeds) if v >= floor}
        mu, known = screen(f(w), s, floor, scalings=[S for _, S in seeds if S is not None], known_values=at)
        w, mu, known = refine_screened(f, s, w, mu, lambda G: G, P.dt, known, npeaks=npeaks)
        if math.isfinite(t_star) and max(float(mu.max()), mu_inf) * t_star > 1.0 + POLISH_GAP:
            mu = _polished(f, s, P, w, mu, known)
        # every point of the grid holds a valid bound (the witness frequencies are on it)
        floor = mu_inf
    else:
        mu, _ = screen(f(w), s, floor, borrow=False)
        w, mu = refine_peaks(f, s, w, mu, lambda G: G, P.dt, npeaks=npeaks)
    peak = max(float(mu.max()), floor)
    lower = round_out(1.0 / peak, 9, up=False) if peak > 0 else math.inf
    if not math.isfinite(t_star) and math.isfinite(lower) and 4.0 * lower > t_max:
        # the cheap bound set the search range too short: search again beyond the guarantee
        t_star, d_star = worst_direction(P, 4.0 * lower)
        if math.isfinite(t_star):
            delta = t_star * d_star
            lam = P.boundary_pole(delta)
            wc = P.frequency(lam)
            if math.isfinite(wc):  # the bound at the new witness frequency, as above
                mw = mu_upper(f(np.array([wc]))[0], s)
                w, mu = np.append(w, wc), np.append(mu, mw)
                o = np.argsort(w)
                w, mu = w[o], mu[o]
                lower = min(lower, round_out(1.0 / mw, 9, up=False)) if mw > 0 else lower
    if not math.isfinite(t_star):
        return RobStabResult(lower, math.inf, math.nan, {}, False, lam, VERIFY_TOL, True, w, mu)
    upper = float(np.max(np.abs(delta)))
    return RobStabResult(min(lower, upper), upper, wc, P.values(delta), _on_boundary(P, lam, delta), lam,
                         VERIFY_TOL, True, w, mu)


def _padded(G: np.ndarray, q: int, k: int, gamma: float) -> np.ndarray:
    """``[[M11, M12], [M21/gamma, M22/gamma]]`` with the performance part padded to ``k x k``."""
    n = G.shape[0]
    out = np.zeros((q + k, q + k), dtype=complex)
    out[:q, :q] = G[:q, :q]
    out[:q, q:q + G.shape[1] - q] = G[:q, q:]
    out[q:q + n - q, :q] = G[q:, :q] / gamma
    out[q:q + n - q, q:q + G.shape[1] - q] = G[q:, q:] / gamma
    return out


def _gain_grid(P: Pieces, d: np.ndarray, w: np.ndarray) -> float:
    """Largest singular value of ``G(delta)`` on the grid (the search objective)."""
    Gw = FreqResponse(*P.usys.matrices_at(P.values(d)), P.dt)(w)
    return float(np.max(np.linalg.svd(Gw, compute_uv=False)[:, 0]))


def wcgain(usys: Any, *, omega: Any = None) -> WCGainResult:
    """Worst-case peak gain over the declared box, MATLAB ``[wcg, wcu] = wcgain(usys)``.

    Parameters
    ----------
    usys : USS
        Uncertain system (stable at nominal).
    omega : array_like, optional
        Frequencies [rad/s] for the bounds (default from the nominal poles).

    Returns
    -------
    WCGainResult
        ``lower`` is the exact peak gain (:func:`lqgltr.analysis.sigma.peak_gain`) of the system at
        ``worst``; ``upper`` the skewed mixed-mu bound: the smallest ``gamma`` per frequency with
        ``mu([[M11, M12], [M21, M22] / gamma]) <= 1`` for the parameters and one full complex
        performance block (main loop theorem, Zhou, Doyle & Glover 1996, Theorem 11.9), maximized
        over frequency. When the box is not robustly stable both are ``inf`` (``worst``
        destabilizes).
    """
    P = pieces(usys)
    rs = robstab(P.usys, omega=omega)
    if rs.upper <= 1.0:
        return WCGainResult(math.inf, math.inf, rs.critical_frequency, rs.destabilizing)
    m = len(P.names)
    w = _grid(P, omega, [])
    cands = [np.zeros(m), *_vertices(m)]
    scored = sorted(((_gain_grid(P, d, w), i) for i, d in enumerate(cands)), reverse=True)
    best_g, best_d = -1.0, np.zeros(m)
    from_scipy = _local_max(P, [cands[i] for _, i in scored[:2]], w)
    for g, d in from_scipy:
        if g > best_g:
            best_g, best_d = g, d
    pk = peak_gain(P.usys.usubs(P.values(best_d)))
    lower, wpk = float(pk.value), float(pk.frequency)
    upper = math.inf
    if rs.lower > 1.0:
        H = FreqResponse(P.A, np.hstack([P.Bw, P.Bu]), np.vstack([P.Cz, P.Cy]),
                         np.block([[P.Dzw, P.Dzu], [P.Dyw, P.Dyu]]), P.dt)
        k = max(P.Bu.shape[1], P.Cy.shape[0])
        wg = np.unique(np.concatenate([w, [wpk] if math.isfinite(wpk) else []]))
        upper = max(lower, round_out(_perf_bound(H(wg), P.q, k, lower, P.reps), 6, up=True))
    return WCGainResult(lower, upper, wpk, P.values(best_d))


def _vertices(m: int) -> list[np.ndarray]:
    if m > 6:
        rng = np.random.default_rng(0)
        return [rng.choice([-1.0, 1.0], size=m) for _ in range(64)]
    grid = np.array(np.meshgrid(*[[-1.0, 1.0]] * m, indexing="ij")).reshape(m, -1).T
    return list(grid)


def _local_max(P: Pieces, starts: list[np.ndarray], w: np.ndarray) -> list[tuple[float, np.ndarray]]:
    """Nelder-Mead on the box (clipped) from each start; returns (grid gain, delta)."""
    out = []
    for d0 in starts:
        res = minimize(lambda x: -_gain_grid(P, np.clip(x, -1, 1), w), d0, method="Nelder-Mead",
                        options={"maxiter": 60 * len(d0) + 40, "xatol": 1e-5, "fatol": 1e-10})
        d = np.clip(res.x, -1, 1)
        out.append((-float(res.fun), d))
        out.append((_gain_grid(P, d0, w), d0))
    return out


def _perf_bound(Gw: np.ndarray, q: int, k: int, gamma0: float, reps: tuple[int, ...] = ()) -> float:
    """Largest over the stack of the smallest ``gamma`` with ``mu(padded(G, gamma)) <= 1``."""
    s = Structure(q, 0, k, reps)
    best = max(gamma0, 1e-12)
    for G in Gw:
        if not np.all(np.isfinite(G)):
            return math.inf
        if mu_upper(_padded(G, q, k, best), s) <= 1.0:
            continue
        lo, hi = best, 2.0 * best
        while mu_upper(_padded(G, q, k, hi), s) > 1.0:
            lo, hi = hi, 2.0 * hi
            if hi > 1e12:
                return math.inf
        while hi - lo > 1e-6 * hi:
            mid = 0.5 * (lo + hi)
            if mu_upper(_padded(G, q, k, mid), s) > 1.0:
                lo = mid
            else:
                hi = mid
        best = hi
    return best
