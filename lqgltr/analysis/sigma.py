"""Singular-value frequency responses and refined peak gains (H-infinity norms).

``sigma`` follows MATLAB's ``sigma(sys, w, type)`` conventions (types ``L``, ``inv(L)``, ``I+L``,
``I+inv(L)``). ``peak_gain`` computes ``sup_w sigma_max(G(jw))`` to a relative tolerance with the
two-step algorithm of Bruinsma & Steinbuch, "A fast algorithm to compute the H-infinity norm of a
transfer function matrix", Systems & Control Letters 14 (1990) 287-293: a grid gives a lower
bound, then the imaginary eigenvalues of a Hamiltonian matrix give the frequency intervals where
``sigma_max > gamma`` until none is left.

Discrete-time systems (``dt > 0``) are evaluated at ``z = exp(j w dt)``, ``0 <= w <= pi/dt``;
their peak gain is the peak of the Tustin equivalent (:func:`lqgltr.lti.tustin_equivalent`),
which has the same values on the unit circle, with the frequency mapped back.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg as sla

from lqgltr._lazy import lazy_module
from lqgltr._validate import frequencies
from lqgltr.analysis.frd import frd_response, is_frd
from lqgltr.errors import InputError
from lqgltr.lti import (
    FreqResponse,
    default_grid,
    discrete_grid,
    freqresp,
    from_tustin_frequency,
    nyquist,
    sampled_ss_data,
    to_tustin_frequency,
    tustin_equivalent,
)

#: scipy.optimize is loaded by the first search that needs it: importing it costs 0.2 s, and
#: ``lqgltr simulate`` designs without one (docs/performance.md).
optimize = lazy_module("scipy.optimize")

__all__ = ["SIGMA_KINDS", "PeakGain", "peak_gain", "sigma"]

SIGMA_KINDS = ("L", "inv(L)", "I+L", "I+inv(L)")


@dataclass(frozen=True)
class PeakGain:
    """Peak of ``sigma_max(G(jw))`` over ``w >= 0`` (the H-infinity norm for stable ``G``).

    Attributes
    ----------
    value : float
        Peak gain (``inf`` if ``G`` has a pole on the imaginary axis that is not cancelled).
    frequency : float
        Frequency [rad/s] where the peak is attained (``inf`` when it is attained as w -> inf).
    """

    value: float
    frequency: float


def invariant_zeros(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray) -> np.ndarray:
    """Finite invariant zeros of a square system: generalized eigenvalues of the Rosenbrock pencil.

    Used only to place frequency grids (Emami-Naeini & Van Dooren, Automatica 18(4), 1982, give the
    rigorous staircase reduction; here only the finite eigenvalues of ``[[A, B], [C, D]] - s
    [[I, 0], [0, 0]]`` are needed). Non-square systems return no zeros.
    """
    n = A.shape[0]
    p, m = D.shape
    if n == 0 or p != m:
        return np.zeros(0, dtype=complex)
    M = np.block([[A, B], [C, D]])
    N = np.zeros_like(M)
    N[:n, :n] = np.eye(n)
    try:
        ev = sla.eigvals(M, N)
    except (np.linalg.LinAlgError, ValueError):
        return np.zeros(0, dtype=complex)
    ev = ev[np.isfinite(ev)]
    return ev[np.abs(ev) < 1e12]


def system_grid(
    A: np.ndarray,
    B: np.ndarray,
    C: np.ndarray,
    D: np.ndarray,
    num: int = 600,
    dt: float | None = None,
) -> np.ndarray:
    """Default frequency grid from poles and (square-system) zeros, see :func:`default_grid`
    (:func:`lqgltr.lti.discrete_grid`, up to Nyquist, for ``dt > 0``)."""
    poles = np.linalg.eigvals(A) if A.size else np.zeros(0)
    if dt:
        return discrete_grid(poles, invariant_zeros(A, B, C, D), dt, num=num)
    return default_grid(poles, invariant_zeros(A, B, C, D), num=num)


def check_omega(omega: Any, dt: float | None = None) -> np.ndarray:
    """Validate a user frequency grid: finite, non-negative, at most
    :data:`lqgltr._validate.MAX_FREQUENCIES` values (and ``<= pi/dt`` for a discrete system),
    sorted ascending copy."""
    w = frequencies("omega", omega)  # finite, >= 0, 1 to MAX_FREQUENCIES values
    if dt and np.any(w > nyquist(dt) * (1 + 1e-12)):
        raise InputError(
            "omega",
            f"frequencies of a discrete system must be <= the Nyquist frequency pi/dt = "
            f"{nyquist(dt):.6g} rad/s, got {w.max():.6g}",
        )
    return np.sort(w)


def sigma(sys: Any, omega: Any = None, kind: str = "L") -> tuple[np.ndarray, np.ndarray]:
    """Singular values of a frequency response, as MATLAB ``sigma(sys, w, type)``.

    Parameters
    ----------
    sys : StateSpace, TransferFunction, FrequencyResponseData or (A, B, C[, D])
        System ``L(s)`` or, with ``sys.dt > 0``, ``L(z)`` evaluated at ``z = exp(j w dt)``;
        must be square for every ``kind`` but ``"L"``. Frequency-response data are
        decomposed on their own grid (:mod:`lqgltr.analysis.frd`).
    omega : array_like, optional
        Frequencies [rad/s] (at most ``pi/dt`` for a discrete system). Default: a log grid two
        decades beyond the poles and zeros, dense near lightly damped modes
        (:func:`lqgltr.lti.default_grid`), ending at Nyquist for a discrete system.
    kind : {"L", "inv(L)", "I+L", "I+inv(L)"}
        Which matrix to decompose at each frequency (MATLAB types 0, 1, 2, 3).

    Returns
    -------
    sv : ndarray, shape (len(omega), min(p, m))
        Singular values, descending along axis 1. Frequencies at a pole of the decomposed matrix
        give ``inf``.
    omega : ndarray
        The frequencies used.

    Notes
    -----
    ``sigma(inv(L)) = 1 / sigma(L)`` is computed without inverting. ``I + inv(L)`` is decomposed as
    ``L^{-1} (I + L)`` by a batched linear solve. All frequencies are evaluated at once
    (Skogestad & Postlethwaite 2005, sec. 3.3, for the interpretation of these plots).
    """
    if kind not in SIGMA_KINDS:
        raise InputError("kind", f"must be one of {SIGMA_KINDS}, got {kind!r}")
    if is_frd(sys):  # measured data: on their own grid (lqgltr.analysis.frd)
        if omega is not None:
            raise InputError("omega", "frequency-response data are evaluated on their own grid")
        w, G, _ = frd_response("sys", sys)
        if kind != "L" and G.shape[1] != G.shape[2]:
            raise InputError("sys", f"kind={kind!r} needs a square system, got {G.shape[1]} outputs x {G.shape[2]} inputs")
        return _svals(G, kind), w
    A, B, C, D, dt = sampled_ss_data("sys", sys)
    p, m = D.shape
    if kind != "L" and p != m:
        raise InputError("sys", f"kind={kind!r} needs a square system, got {p} outputs x {m} inputs")
    w = system_grid(A, B, C, D, dt=dt) if omega is None else check_omega(omega, dt)
    G = freqresp(A, B, C, D, w, dt)
    sv = _svals(G, kind)
    return sv, w


def _svals(G: np.ndarray, kind: str) -> np.ndarray:
    """Singular values of ``G``, ``inv(G)``, ``I+G`` or ``I+inv(G)`` for a stack (k, p, m)."""
    k, p, _ = G.shape
    bad = ~np.all(np.isfinite(G), axis=(1, 2))
    Gs = np.where(bad[:, None, None], 0.0, G)
    eye = np.eye(p)[None]
    if kind == "L":
        sv = np.linalg.svd(Gs, compute_uv=False)
        sv[bad] = np.inf
    elif kind == "inv(L)":
        with np.errstate(divide="ignore"):
            sv = 1.0 / np.linalg.svd(Gs, compute_uv=False)[:, ::-1]
        sv[bad] = 0.0
    elif kind == "I+L":
        sv = np.linalg.svd(eye + Gs, compute_uv=False)
        sv[bad] = np.inf
    else:  # I + inv(L) = inv(L) (I + L)
        sv = np.full((k, p), np.inf)
        ok = ~bad
        if np.any(ok):
            s_min = np.linalg.svd(Gs[ok], compute_uv=False)[:, -1]
            reg = s_min > 1e-300
            idx = np.flatnonzero(ok)[reg]
            X = np.linalg.solve(Gs[idx], eye + Gs[idx])
            sv[idx] = np.linalg.svd(X, compute_uv=False)
        sv[bad] = 1.0
    return sv


def _smax(F: FreqResponse, w: np.ndarray) -> np.ndarray:
    G = F(np.atleast_1d(w))
    out = np.full(G.shape[0], np.inf)
    fin = np.all(np.isfinite(G), axis=(1, 2))
    if np.any(fin):
        out[fin] = np.linalg.svd(G[fin], compute_uv=False)[:, 0]
    return out


def peak_gain(sys: Any, omega: Any = None, rtol: float = 1e-9) -> PeakGain:
    """Peak gain ``sup_{w>=0} sigma_max(G(jw))`` and where it occurs, refined (not a grid max).

    Parameters
    ----------
    sys : StateSpace, TransferFunction or (A, B, C[, D])
        Continuous- or discrete-time system (``0 <= w <= pi/dt``). Need not be stable (then this
        is the peak of the frequency response, as MATLAB ``getPeakGain``); poles on the
        imaginary axis (unit circle) give ``inf``.
    omega : array_like, optional
        Initial grid for the lower bound (default from poles and zeros).
    rtol : float
        Relative accuracy of the peak value.

    Returns
    -------
    PeakGain

    Notes
    -----
    Bruinsma & Steinbuch (1990): for ``gamma`` not a singular value of ``D``, ``gamma`` is a
    singular value of ``G(jw)`` iff ``jw`` is an eigenvalue of the Hamiltonian

    ``H = [[A - B R^-1 D^T C, -gamma B R^-1 B^T], [gamma C^T S^-1 C, -A^T + C^T D R^-1 B^T]]``

    with ``R = D^T D - gamma^2 I``, ``S = D D^T - gamma^2 I``. Iterating ``gamma`` at the midpoints
    of the intervals between imaginary eigenvalues converges quadratically. The final frequency
    is polished by a bounded scalar maximization. A discrete system is solved on its Tustin
    equivalent (same values on the unit circle; the frequency is mapped back, ``inf`` -> Nyquist).
    """
    A, B, C, D, dt = sampled_ss_data("sys", sys)
    try:
        ok = 0 < rtol < 1
    except TypeError:
        ok = False
    if not ok:
        raise InputError("rtol", f"must be in (0, 1), got {rtol!r}")
    w0 = None if omega is None else check_omega(omega, dt)
    if not dt:
        return _peak(A, B, C, D, w0, rtol)
    try:
        Ac, Bc, Cc, Dc = tustin_equivalent(A, B, C, D, dt, "sys")
    except InputError:  # a pole at z = -1: unbounded at Nyquist unless it cancels
        g = np.linalg.svd(freqresp(A, B, C, D, np.array([nyquist(dt) * (1 - 1e-9)]), dt)[0],
                          compute_uv=False)
        if g.size and g[0] > 1e8:
            return PeakGain(np.inf, nyquist(dt))
        raise
    if w0 is not None:
        w0 = to_tustin_frequency(w0, dt)
        w0 = w0[np.isfinite(w0)]
        w0 = w0 if w0.size else None
    pk = _peak(Ac, Bc, Cc, Dc, w0, rtol)
    return PeakGain(pk.value, float(from_tustin_frequency(pk.frequency, dt)))


def _peak(
    A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, omega: np.ndarray | None,
    rtol: float,
) -> PeakGain:
    """:func:`peak_gain` of validated continuous-time data."""
    n = A.shape[0]
    p, m = D.shape
    if p == 0 or m == 0:
        return PeakGain(0.0, 0.0)
    d_norm = float(np.linalg.norm(D, 2)) if D.size else 0.0
    if n == 0:
        return PeakGain(d_norm, np.inf)
    F = FreqResponse(A, B, C, D)
    poles = np.linalg.eigvals(A)
    scale = max(1.0, float(np.abs(poles).max()))
    on_axis = np.abs(poles.real) <= 1e-12 * scale
    if np.any(on_axis):
        # A pole on the axis gives an infinite peak unless it is unobservable/uncontrollable.
        for lam in poles[on_axis]:
            g = _smax(F, np.array([abs(lam.imag) * (1 + 1e-9) + 1e-12]))[0]
            if not np.isfinite(g) or g > 1e8:
                return PeakGain(np.inf, float(abs(lam.imag)))
    w = system_grid(A, B, C, D, num=200) if omega is None else omega
    w = np.unique(np.concatenate([[0.0], w, np.abs(poles.imag)]))
    g = _smax(F, w)
    g[~np.isfinite(g)] = 0.0
    i = int(np.argmax(g))
    glb, wpk = float(g[i]), float(w[i])
    if d_norm >= glb:
        glb, wpk = d_norm, np.inf
    if glb == 0.0:
        return PeakGain(0.0, 0.0)
    if 0 < i < w.size - 1 and glb > d_norm:
        # polish the grid peak between its neighbours first: the Hamiltonian test at
        # (1 + 2 rtol) glb then usually certifies it with one eigenvalue problem
        res = optimize.minimize_scalar(
            lambda x: -_smax(F, np.array([x]))[0],
            bounds=(float(w[i - 1]), float(w[i + 1])),
            method="bounded",
            options={"xatol": 1e-10 * float(w[i])},
        )
        if -res.fun > glb:
            glb, wpk = float(-res.fun), float(res.x)
    for _ in range(60):
        gam = (1.0 + 2.0 * rtol) * glb
        wi = hamiltonian_frequencies(A, B, C, D, gam)
        if wi.size == 0:
            break
        if wi.size == 1:
            mids = wi
        else:
            mids = 0.5 * (wi[:-1] + wi[1:])
        gm = _smax(F, mids)
        gm[~np.isfinite(gm)] = 0.0
        j = int(np.argmax(gm))
        if gm[j] <= glb * (1 + 0.1 * rtol):
            break
        glb, wpk = float(gm[j]), float(mids[j])
    if np.isfinite(wpk) and wpk > 0:
        lo, hi = wpk * (1 - 1e-3), wpk * (1 + 1e-3)
        res = optimize.minimize_scalar(
            lambda x: -_smax(F, np.array([x]))[0],
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": 1e-12 * wpk},
        )
        if -res.fun > glb:
            glb, wpk = float(-res.fun), float(res.x)
    return PeakGain(glb, wpk)


def hamiltonian_frequencies(
    A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, gamma: float
) -> np.ndarray:
    """Frequencies ``w >= 0`` where ``gamma`` is a singular value of ``G(jw)`` (sorted).

    The imaginary eigenvalues of the Bruinsma-Steinbuch Hamiltonian (see :func:`peak_gain`).
    Returns an empty array when ``gamma`` is a singular value of ``D`` (the Hamiltonian does not
    exist) or when nothing crosses.
    """
    p, m = D.shape
    R = D.T @ D - gamma**2 * np.eye(m)
    S = D @ D.T - gamma**2 * np.eye(p)
    if A.shape[0] == 0 or min(abs(np.linalg.det(R)), abs(np.linalg.det(S))) < 1e-14:
        return np.zeros(0)
    Ri = np.linalg.inv(R)
    H = np.block(
        [
            [A - B @ Ri @ D.T @ C, -gamma * B @ Ri @ B.T],
            [gamma * C.T @ np.linalg.solve(S, C), -A.T + C.T @ D @ Ri @ B.T],
        ]
    )
    ev = np.linalg.eigvals(H)
    hs = max(1.0, float(np.abs(ev).max()))
    return np.sort(np.abs(ev[(np.abs(ev.real) < 1e-8 * hs) & (ev.imag >= 0)].imag))
