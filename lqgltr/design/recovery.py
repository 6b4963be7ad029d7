r"""Recovery error of loop transfer recovery, and the choice of :math:`\rho` it drives.

Since :math:`I + L_\rho = (I - E_\rho)(I + L_T)` with
:math:`E_\rho = (L_T - L_\rho)(I + L_T)^{-1}` (input side; Doyle & Stein 1981, Stein & Athans
1987),

.. math:: e(\rho) = \max_{\omega \in \Omega} \bar\sigma\big[E_\rho(j\omega)\big]

bounds the loss of robustness: :math:`\underline\sigma(I + L_\rho) \ge (1 - e)\,
\underline\sigma(I + L_T)`, and (when :math:`L_T` and :math:`L_\rho` have as many RHP poles)
:math:`e < 1` implies that the recovered loop is closed-loop stable by the small-gain /
Nyquist argument (see ``docs/theory_ltr.md``). At the output, :math:`E_\rho = (I + L_T)^{-1}
(L_T - L_\rho)`.

:func:`recovery_error_curve` evaluates :math:`\bar\sigma(E_\rho(j\omega))` on a grid (used by
:func:`lqgltr.design.ltr.ltr` for every :math:`\rho` of a sweep); :func:`choose_rho` restricts
the curves of an :class:`~lqgltr.design.ltr.LTRResult` to a band and returns the smallest
:math:`\rho` whose error :math:`e(\rho)` meets a tolerance.

:func:`choose_rho_margin` chooses by robustness instead: the smallest :math:`\rho` whose loop
reaches a requested fraction of the target loop's multiloop disk margin (and, optionally, at
least the margin of plain LQG), evaluated on the sampled loop when a rate is given. A small
recovery error bounds the loss of margin, but the converse criterion is what a designer wants
when the recovered loop is implemented at a finite rate: sampling changes both loops, and the
recovery error of the continuous design says nothing about the sampled one (``docs/discrete.md``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from inspect import getattr_static
from typing import TYPE_CHECKING, Any

import numpy as np

from lqgltr._validate import as_vector
from lqgltr.design._common import band_errors, loop_data
from lqgltr.errors import InputError
from lqgltr.lti import SystemData, c2d_matrices, check_dt, check_method, same_dt, system_data, zoh

if TYPE_CHECKING:  # annotations only: importing it costs about a second (docs/performance.md)
    import control

__all__ = ["RhoChoice", "RhoMarginChoice", "choose_rho", "choose_rho_margin", "recovery_error_curve"]


_MISSING = object()


@dataclass(frozen=True)
class RhoChoice:
    """Result of :func:`choose_rho`: the smallest ``rho`` meeting the tolerance."""

    rho: float
    index: int
    error: float


def _loop_stack(name: str, value: Any) -> np.ndarray:
    """``value`` as a (k, q, q) complex stack of square loop responses (NaN/inf allowed: poles)."""
    if isinstance(value, (str, bytes)) or value is None:
        raise InputError(name, f"must be a (k, q, q) array of loop frequency responses, got {type(value).__name__}")
    try:
        arr = np.asarray(value, dtype=complex)
    except (TypeError, ValueError):
        raise InputError(name, "not a numeric array (ragged or non-numeric entries)") from None
    if arr.ndim != 3 or arr.shape[1] != arr.shape[2] or arr.shape[1] == 0:
        raise InputError(name, f"must be a (k, q, q) stack of square loop responses, got shape {arr.shape}")
    return arr


def recovery_error_curve(LT: np.ndarray, Lr: np.ndarray, side: str = "input") -> np.ndarray:
    """``sigma_max`` of the relative recovery error at each frequency.

    Parameters
    ----------
    LT, Lr : ndarray, shape (k, q, q)
        Target and recovered loop frequency responses.
    side : {"input", "output"}
        ``E = (LT - Lr)(I + LT)^{-1}`` at the input, ``(I + LT)^{-1}(LT - Lr)`` at the output.

    Returns
    -------
    ndarray, shape (k,)
        ``sigma_max(E(jw))``; NaN where a frequency sits on a pole of a loop.

    Raises
    ------
    InputError
        ``LT`` or ``Lr`` not a numeric (k, q, q) stack, of different shapes, or a bad ``side``.
    """
    LT, Lr = _loop_stack("LT", LT), _loop_stack("Lr", Lr)
    if Lr.shape != LT.shape:
        raise InputError("Lr", f"must have the shape of LT, {LT.shape}, got {Lr.shape}")
    if side not in ("input", "output"):
        raise InputError("side", f"must be 'input' or 'output', got {side!r}")
    q = LT.shape[-1]
    RD = np.eye(q)[None] + LT
    diff = LT - Lr
    if side == "input":
        # X (I + LT) = diff  <=>  (I + LT)^T X^T = diff^T
        E = np.swapaxes(np.linalg.solve(np.swapaxes(RD, 1, 2), np.swapaxes(diff, 1, 2)), 1, 2)
    else:
        E = np.linalg.solve(RD, diff)
    out = np.full(E.shape[0], np.nan)
    ok = np.all(np.isfinite(E), axis=(1, 2))  # a grid point on a pole of the loop gives inf/nan
    if np.any(ok):
        out[ok] = np.linalg.svd(E[ok], compute_uv=False)[:, 0]
    return out


def _check_result(result: Any) -> None:
    """An :class:`~lqgltr.design.ltr.LTRResult` (checked by its fields: ltr.py imports this module)."""
    # looked up statically: reading target_loop or plant builds a python-control system
    if any(getattr_static(result, a, _MISSING) is _MISSING
           for a in ("rho", "error_curves", "omega", "controllers", "target_loop", "plant")):
        raise TypeError(f"result: expected an LTRResult, got {type(result).__name__}")


def choose_rho(result: Any, tol: float, band: Any = None) -> RhoChoice:
    """Smallest ``rho`` whose recovery error is at most ``tol``.

    Parameters
    ----------
    result : LTRResult
    tol : float
        Tolerance on the relative recovery error (> 0; ``< 1`` keeps the small-gain guarantee).
    band : (float, float), optional
        Restrict the error to ``band[0] <= omega <= band[1]`` rad/s.

    Returns
    -------
    RhoChoice

    Raises
    ------
    ValueError
        Bad ``tol``/``band``, or no ``rho`` meets the tolerance (the best error is named).
    """
    _check_result(result)
    if not (np.isfinite(tol) and tol > 0):
        raise InputError("tol", f"must be a positive finite number, got {tol!r}")
    b = None
    if band is not None:
        b = as_vector("band", band, 2)
        if not (0 <= b[0] < b[1]):
            raise InputError("band", f"must be (low, high) with 0 <= low < high, got {tuple(b)}")
    err = band_errors(result.error_curves, result.omega, b)
    ok = np.nonzero(err <= tol)[0]
    if ok.size == 0:
        i = int(np.nanargmin(err))
        raise InputError("tol", f"no rho meets {tol:.3g}; best recovery error {err[i]:.3g} at rho={result.rho[i]:.3g}")
    i = int(ok[0])
    return RhoChoice(rho=float(result.rho[i]), index=i, error=float(err[i]))


@dataclass(frozen=True)
class RhoMarginChoice:
    """Result of :func:`choose_rho_margin`.

    Attributes
    ----------
    rho, index : float, int
        The chosen rho and its index in the sweep.
    alpha : dict of str -> float
        Multiloop disk margin of the chosen loop at each evaluated side (``"input"``, ``"output"``).
    target_alpha : float
        Multiloop disk margin of the target loop (sampled when ``dt`` is given).
    baseline_alpha : dict of str -> float
        Margins of the baseline (plain LQG) compensator at the same sides; empty without one.
    fraction : float
        Requested fraction of ``target_alpha``.
    dt : float or None
        Rate at which the loops were evaluated (None: as designed).
    evaluated : tuple of (rho, {side: alpha}) pairs
        Every rho scanned, in order (the scan stops at the first that meets the criterion).
    """

    rho: float
    index: int
    alpha: dict[str, float]
    target_alpha: float
    baseline_alpha: dict[str, float]
    fraction: float
    dt: float | None
    evaluated: tuple[tuple[float, dict[str, float]], ...]


def _sampled(K: Any, dt: float | None, method: str) -> tuple[np.ndarray, ...]:
    """``(A, B, C, D)`` of a compensator (a system, or its matrices), sampled at ``dt`` by ``method``."""
    mats = tuple(np.asarray(M, dtype=float) for M in (K if isinstance(K, tuple) else (K.A, K.B, K.C, K.D)))
    if dt is None:
        return mats
    return c2d_matrices(*mats, dt, method, name="result.controllers")


def choose_rho_margin(
    result: Any,
    fraction: float,
    alpha: Callable[[control.StateSpace], float],
    *,
    dt: float | None = None,
    method: str = "zoh",
    sides: tuple[str, ...] = ("input",),
    baseline: control.StateSpace | None = None,
    as_data: bool = False,
) -> RhoMarginChoice:
    r"""Smallest ``rho`` whose loop reaches ``fraction`` of the target's multiloop disk margin.

    For each ``rho`` of the sweep, ascending, the multiloop disk margin :math:`\alpha` of the
    loop broken at each of ``sides`` (``K P`` at the input, ``P K`` at the output) is compared
    with :math:`\text{fraction} \cdot \alpha_T`, :math:`\alpha_T` the margin of the target loop;
    with ``baseline`` (the plain LQG compensator) the loop must also have at least the
    baseline's margin at each side. The first ``rho`` meeting every condition is returned.

    Parameters
    ----------
    result : LTRResult
        A sweep of :func:`lqgltr.design.ltr.ltr`, continuous or discrete.
    fraction : float
        In (0, 1]: required fraction of the target's disk margin.
    alpha : callable
        ``alpha(loop) -> float``, the multiloop disk margin of a square loop (continuous or
        sampled), e.g. ``lambda L: lqgltr.disk_margins(L).multiloop.alpha``. The design layer
        sits below the analysis layer, so the margin routine is passed in.
    dt : float, optional
        Evaluate on the sampled loop at this period: a continuous design is implemented with
        its compensator discretized by ``method`` on the zero-order-hold plant, and the target
        becomes ``F (zI - A_d)^{-1} B_d``. A discrete design is evaluated as is (``dt`` must then
        be None or its own sample time).
    method : {"zoh", "tustin"}
        Discretization of a continuous compensator.
    sides : tuple of {"input", "output"}
        Where the margin must reach the fraction.
    baseline : control.StateSpace, optional
        Plain-LQG compensator whose margins the loop must not fall below.
    as_data : bool
        ``True``: ``alpha`` receives each loop as a :class:`lqgltr.lti.SystemData` (the same
        matrices, period and signal names; lqgltr's margin routines read it), so no
        python-control system is built. ``False`` (default): a :class:`control.StateSpace`.

    Returns
    -------
    RhoMarginChoice

    Raises
    ------
    InputError
        Bad ``fraction``/``dt``/``method``/``sides``, a ``dt`` that differs from a discrete
        design's, or no ``rho`` meets the criterion (the best margins are named).
    """
    _check_result(result)
    if isinstance(fraction, bool) or not isinstance(fraction, (int, float, np.floating)) or not (0 < fraction <= 1):
        raise InputError("fraction", f"must be a number in (0, 1], got {fraction!r}")
    if not callable(alpha):
        raise InputError("alpha", f"must be a callable alpha(loop) -> float, got {type(alpha).__name__}")
    check_method(method, ("zoh", "tustin"))
    sides = tuple(sides)
    if not sides or any(s not in ("input", "output") for s in sides) or len(set(sides)) != len(sides):
        raise InputError("sides", f"must be distinct values of 'input', 'output', got {sides!r}")
    ps = getattr(result, "plant_system", None)
    plant = ps if ps is not None else system_data("result.plant", result.plant)
    pdt = None if plant.dt in (0, None) else float(plant.dt)
    T = None if dt is None else check_dt("dt", dt, continuous_ok=False)
    if pdt is not None:
        if T is not None:
            same_dt("dt", T, "the discrete design", pdt)
        T, sample = pdt, None
    else:
        sample = T
    mats = tuple(np.asarray(M, dtype=float) for M in (plant.A, plant.B, plant.C, plant.D))
    if sample is not None:
        mats = zoh(*mats, sample, name="result.plant")
    P = SystemData(*mats, T)
    tgt = result.target_matrices() if hasattr(result, "target_matrices") else (
        result.target_loop.A, result.target_loop.B, result.target_loop.C, result.target_loop.D)
    tmats = tuple(np.asarray(M, dtype=float) for M in tgt)
    if sample is not None:
        tmats = zoh(*tmats, sample, name="result.target_loop")

    def system(L: SystemData) -> Any:
        return L if as_data else L.ss()

    a_target = float(alpha(system(SystemData(*tmats, T))))

    def margins(K: Any) -> dict[str, float]:
        Km = _sampled(K, sample, method)
        return {s: float(alpha(system(loop_data(P, Km, s)))) for s in sides}

    base = margins(baseline) if baseline is not None else {}
    evaluated: list[tuple[float, dict[str, float]]] = []
    for i, r in enumerate(result.rho):
        a = margins(result.controller_matrices(i) if hasattr(result, "controller_matrices")
                    else result.controllers[i])
        evaluated.append((float(r), a))
        if all(a[s] >= fraction * a_target and a[s] >= base.get(s, -np.inf) for s in sides):
            return RhoMarginChoice(rho=float(r), index=i, alpha=a, target_alpha=a_target, baseline_alpha=base,
                                   fraction=float(fraction), dt=T, evaluated=tuple(evaluated))
    best = max(evaluated, key=lambda e: min(e[1].values()))
    shown = ", ".join(f"{s} {v:.3f}" for s, v in best[1].items())
    need = f"{fraction:.3g} x target {a_target:.3f}" + (
        "; baseline " + ", ".join(f"{s} {v:.3f}" for s, v in base.items()) if base else "")
    raise InputError("fraction", f"no rho reaches {need}; best at rho={best[0]:.3g}: {shown}")
