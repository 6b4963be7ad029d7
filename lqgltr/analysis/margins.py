"""Classical loop-at-a-time gain, phase and delay margins of a square MIMO loop.

Semantics of MATLAB ``allmargin``/``loopmargin`` (``'ci'`` loop-at-a-time margins): each channel
``i`` of the loop ``L`` is broken while all other channels stay closed, giving a SISO loop
``L_i``; its margins are the classical Nyquist margins (Skogestad & Postlethwaite, *Multivariable
Feedback Control*, 2nd ed., 2005, sec. 2.4.3 and 9.2; Franklin, Powell & Emami-Naeini, sec. 6.4).
Crossover frequencies come from exact eigenvalue problems (a Hamiltonian for ``|L_i| = 1``, the
zeros of ``L_i(s) - L_i(-s)`` for ``Im L_i = 0``) plus a fine grid, each root polished by Brent's
method; the stable gain interval is confirmed by closed-loop eigenvalues.

A discrete-time loop (``dt > 0``) is analysed on its Tustin equivalent
(:func:`lqgltr.lti.tustin_equivalent`): the unit circle maps onto the imaginary axis and the
inside of the disk onto the left half-plane, so crossings, gain factors, phase margins and
stability are exactly those of the sampled loop; crossover frequencies are mapped back to
``w = (2/T) arctan(w_c T/2)`` (Nyquist for ``w_c = inf``) and delay margins are ``PM / (w T)``
in sample periods at the sampled-loop frequency, as MATLAB's ``allmargin``
(:attr:`LoopMargin.delay_margin_seconds` multiplies by ``T``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from lqgltr._lazy import lazy_module
from lqgltr.analysis.frd import frd_loop_margins, is_frd
from lqgltr.analysis.sigma import hamiltonian_frequencies, invariant_zeros, system_grid
from lqgltr.errors import InputError
from lqgltr.lti import (
    FreqResponse,
    from_tustin_frequency,
    is_stable_set,
    sampled_ss_data,
    tustin_equivalent,
)

#: scipy.optimize is loaded by the first search that needs it: importing it costs 0.2 s, and
#: ``lqgltr simulate`` designs without one (docs/performance.md).
optimize = lazy_module("scipy.optimize")

__all__ = [
    "LoopMargin",
    "closed_loop_poles",
    "loop_at_a_time",
    "loop_margins",
    "sampled_loop_data",
    "sensitivity",
]

SS = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


@dataclass(frozen=True)
class LoopMargin:
    """Classical margins of one channel (the other channels closed).

    Attributes
    ----------
    channel : int
        Loop index.
    gain_margin : tuple of float
        ``(lower, upper)`` gain factors at the loop-breaking point bounding the stable interval
        around 1 (``0`` / ``inf`` when there is no bound; an integrating loop's lower bound is
        ``0`` at 0 rad/s). When the nominal loop is unstable, as MATLAB ``allmargin``: the stable
        interval nearest to 1, i.e. the gain that would stabilize the loop (``0.5/(s - 1)``:
        ``(2, inf)`` at 0 rad/s); ``(nan, nan)`` when no gain factor stabilizes it.
    gm_frequency : tuple of float
        Phase-crossover frequencies [rad/s] of the lower and upper bound (``nan`` where none).
    phase_margin : float
        Phase margin [deg] at the gain crossover with the smallest ``|PM|``, stable or not (as
        ``allmargin``); ``inf`` without crossover. ``|L(0)| = 1`` (``1/(s + 1)``) is not a
        crossover (python-control's reading: PM inf).
    pm_frequency : float
        That gain-crossover frequency [rad/s].
    delay_margin : float
        Smallest time delay that destabilizes the loop (``inf`` without crossover, ``0`` when
        unstable), in seconds for a continuous loop and in **sample periods** for a sampled loop
        (MATLAB ``allmargin``); :attr:`delay_margin_seconds` is always in seconds.
    stable : bool
        Whether the nominal closed loop is stable.
    phase_crossovers : tuple of (float, float)
        Every phase crossover (``L_i`` real negative) as ``(gain factor -1/L_i, frequency)``,
        frequency ascending, like MATLAB ``allmargin``'s ``GainMargin``/``GMFrequency``. Filled
        when ``all_crossings=True`` or when the nominal loop is unstable, else empty.
    gain_crossovers : tuple of (float, float, float)
        Every gain crossover ``|L_i| = 1`` as ``(phase margin [deg], frequency, delay margin)``
        (``allmargin``'s ``PhaseMargin``/``PMFrequency``/``DelayMargin``, the delay in the unit
        of ``delay_margin``); filled as ``phase_crossovers``.
    dt : float or None
        Sample time of a sampled loop (the unit of its delay margin), None for continuous time.
    """

    channel: int
    gain_margin: tuple[float, float]
    gm_frequency: tuple[float, float]
    phase_margin: float
    pm_frequency: float
    delay_margin: float
    stable: bool
    phase_crossovers: tuple[tuple[float, float], ...] = ()
    gain_crossovers: tuple[tuple[float, float, float], ...] = ()
    dt: float | None = None

    @property
    def delay_margin_seconds(self) -> float:
        """The delay margin in seconds (``delay_margin * dt`` for a sampled loop)."""
        return self.delay_margin if self.dt is None else self.delay_margin * self.dt


def sampled_loop_data(name: str, L: Any) -> tuple[SS, float | None]:
    """``((A, B, C, D), dt)`` of a square, well-posed (``det(I + D) != 0``) loop, continuous
    (``dt = None``) or discrete."""
    A, B, C, D, dt = sampled_ss_data(name, L)
    p, m = D.shape
    if p != m:
        raise InputError(name, f"a loop must be square, got {p} outputs x {m} inputs")
    if m == 0:
        raise InputError(name, "a loop needs at least one channel")
    if abs(np.linalg.det(np.eye(m) + D)) < 1e-12:
        raise InputError(name, "the feedback loop is ill-posed, I + D is singular")
    return (A, B, C, D), dt


def tustin_loop(name: str, S: SS, dt: float | None) -> SS:
    """The loop itself (continuous) or its Tustin equivalent (discrete), checked well-posed:
    ``I + L(z = -1)`` singular means a closed-loop pole at ``z = -1``."""
    if dt is None:
        return S
    Sc = tustin_equivalent(*S, dt, name)
    m = Sc[3].shape[0]
    if abs(np.linalg.det(np.eye(m) + Sc[3])) < 1e-12:
        raise InputError(name, "the sampled closed loop has a pole at z = -1 (I + L(-1) singular)")
    return Sc


def sensitivity(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray) -> SS:
    """Realization of ``S = (I + L)^{-1}``: same states as ``L``, poles = closed-loop poles.

    With ``E = (I + D)^{-1}``: ``S = (A - B E C, B E, -E C, E)`` (Zhou, Doyle & Glover 1996, sec. 3.6).
    """
    E = np.linalg.inv(np.eye(D.shape[0]) + D)
    return A - B @ E @ C, B @ E, -E @ C, E


def closed_loop_poles(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray) -> np.ndarray:
    """Poles of the loop closed with ``u = -y``."""
    if A.shape[0] == 0:
        return np.zeros(0, dtype=complex)
    return np.linalg.eigvals(sensitivity(A, B, C, D)[0])


def is_stable(poles: np.ndarray, dt: float | None = None) -> bool:
    """All poles strictly in the open left half-plane (tolerance relative to their scale), or
    strictly inside the unit circle for a discrete system (``dt > 0``)."""
    if poles.size == 0:
        return True
    tol = 1e-10 if dt else 1e-10 * max(1.0, float(np.abs(poles).max()))
    return is_stable_set(poles, dt, tol)


def loop_at_a_time(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, i: int) -> SS:
    """SISO loop seen at channel ``i`` with every other channel closed (``u_o = -y_o``).

    With ``E = (I + D_oo)^{-1}`` the other channels give ``u_o = -E (C_o x + D_oi u_i)``, so
    ``A_i = A - B_o E C_o``, ``B_i = B_i - B_o E D_oi``, ``C_i = C_i - D_io E C_o``,
    ``D_i = D_ii - D_io E D_oi``; its return difference satisfies ``1 / (1 + L_i) = S_ii``.
    """
    m = D.shape[0]
    o = [j for j in range(m) if j != i]
    if not o:
        return A, B, C, D
    Bo, Co = B[:, o], C[o, :]
    Doo, Doi, Dio = D[np.ix_(o, o)], D[np.ix_(o, [i])], D[np.ix_([i], o)]
    E = np.linalg.inv(np.eye(m - 1) + Doo)
    return (
        A - Bo @ E @ Co,
        B[:, [i]] - Bo @ E @ Doi,
        C[[i], :] - Dio @ E @ Co,
        D[np.ix_([i], [i])] - Dio @ E @ Doi,
    )


def _stable_at(S: SS, k: float) -> bool:
    """Stability of the SISO loop ``k L_i`` closed with negative feedback."""
    A, B, C, D = S
    if A.shape[0] == 0:
        return True
    den = 1.0 + k * D[0, 0]
    if abs(den) < 1e-12:
        return False
    return is_stable(np.linalg.eigvals(A - (k / den) * B @ C))


def _roots(f: Any, w: np.ndarray, vals: np.ndarray) -> list[float]:
    """Brent-polished roots of a real function from the sign changes of ``vals`` on ``w``."""
    out = []
    fin = np.isfinite(vals)
    idx = np.flatnonzero(fin[:-1] & fin[1:] & (np.sign(vals[:-1]) * np.sign(vals[1:]) <= 0))
    for j in idx:
        a, b = w[j], w[j + 1]
        if vals[j] == 0.0:
            out.append(float(a))
            continue
        if vals[j + 1] == 0.0:
            continue
        try:
            out.append(float(optimize.brentq(f, a, b, xtol=1e-14 * max(b, 1e-300), rtol=1e-15, maxiter=200)))
        except (ValueError, RuntimeError):
            continue
    return out


def _margins_siso(
    S: SS, channel: int, all_crossings: bool = False, dt: float | None = None
) -> LoopMargin:
    """Margins of one SISO loop (``S`` continuous: the loop itself or its Tustin equivalent)."""
    A, B, C, D = S
    nan = math.nan

    F = FreqResponse(A, B, C, D)

    def lresp(w: np.ndarray) -> np.ndarray:
        return F(np.atleast_1d(w))[:, 0, 0]

    stable = _stable_at(S, 1.0)

    def fmap(x: float) -> float:  # continuous (Tustin) frequency -> sampled-loop frequency
        return x if dt is None or math.isnan(x) else float(from_tustin_frequency(x, dt))

    # Frequency grid: dynamics + exact crossing candidates bracketed tightly.
    grid = system_grid(A, B, C, D, num=1500)
    cand_g = hamiltonian_frequencies(A, B, C, D, 1.0)
    n = A.shape[0]
    if n:
        A2 = np.block([[A, np.zeros((n, n))], [np.zeros((n, n)), -A.T]])
        z = invariant_zeros(A2, np.vstack([B, C.T]), np.hstack([C, B.T]), np.zeros((1, 1)))
        zs = max(1.0, float(np.abs(z).max())) if z.size else 1.0
        cand_p = np.abs(z[(np.abs(z.real) < 1e-6 * zs) & (z.imag >= 0)].imag)
    else:
        cand_p = np.zeros(0)
    extra = np.concatenate([cand_g, cand_p])
    extra = extra[extra > 0]
    grid = np.unique(np.concatenate([grid, extra * (1 - 1e-6), extra * (1 + 1e-6)]))
    grid = grid[grid > 0]
    lv = lresp(grid)

    # Phase crossovers: Im L = 0 with Re L < 0 -> candidate gain factors k = -1/L.
    def im_l(x: float) -> float:
        v = lresp(np.array([x]))[0]
        return float(v.imag / max(abs(v), 1e-300))

    with np.errstate(invalid="ignore", divide="ignore"):
        im_n = lv.imag / np.abs(lv)
    cands: list[tuple[float, float]] = []
    for wc in _roots(im_l, grid, im_n):
        v = lresp(np.array([wc]))[0]
        if np.isfinite(v) and v.real < 0 and abs(v.imag) <= 1e-6 * abs(v):
            cands.append((-1.0 / v.real, wc))
    l0 = lresp(np.array([0.0]))[0]
    if np.isfinite(l0) and l0.real < 0:
        cands.append((-1.0 / l0.real, 0.0))
    if D[0, 0] < 0:
        cands.append((-1.0 / D[0, 0], math.inf))
    cands = sorted(c for c in cands if c[0] > 0 and np.isfinite(c[0]))
    phase_x = tuple(sorted(((float(k), fmap(wk)) for k, wk in cands), key=lambda c: c[1]))

    up = sorted(c for c in cands if c[0] > 1.0)
    lo = sorted((c for c in cands if c[0] < 1.0), reverse=True)
    upper, w_up = math.inf, nan
    for j, (k, wk) in enumerate(up):
        k_next = up[j + 1][0] if j + 1 < len(up) else 2.0 * k
        if not _stable_at(S, math.sqrt(k * k_next)):
            upper, w_up = k, wk
            break
    lower, w_lo = 0.0, nan
    for j, (k, wk) in enumerate(lo):
        k_next = lo[j + 1][0] if j + 1 < len(lo) else 0.5 * k
        if not _stable_at(S, math.sqrt(k * k_next)):
            lower, w_lo = k, wk
            break
    if stable:
        lower, w_lo, upper, w_up = _confirm(S, lower, w_lo, upper, w_up)
        if 0.0 < lower < _ZERO_GAIN or (lower == 0.0 and _integrating(A)):
            # an integrating loop: the bound is k -> 0 as w -> 0, whether or not the search found
            # a crossing at a vanishing frequency (that depends on round-off, i.e. the BLAS kernel)
            lower, w_lo = 0.0, 0.0
    else:  # allmargin: the stable gain interval nearest to 1 (the gain that would stabilize)
        lower, w_lo, upper, w_up = _nearest_stable_interval(S, cands)

    # Gain crossovers |L| = 1.
    def log_l(x: float) -> float:
        return float(np.log(abs(lresp(np.array([x]))[0])))

    with np.errstate(divide="ignore"):
        gl = np.log(np.abs(lv))
    pm, wpm, dm = math.inf, nan, math.inf
    gain_x = []
    wscale = max(1.0, float(np.abs(np.linalg.eigvals(A)).max())) if n else 1.0
    for wc in _roots(log_l, grid, gl):
        v = lresp(np.array([wc]))[0]
        if not np.isfinite(v) or abs(abs(v) - 1.0) > 1e-6 or wc < 1e-10 * wscale:
            continue  # |L(0)| = 1 is not a crossover (python-control: no gain crossover, PM inf)
        phi = float(np.angle(-v))  # PM in (-pi, pi]
        wd = fmap(wc)
        if abs(math.degrees(phi)) < abs(pm):
            pm, wpm = math.degrees(phi), wd
        tau = (phi if phi > 0 else phi + 2 * math.pi) / wd if wd > 0 else math.inf
        if dt is not None:
            tau /= dt  # allmargin: a sampled loop's delay margin in sample periods
        dm = min(dm, tau)
        gain_x.append((math.degrees(phi), wd, tau))
    if not stable:
        dm = 0.0  # already unstable: no delay is needed
    full = all_crossings or not stable
    return LoopMargin(
        channel,
        (float(lower), float(upper)),
        (fmap(float(w_lo)), fmap(float(w_up))),
        float(pm),
        float(wpm),
        float(dm),
        stable,
        phase_x if full else (),
        tuple(sorted(gain_x, key=lambda c: c[1])) if full else (),
        dt,
    )


#: A lower gain bound below this is an integrating loop's ``k -> 0`` (reported 0 at 0 rad/s).
_ZERO_GAIN = 1e-8


def _integrating(A: np.ndarray) -> bool:
    """Whether the (continuous or Tustin-equivalent) loop has a pole at s = 0 (z = 1): an
    eigenvalue within 1e-9 of the spectral radius of the origin (an integrator's is ~1e-16)."""
    if A.shape[0] == 0:
        return False
    ev = np.abs(np.linalg.eigvals(A))
    return bool(np.any(ev <= 1e-9 * max(1.0, float(ev.max()))))


def _nearest_stable_interval(S: SS, cands: list[tuple[float, float]]) -> tuple[float, float, float, float]:
    """``(lower, w_lower, upper, w_upper)`` of the stable interval of gain factors nearest to 1
    (log distance) for a nominally unstable loop, bounded by the phase crossovers ``cands``;
    all ``nan`` when no gain factor stabilizes the loop."""
    nan = math.nan
    ks = sorted({c[0] for c in cands})
    freq = {c[0]: c[1] for c in cands}
    edges = [0.0] + ks + [math.inf]
    best: tuple[float, ...] | None = None
    for a, b in zip(edges[:-1], edges[1:]):
        mid = (0.5 * b if a == 0.0 else 2.0 * a) if (a == 0.0 or math.isinf(b)) else math.sqrt(a * b)
        if a == 0.0 and math.isinf(b):
            mid = 1.0
        if not _stable_at(S, mid):
            continue
        dist = math.log(a) if a > 1.0 else (-math.log(b) if b < 1.0 else 0.0)
        if best is None or dist < best[0]:
            best = (dist, a, freq.get(a, nan), b, freq.get(b, nan))
    if best is None:
        return nan, nan, nan, nan
    return best[1], best[2], best[3], best[4]


def _confirm(
    S: SS, lower: float, w_lo: float, upper: float, w_up: float
) -> tuple[float, float, float, float]:
    """Check the gain interval with closed-loop eigenvalues; bisect a missed boundary if any."""
    hi_test = upper if np.isfinite(upper) else 1e6
    lo_test = lower if lower > 0 else 1e-6
    for ks, side in (
        (np.geomspace(1.0, hi_test, 12)[1:-1], "up"),
        (np.geomspace(lo_test, 1.0, 12)[1:-1], "lo"),
    ):
        order = ks if side == "up" else ks[::-1]
        for k in order:
            if _stable_at(S, float(k)):
                continue
            a, b = 1.0, float(k)  # stable at a, unstable at b
            for _ in range(80):
                mid = math.sqrt(a * b)
                if _stable_at(S, mid):
                    a = mid
                else:
                    b = mid
            A, B, C, D = S
            den = 1.0 + b * D[0, 0]
            ev = np.linalg.eigvals(A - (b / den) * B @ C) if A.shape[0] else np.zeros(1)
            wk = float(abs(ev[np.argmax(ev.real)].imag))
            if side == "up":
                upper, w_up = b, wk
            else:
                lower, w_lo = b, wk
            break
    return lower, w_lo, upper, w_up


def loop_margins(L: Any, all_crossings: bool = False) -> list[LoopMargin]:
    """Loop-at-a-time classical margins of a square loop under negative feedback.

    Parameters
    ----------
    L : StateSpace, TransferFunction, FrequencyResponseData or (A, B, C[, D])
        Square loop transfer ``L(s)`` (e.g. ``K P`` at the plant input, ``P K`` at the output),
        or ``L(z)`` of a sampled loop (``L.dt > 0``). Poles on the imaginary axis (integrators,
        ``z = 1``) are allowed. Frequency-response data (measured, or a loop with a delay from
        :func:`lqgltr.analysis.delay.with_input_delay`) are analysed on their grid, the closed
        loop assumed stable (:mod:`lqgltr.analysis.frd`); every crossing is then listed.
    all_crossings : bool
        List every phase and gain crossover in ``phase_crossovers`` / ``gain_crossovers``, not
        only the binding ones (always done for a nominally unstable loop).

    Returns
    -------
    list of LoopMargin
        One per channel, channel ``i`` broken with the others closed (MATLAB ``allmargin`` /
        ``loopmargin`` ``'ci'``). The gain margin is the interval of gain factors ``k`` (at the
        break point) around 1 for which ``1 + k L_i`` stays stable, found from the phase
        crossovers and confirmed with closed-loop eigenvalues; the phase margin is taken at the
        gain crossover with the smallest ``|PM|``; the delay margin is ``min PM_rad / w_c`` over all
        crossovers (``PM + 2 pi`` for negative PM), as in MATLAB ``allmargin``.

        A nominally unstable loop (``stable=False``) has no stable gain interval around 1:
        as ``allmargin``, ``gain_margin`` is the stable interval nearest to 1 (the gain that
        would stabilize the loop), ``phase_margin`` the crossing with the smallest ``|PM|``,
        ``delay_margin`` 0, and every crossing is listed.

    Examples
    --------
    >>> import control, lqgltr
    >>> s = control.tf("s")
    >>> m = lqgltr.loop_margins(control.ss(0.5 / (s - 1)))[0]      # allmargin: GM 2 at 0 rad/s
    >>> m.stable, m.gain_margin, m.gm_frequency[0]
    (False, (2.0, inf), 0.0)
    >>> lqgltr.loop_margins(control.ss(1 / (s + 1)))[0].phase_margin  # no crossover
    inf
    >>> lqgltr.loop_margins(control.ss((s + 1) / s**2))[0].gain_margin  # integrating loop
    (0.0, inf)

    References
    ----------
    Skogestad & Postlethwaite (2005), sec. 2.4.3 (gain, phase, delay margins) and 9.2
    (loop-at-a-time margins and their limits for MIMO loops).
    """
    if not isinstance(all_crossings, bool):
        raise InputError("all_crossings", f"must be True or False, got {all_crossings!r}")
    if is_frd(L):  # measured data: on their grid (lqgltr.analysis.frd)
        return [LoopMargin(**f) for f in frd_loop_margins(L)]
    S, dt = sampled_loop_data("L", L)
    A, B, C, D = tustin_loop("L", S, dt)
    return [
        _margins_siso(loop_at_a_time(A, B, C, D, i), i, all_crossings, dt)
        for i in range(D.shape[0])
    ]
