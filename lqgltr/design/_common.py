r"""Shared pieces of the design layer: formatting, band maxima, loops.

* :func:`fmt_complex` is the one formatting helper of eigenvalues / zeros in messages;
* :func:`band_max` is the one row-wise maximum of recovery-error curves (skipping points on a
  pole of a loop, where the curve is NaN), :func:`band_errors` the same restricted to a band;
* :func:`loop_ss` builds ``K P`` or ``P K`` with the plant's signal names (:func:`loop_data`: the
  same loop as matrices, without python-control).

Reading systems, sample times, stability regions, PBH tests and the design frequency grid live
in :mod:`lqgltr.lti`; their names are re-exported here for the modules of the design layer.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from lqgltr.errors import InputError
from lqgltr.lti import (
    SystemData,
    check_dt,
    default_omega,
    is_system,
    stable_region,
    system_data,
    unmovable_modes,
    unstable_part,
)

if TYPE_CHECKING:  # annotations only: importing it costs about a second (docs/performance.md)
    import control

__all__ = [
    "SystemData",
    "band_errors",
    "band_max",
    "check_dt",
    "default_omega",
    "fmt_complex",
    "is_system",
    "loop_data",
    "loop_ss",
    "stable_region",
    "system_data",
    "unmovable_modes",
    "unstable_part",
]


def fmt_complex(z: Any, *, unique: bool = False) -> str:
    """``"-1, -2+3j, -2-3j"``: eigenvalues or zeros for one-line messages (4 significant digits).

    ``unique=True`` folds repeated values (a mode found by several rank tests).
    """
    vals = np.atleast_1d(np.asarray(z, dtype=complex)).ravel()
    if unique:
        kept: list[complex] = []
        for v in vals:
            if all(abs(v - u) > 1e-6 * max(1.0, abs(v)) for u in kept):
                kept.append(v)
        vals = np.array(kept, dtype=complex)
    return ", ".join(f"{v.real:.4g}{v.imag:+.4g}j" if abs(v.imag) > 1e-12 else f"{v.real:.4g}" for v in vals)


def band_max(curves: np.ndarray) -> np.ndarray:
    """Row-wise maximum of ``curves`` (rho x omega) ignoring non-finite points.

    A grid frequency on a pole of a loop gives NaN in the recovery-error curve; ``ndarray.max``
    would propagate it. A row with no finite point gives NaN.
    """
    arr = np.atleast_2d(np.asarray(curves, dtype=float))
    finite = np.where(np.isfinite(arr), arr, -np.inf)
    out = finite.max(axis=1) if arr.shape[1] else np.full(arr.shape[0], -np.inf)
    return np.where(np.isfinite(out), out, np.nan)


def band_errors(curves: np.ndarray, omega: np.ndarray, band: Any = None, *, grid: str = "the result") -> np.ndarray:
    """Recovery error per row of ``curves`` (rho x omega): :func:`band_max` over the points with
    ``band[0] <= omega <= band[1]`` (the whole grid when ``band`` is None).

    The one band maximum of :func:`lqgltr.choose_rho`, the study's choice of rho and the design
    sweep. ``band`` is a validated ``(low, high)``; a band with no point of ``omega`` raises
    :class:`InputError` naming ``band`` (``grid`` says which grid in the message).
    """
    arr = np.asarray(curves, dtype=float)
    if band is None:
        return band_max(arr)
    om = np.asarray(omega, dtype=float)
    sel = (om >= band[0]) & (om <= band[1])
    if not np.any(sel):
        raise InputError("band", f"no frequency of {grid} lies in [{band[0]:.3g}, {band[1]:.3g}] rad/s")
    return band_max(arr[:, sel])


def loop_ss(d: SystemData, Kc: tuple[np.ndarray, ...], side: str) -> control.StateSpace:
    """``K P`` (input side) or ``P K`` (output side) with the plant's signal names (D = 0)."""
    return loop_data(d, Kc, side).ss()


def loop_data(d: SystemData, Kc: tuple[np.ndarray, ...], side: str) -> SystemData:
    """:func:`loop_ss` as a :class:`SystemData` (the same matrices, period and signal names)."""
    Ak, Bk, Ck, Dk = Kc
    n, nk = d.A.shape[0], Ak.shape[0]
    if side == "input":
        A = np.block([[d.A, np.zeros((n, nk))], [Bk @ d.C, Ak]])
        B = np.vstack([d.B, np.zeros((nk, d.B.shape[1]))])
        C = np.hstack([Dk @ d.C, Ck])
        names = list(d.input_labels) if d.input_labels else None
    else:
        A = np.block([[Ak, np.zeros((nk, n))], [d.B @ Ck, d.A]])
        B = np.vstack([Bk, d.B @ Dk])
        C = np.hstack([np.zeros((d.C.shape[0], nk)), d.C])
        names = list(d.output_labels) if d.output_labels else None
    labels = None if names is None else tuple(names)
    return SystemData(A, B, C, np.zeros((C.shape[0], B.shape[1])), d.dt, labels, labels)
