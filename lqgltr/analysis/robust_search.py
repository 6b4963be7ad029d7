"""Worst-case parameter search on the box: destabilizing values found and verified.

For an uncertain system ``F_u(H, Delta)`` (:class:`lqgltr.uncertain.systems.USS`) the state
matrix at normalized values ``delta`` is ``A(delta) = A0 + Bw Delta (I - Dzw Delta)^{-1} Cz``.
Along a direction ``d`` (``||d||_inf = 1``) the *eigenvalue sweep* finds the first ``t`` at which
``A(t d)`` has a pole on the stability boundary (imaginary axis, or unit circle for ``dt > 0``):
the spectral abscissa is sampled on ``(0, t_max]`` and the first sign change bisected to
relative accuracy 1e-12. Every such ``t d`` is a destabilizing perturbation of size ``t``, so
``t`` is an upper bound of the robust stability margin (a lower bound of ``1/mu``) that holds
without any frequency grid; its pole gives the critical frequency. Directions are searched from
the box vertices (all of them up to 8 parameters, a seeded sample beyond), then the best few are
refined by Nelder-Mead on the direction (a local search on the box; Skogestad & Postlethwaite
2005, sec. 8.11 on worst-case search, and MATLAB ``robstab``'s "destabilizing perturbation").
"""

from __future__ import annotations

import functools
import itertools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import minimize

from lqgltr.uncertain.lft import expand
from lqgltr.uncertain.systems import USS, as_system

__all__ = ["Pieces", "pieces", "worst_direction"]

#: Bisection stops at this relative width of the crossing bracket.
T_RTOL = 1e-12
#: ``det(I - Dzw Delta)`` is 1 at the nominal point; along a path from it, a value below this
#: means the LFT lost well-posedness (a pole through infinity): counted as a boundary crossing.
DET_MIN = 1e-10
#: Most vertices enumerated exactly (2**8); beyond, a seeded sample of this many.
MAX_VERTICES = 256


@dataclass(frozen=True)
class Pieces:
    """The partitions of ``H`` (inputs ``[w; u]``, outputs ``[z; y]``) and the names of ``Delta``."""

    A: np.ndarray
    Bw: np.ndarray
    Bu: np.ndarray
    Cz: np.ndarray
    Cy: np.ndarray
    Dzw: np.ndarray
    Dzu: np.ndarray
    Dyw: np.ndarray
    Dyu: np.ndarray
    names: tuple[str, ...]
    rows: np.ndarray  # index of the name of each row of Delta
    dt: float | None
    usys: USS

    @property
    def q(self) -> int:
        return self.rows.size

    @property
    def reps(self) -> tuple[int, ...]:
        """Repetitions of each parameter, in the order of the rows of ``Delta``."""
        return tuple(int(np.sum(self.rows == i)) for i in range(len(self.names)))

    def diag(self, d: np.ndarray) -> np.ndarray:
        return np.asarray(d, dtype=float)[self.rows]

    def state_matrix(self, d: np.ndarray) -> np.ndarray | None:
        """``A(delta)``; ``None`` when ``I - Dzw Delta`` is singular (a pole at infinity)."""
        if self.q == 0:
            return self.A
        dd = self.diag(d)
        E = np.eye(self.q) - self.Dzw * dd[None, :]
        try:
            X = np.linalg.solve(E, self.Cz)
        except np.linalg.LinAlgError:
            return None
        if not np.all(np.isfinite(X)) or (self.Dzw.any() and np.linalg.det(E) <= DET_MIN):
            return None
        return self.A + (self.Bw * dd[None, :]) @ X

    def abscissa(self, d: np.ndarray) -> float:
        """Largest ``Re(lambda)`` (``|lambda| - 1`` for ``dt``); ``inf`` when ill-posed."""
        Ad = self.state_matrix(d)
        if Ad is None:
            return math.inf
        if Ad.size == 0:
            return -math.inf
        lam = np.linalg.eigvals(Ad)
        return float(np.max(np.abs(lam)) - 1.0) if self.dt else float(np.max(lam.real))

    def abscissas(self, ds: np.ndarray) -> np.ndarray:
        """:meth:`abscissa` of a stack ``(k, names)`` of values, batched (one eig call)."""
        ds = np.atleast_2d(np.asarray(ds, dtype=float))
        k = ds.shape[0]
        if self.q == 0:
            return np.full(k, self.abscissa(np.zeros(0)))
        dd = ds[:, self.rows]  # (k, q)
        E = self._eye - self.Dzw * dd[:, None, :]
        try:
            X = np.linalg.solve(E, self.Cz)  # Cz (q, n) broadcasts over the stack
        except np.linalg.LinAlgError:
            return np.array([self.abscissa(d) for d in ds])
        Ak = self.A + (self.Bw * dd[:, None, :]) @ X
        ok = np.isfinite(Ak).all(axis=(1, 2))
        if ok.all():
            lam = np.linalg.eigvals(Ak)
            out = np.abs(lam).max(axis=1) - 1.0 if self.dt else lam.real.max(axis=1)
        else:
            out = np.full(k, math.inf)
            if ok.any():
                lam = np.linalg.eigvals(Ak[ok])
                out[ok] = np.abs(lam).max(axis=1) - 1.0 if self.dt else lam.real.max(axis=1)
        if self._feedthrough:
            out[np.linalg.det(E) <= DET_MIN] = math.inf
        return out

    @functools.cached_property
    def _eye(self) -> np.ndarray:
        return np.eye(self.q)

    @functools.cached_property
    def _feedthrough(self) -> bool:
        """``Dzw`` nonzero: the LFT can lose well-posedness (checked by ``det(I - Dzw Delta)``)."""
        return bool(self.Dzw.any())

    def boundary_pole(self, d: np.ndarray) -> complex:
        """The pole of ``A(delta)`` closest to the boundary (largest abscissa)."""
        Ad = self.state_matrix(d)
        if Ad is None:
            return complex(math.inf)
        lam = np.linalg.eigvals(Ad)
        i = int(np.argmax(np.abs(lam) if self.dt else lam.real))
        return complex(lam[i])

    def frequency(self, lam: complex) -> float:
        """Frequency [rad/s] of a boundary pole (``|angle| / dt`` in discrete time)."""
        if not np.isfinite(lam):
            return math.inf
        return abs(math.atan2(lam.imag, lam.real)) / self.dt if self.dt else abs(lam.imag)

    def values(self, d: np.ndarray) -> dict[str, float]:
        """Actual parameter values at normalized ``d`` (name order of :attr:`names`)."""
        el = self.usys.uncertainties
        return {n: float(el[n].value(float(x))) for n, x in zip(self.names, d)}


def pieces(usys: Any, name: str = "usys") -> Pieces:
    """Split an uncertain system's LFT (a certain system gives ``q = 0``); anything but a USS or
    a python-control system with states raises :class:`~lqgltr.errors.InputError` naming ``name``."""
    usys = as_system(usys, name)
    *H, blocks = usys.lft_matrices
    q = sum(r for _, r in blocks)
    A, B, C, D = (np.asarray(X, dtype=float) for X in H)
    n = A.shape[0]
    B, C = B.reshape(n, -1), C.reshape(-1, n)
    names = tuple(n_ for n_, _ in blocks)
    rows = np.array([names.index(x) for x in expand(blocks)], dtype=int)
    return Pieces(A, B[:, :q], B[:, q:], C[:q], C[q:], D[:q, :q], D[:q, q:], D[q:, :q], D[q:, q:],
                  names, rows, usys.dt, usys)


#: Most matrix entries (matrices x states^2) of one batched scan of :func:`first_hits`.
SCAN_ENTRIES = 2_000_000


def first_hits(P: Pieces, ds: np.ndarray, t_max: float, samples: int) -> tuple[np.ndarray, np.ndarray]:
    """The sampled scan of :func:`crossing` for every direction of a stack ``(k, names)`` at once:
    ``ts = t_max (1..samples) / samples`` and per direction the index of the first ``ts`` at or
    beyond the boundary (``samples`` where none is). Batched in chunks of :data:`SCAN_ENTRIES`;
    every matrix is evaluated as :func:`crossing` evaluates it (same rows, same arithmetic)."""
    ts = t_max * np.arange(1, samples + 1) / samples
    ds = np.atleast_2d(np.asarray(ds, dtype=float))
    per = max(1, SCAN_ENTRIES // max(1, samples * max(P.A.shape[0], P.q) ** 2))
    first = np.full(ds.shape[0], samples, dtype=int)
    for i0 in range(0, ds.shape[0], per):
        chunk = ds[i0:i0 + per]
        a = P.abscissas((ts[None, :, None] * chunk[:, None, :]).reshape(-1, ds.shape[1]))
        hit = a.reshape(chunk.shape[0], samples) >= 0.0
        first[i0:i0 + per] = np.where(hit.any(axis=1), np.argmax(hit, axis=1), samples)
    return ts, first


def bisect_crossing(P: Pieces, d: np.ndarray, lo: float, hi: float, rtol: float = T_RTOL) -> float:
    """The bracket ``(lo, hi]`` of a boundary crossing along ``d`` (``A(lo d)`` inside, ``A(hi d)``
    on or beyond) shrunk by batched 8-point sections (the first point beyond each time) to relative
    width ``rtol``; returns the upper end."""
    while hi - lo > rtol * hi:
        tt = lo + (hi - lo) * np.arange(1, 9) / 9.0
        a = P.abscissas(tt[:, None] * d[None, :])
        hit = np.flatnonzero(a >= 0.0)
        if hit.size:
            j = int(hit[0])
            lo, hi = (float(tt[j - 1]) if j else lo), float(tt[j])
        else:
            lo = float(tt[-1])
    return hi


def crossing(P: Pieces, d: np.ndarray, t_max: float, samples: int = 24, rtol: float = T_RTOL) -> float:
    """Smallest ``t`` in ``(0, t_max]`` with ``A(t d)`` on or beyond the boundary (``inf`` if none
    on the samples), the bracket then shrunk by batched 8-point sections to relative ``rtol``."""
    ts = t_max * np.arange(1, samples + 1) / samples
    a = P.abscissas(ts[:, None] * d[None, :])
    hit = np.flatnonzero(a >= 0.0)
    if hit.size == 0:
        return math.inf
    i = int(hit[0])
    return bisect_crossing(P, d, (float(ts[i - 1]) if i else 0.0), float(ts[i]), rtol)


def _best_starts(P: Pieces, starts: list[np.ndarray], t_max: float, count: int, samples: int = 16,
                 rtol: float = 1e-4) -> list[tuple[float, np.ndarray]]:
    """The ``count`` smallest :func:`crossing` values of the starts (ascending; ties in start
    order), without bisecting the others.

    One batched scan (:func:`first_hits`) gives each start's first sampled index ``i`` beyond
    the boundary; its crossing value then lies in ``(ts[i-1], ts[i]]``. Every start of a larger
    index ``j > i`` has a value above ``ts[j-1] >= ts[i]``: strictly larger. So bisecting whole
    index groups in increasing order until ``count`` values are known gives exactly the first
    ``count`` entries of the sorted list of all values (the stable sort keeps ties in start
    order, and ties occur within a group only)."""
    ts, first = first_hits(P, np.array(starts), t_max, samples)
    out: list[tuple[float, np.ndarray]] = []
    for i in np.unique(first[first < samples]):
        if len(out) >= count:
            break
        lo, hi = (float(ts[i - 1]) if i else 0.0), float(ts[i])
        out += [(bisect_crossing(P, starts[k], lo, hi, rtol), starts[k]) for k in np.flatnonzero(first == i)]
    out.sort(key=lambda x: x[0])
    return out[:count]


def _unit(x: np.ndarray) -> np.ndarray:
    x = np.clip(np.asarray(x, dtype=float), -1.0, 1.0)
    m = float(np.max(np.abs(x)))
    return x / m if m > 0 else np.ones_like(x)


def _starts(m: int, seed: int = 0) -> list[np.ndarray]:
    if m <= 8:
        vs = [np.array(v, dtype=float) for v in itertools.product((-1.0, 1.0), repeat=m)]
    else:
        rng = np.random.default_rng(seed)
        vs = [rng.choice([-1.0, 1.0], size=m) for _ in range(MAX_VERTICES)]
    axes = [s * np.eye(m)[i] for i in range(m) for s in (-1.0, 1.0)]
    return vs + axes


def worst_direction(P: Pieces, t_max: float, refine: int = 2, maxiter: int = 150) -> tuple[float, np.ndarray]:
    """Smallest destabilizing size ``t*`` and direction ``d*`` (``inf`` when none is found within
    ``t_max``): vertex/axis starts, then Nelder-Mead on the direction from the ``refine`` best."""
    m = len(P.names)
    # the best starts of the sorted crossing values of every start (the others are not bisected)
    scored = _best_starts(P, _starts(m), t_max, max(1, refine if m <= 4 else 1))
    best_t, best_d = math.inf, np.ones(m)
    for t0, d0 in scored:
        if not math.isfinite(t0):
            continue
        cap = min(t_max, 1.5 * t0)

        def obj(x: np.ndarray, cap: float = cap) -> float:
            t = crossing(P, _unit(x), cap, samples=4, rtol=1e-5)
            return t if math.isfinite(t) else 2.0 * cap

        res = minimize(obj, d0, method="Nelder-Mead",
                       options={"maxiter": min(maxiter, 15 * m + 20), "xatol": 1e-5, "fatol": 1e-6 * t0})
        for cand in (_unit(res.x), d0):
            t = crossing(P, cand, min(t_max, 1.5 * t0))
            if t < best_t:
                best_t, best_d = t, cand
    return best_t, best_d
