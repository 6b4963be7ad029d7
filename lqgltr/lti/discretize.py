r"""Discretization of a continuous state-space model: the one implementation of ``c2d``.

:func:`c2d_matrices` maps ``(A, B, C, D)`` and a period ``T`` to a discrete model by one of

* ``"zoh"``: zero-order hold, exact for piecewise-constant inputs,
  :math:`A_d = e^{AT}`, :math:`B_d = \int_0^T e^{A\tau} d\tau\, B`;
* ``"foh"``: triangle (first-order, non-causal) hold, exact for piecewise-linear inputs
  (Franklin, Powell & Workman, *Digital Control of Dynamic Systems*, 3rd ed., 1998, sec. 6.3.2);
* ``"impulse"``: impulse invariance, :math:`h_d[k] = T\, h(kT)`, for strictly proper models;
* ``"tustin"``: the bilinear map :math:`s = \frac{2}{T}\frac{z - 1}{z + 1}`, optionally
  pre-warped to match at a frequency :math:`\omega_0` (period :math:`T' = 2\tan(\omega_0
  T/2)/\omega_0`, Franklin, Powell & Workman 1998, sec. 6.3.2);
* ``"matched"``: pole-zero matching (SISO), MATLAB's ``c2d(sys, T, 'matched')`` semantics.

``"foh"``, ``"impulse"`` and ``"tustin"`` are :func:`scipy.signal.cont2discrete` (``"tustin"`` is
its ``"bilinear"``), whose results are returned unchanged. ``"zoh"`` is the same computation as
its ``"zoh"`` (the exponential of the block matrix ``[[A, B], [0, 0]] T``, Van Loan, "Computing
integrals involving the matrix exponential", IEEE TAC 23(3), 1978; Franklin, Powell & Workman
1998, sec. 6.3.1) done here with :func:`scipy.linalg.expm`, so the sampling that every discrete
design and every mission run needs does not import scipy.signal (half a second,
``docs/performance.md``); the matrices are bit for bit those of scipy.signal
(``tests/test_discretize.py``). ``"matched"`` (scipy has none) maps every finite pole and
zero by :math:`z = e^{sT}`; of the :math:`r` zeros at infinity (the relative degree),
:math:`r - 1` are placed at :math:`z = -1` (the Nyquist frequency) and one is kept at infinity,
so the result is strictly proper when the model is, as MATLAB does (e.g. ``11/(s^2 + s)`` at
``T = 0.1`` gives ``0.05234 (z + 1)/((z - 1)(z - 0.9048))``); the gain matches the
low-frequency asymptote :math:`\lim_{s\to 0} s^k G(s) = \lim_{z\to 1} ((z-1)/T)^k G_d(z)`,
:math:`k` the number of poles minus zeros at the origin (the DC gain for :math:`k = 0`;
Franklin, Powell & Workman 1998, sec. 6.3.3). python-control's ``'matched'`` differs: it adds no
zero at :math:`z = -1` and matches the DC gain only, which fails with an integrator.

Every method refuses a result that is not finite (an unstable mode with :math:`|\lambda| T`
beyond the float range of :math:`e^{\lambda T}`), naming the period.
"""

from __future__ import annotations

import math
import warnings
from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg as sla

from lqgltr._lazy import lazy_module
from lqgltr.errors import InputError

if TYPE_CHECKING:
    import scipy.signal as sig
else:  # loaded by the first discretization: importing scipy.signal costs about half a second
    sig = lazy_module("scipy.signal")

__all__ = ["METHODS", "c2d_matrices", "check_method", "prewarped_period", "require_finite", "zoh"]

#: The discretization methods of :func:`c2d_matrices` (and of ``lqgltr.c2d``).
METHODS = ("zoh", "foh", "impulse", "tustin", "matched")
#: A root closer to the origin than this (relative to the largest root, at least 1) is at ``s = 0``.
ORIGIN_RTOL = 1e-9

Matrices = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def check_method(method: object, allowed: tuple[str, ...] = METHODS, name: str = "method") -> str:
    """``method`` if it is one of ``allowed``, else an :class:`InputError` naming ``name``."""
    if not isinstance(method, str) or method not in allowed:
        shown = ", ".join(repr(m) for m in allowed)
        raise InputError(name, f"must be one of {shown}, got {method!r}")
    return method


def prewarped_period(T: float, prewarp: object) -> float:
    """Period ``T' = 2 tan(w0 T / 2) / w0`` of the plain bilinear map that matches at ``w0``."""
    try:
        w0 = float(prewarp)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InputError("prewarp", f"must be a frequency in rad/s, got {prewarp!r}") from None
    if not (np.isfinite(w0) and 0 < w0 < np.pi / T):
        raise InputError("prewarp", f"must lie in (0, pi/dt) = (0, {np.pi / T:.4g}) rad/s, got {prewarp!r}")
    return 2.0 * np.tan(w0 * T / 2.0) / w0


def _at_origin(r: np.ndarray, scale: float) -> np.ndarray:
    return np.abs(r) <= ORIGIN_RTOL * scale


def _matched(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, T: float, name: str) -> Matrices:
    """Pole-zero matching of a SISO model (see the module docstring)."""
    if B.shape[1] != 1 or C.shape[0] != 1:
        raise InputError(name, f"method 'matched' needs a SISO system (as in MATLAB), got {C.shape[0]} outputs "
                               f"x {B.shape[1]} inputs")
    n = A.shape[0]
    if n == 0:
        return A.copy(), B.copy(), C.copy(), D.copy()
    with warnings.catch_warnings():  # leading zeros of the numerator polynomial (relative degree > 0)
        warnings.simplefilter("ignore", sig.BadCoefficients)
        z, p, k = sig.ss2zpk(A, B, C, D)
    if k == 0 or not np.isfinite(k):
        return _zero_gain(A, B, C, D, T)
    z, p = np.atleast_1d(z).astype(complex), np.atleast_1d(p).astype(complex)
    scale = max(1.0, float(np.max(np.abs(np.concatenate([z, p])))))
    z0, p0 = _at_origin(z, scale), _at_origin(p, scale)
    ks = int(p0.sum()) - int(z0.sum())
    gain_c = k * np.prod(-z[~z0]) / np.prod(-p[~p0])  # lim s^ks G(s), s -> 0
    zd = np.concatenate([np.where(z0, 1.0, np.exp(z * T)), -np.ones(max(p.size - z.size - 1, 0))])
    pd = np.where(p0, 1.0, np.exp(p * T))
    z1 = np.concatenate([z0, np.zeros(zd.size - z.size, dtype=bool)])
    kd = gain_c * T**ks * np.prod(1.0 - pd[~p0]) / np.prod(1.0 - zd[~z1])
    Ad, Bd, Cd, Dd = sig.zpk2ss(zd, pd, float(np.real_if_close(kd).real))
    return tuple(np.asarray(M, dtype=float).reshape(s) for M, s in
                 ((Ad, (n, n)), (Bd, (n, 1)), (Cd, (1, n)), (Dd, (1, 1))))  # type: ignore[return-value]


def _zero_gain(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, T: float) -> Matrices:
    """A model with no transfer (``G = 0``): its ZOH equivalent, also zero."""
    return _zoh(A, B, C, D, T)


def _zoh(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, T: float) -> Matrices:
    """Zero-order-hold equivalent: ``e^([[A, B], [0, 0]] T) = [[A_d, B_d], [0, I]]`` (Van Loan
    1978), the operations of :func:`scipy.signal.cont2discrete`'s ``"zoh"`` in its order (the same
    bits); ``C`` and ``D`` are returned as given."""
    n, m = A.shape[0], B.shape[1]
    em = np.vstack((np.hstack((A, B)), np.hstack((np.zeros((m, n)), np.zeros((m, m))))))
    ms = sla.expm(T * em)[:n, :]
    return ms[:, 0:A.shape[1]], ms[:, A.shape[1]:], C, D


def c2d_matrices(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, dt: float, method: str = "zoh",
                 *, prewarp: float | None = None, name: str = "sys", dt_name: str = "dt") -> Matrices:
    """Discrete ``(A_d, B_d, C_d, D_d)`` of a continuous model at period ``dt`` (module docstring).

    Parameters
    ----------
    A, B, C, D : ndarray
        Continuous model (validated by the caller, e.g. :func:`lqgltr.lti.read_system`).
    dt : float
        Period ``T`` (s), > 0 (validated by the caller, :func:`lqgltr.lti.check_dt`).
    method : {"zoh", "foh", "impulse", "tustin", "matched"}
    prewarp : float, optional
        Tustin only: frequency (rad/s, in ``(0, pi/dt)``) of exact match.
    name, dt_name : str
        Arguments named in errors: the system (``impulse`` of a model with ``D != 0``,
        ``matched`` of a MIMO model) and the period (a non-finite result).

    Raises
    ------
    InputError
        Unknown ``method``; ``prewarp`` with another method or outside ``(0, pi/dt)``; the cases
        above.
    """
    check_method(method)
    T = float(dt)
    if prewarp is not None:
        if method != "tustin":
            raise InputError("prewarp", "only meaningful with method='tustin'")
        T = prewarped_period(T, prewarp)
    with np.errstate(over="ignore", invalid="ignore"):
        if method == "matched":
            out = _matched(A, B, C, D, T, name)
        elif method == "zoh":
            out = _zoh(A, B, C, D, T)
        else:
            if method == "impulse" and np.any(D != 0):
                raise InputError(name, "method 'impulse' needs a strictly proper system (D = 0)")
            try:
                Ad, Bd, Cd, Dd, _ = sig.cont2discrete((A, B, C, D), T,
                                                      method="bilinear" if method == "tustin" else method)
            except np.linalg.LinAlgError:  # tustin: I - (T/2) A singular, a pole at s = 2/T
                raise InputError(dt_name, f"no tustin equivalent of {name} at this period (a pole at "
                                          f"s = 2/dt = {2.0 / T:.4g})") from None
            out = (Ad, Bd, Cd, Dd)
    return require_finite(out, A, dt, what=f"the {method} equivalent of {name}", dt_name=dt_name)


def require_finite(mats: tuple[np.ndarray, ...], A: np.ndarray, dt: float, *, what: str,
                   dt_name: str = "dt") -> tuple[np.ndarray, ...]:
    """``mats`` when every entry is finite; else an :class:`InputError` naming the period.

    A sampled model (or cost) holds ``e^(A dt)``: a mode with ``Re(lambda) dt`` above about 709
    overflows the float range. The model and the weights are fine; the period is too long for
    them, so the error names ``dt_name``.
    """
    if all(np.all(np.isfinite(M)) for M in mats):
        return mats
    fast = float(np.max(np.abs(np.linalg.eigvals(A)))) * float(dt) if A.size else math.nan
    raise InputError(dt_name, f"{what} is not finite at this period (fastest mode |lambda| dt = {fast:.3g}: "
                              "e^(lambda dt) overflows); use a shorter period")


def zoh(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, dt: float, *, name: str = "sys",
        dt_name: str = "dt") -> Matrices:
    """Zero-order-hold equivalent (:func:`c2d_matrices` with ``method="zoh"``)."""
    return c2d_matrices(A, B, C, D, dt, "zoh", name=name, dt_name=dt_name)
