r"""Sampled-data implementation of a continuous compensator.

:func:`discretize` turns ``K(s)`` into ``K_d(z)`` (zero-order hold or Tustin, optionally
pre-warped); :func:`sampled_loop_deviation` measures how far the sampled loop departs from the
continuous design, with the same relative measure as the LTR recovery error
(:mod:`lqgltr.design.ltr`):

.. math:: \delta = \max_{\omega \in \Omega,\ \omega < \pi/T}
          \bar\sigma\Big[\big(L_c(j\omega) - L_s(j\omega)\big)\big(I + L_c(j\omega)\big)^{-1}\Big],

with :math:`L_c = K(j\omega) P(j\omega)` and :math:`L_s = h(\omega) K_d(e^{j\omega T})
P(j\omega)`. The factor :math:`h(\omega) = (1 - e^{-j\omega T})/(j\omega T)` is the
fundamental harmonic of sampler + zero-order hold (Franklin, Powell & Workman, *Digital
Control of Dynamic Systems*, 3rd ed., 1998, sec. 6.3; Astrom & Wittenmark, *Computer-Controlled
Systems*, 3rd ed., 1997, sec. 7.7); its phase lag :math:`\omega T/2` is usually the dominant
effect. Aliasing is neglected, which is accurate well below the Nyquist frequency. As for the
recovery error, :math:`\delta < 1` guarantees that the sampled loop keeps closed-loop stability
(small gain on the return difference) and :math:`\underline\sigma(I + L_s) \ge (1 - \delta)
\underline\sigma(I + L_c)`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.linalg as sla

from lqgltr._lazy import lazy_module
from lqgltr._validate import as_matrix, as_vector, check_pd, check_psd, frequencies
from lqgltr.design._common import band_max
from lqgltr.design.recovery import recovery_error_curve
from lqgltr.design.riccati import LQRResult, lqr, real_array, weight
from lqgltr.errors import InputError
from lqgltr.lti import (
    SystemData,
    c2d_matrices,
    check_dt,
    check_method,
    default_grid,
    freqresp,
    require_finite,
    system_data,
)

if TYPE_CHECKING:
    import control
else:  # loaded on first use: importing it costs about a second (docs/performance.md)
    control = lazy_module("control")

__all__ = ["LQRDResult", "c2d", "discretize", "discretize_data", "lqrd", "sampled_cost", "sampled_loop_deviation", "zoh_hold_factor"]


def _data(name: str, sys: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    d = system_data(name, sys, discrete=False)
    return d.A, d.B, d.C, d.D


def _dt(dt: Any) -> float:
    return check_dt("dt", dt, continuous_ok=False)


def discretize(K: Any, dt: float, method: str = "zoh", *, prewarp: float | None = None) -> control.StateSpace:
    """Discretize a continuous system: a plant's ZOH equivalent, or a compensator.

    ``lqgltr.c2d(sys, dt)`` is the same function (MATLAB's name). The result keeps the signal
    names of ``K`` (a plant sampled this way can be designed on directly: ``lqr``, ``kalman``,
    ``ltr`` and ``lqg`` accept it and give the z-domain design).

    Parameters
    ----------
    K : control.StateSpace, TransferFunction or (A, B, C[, D])
        Continuous-time system.
    dt : float
        Sampling period (s), > 0.
    method : {"zoh", "foh", "impulse", "tustin", "matched"}
        Zero-order-hold equivalent (exact for piecewise-constant inputs), first-order (triangle)
        hold, impulse invariance (strictly proper ``K``), the bilinear (Tustin) transform
        ``s = (2/T)(z - 1)/(z + 1)``, or pole-zero matching (SISO ``K``, MATLAB's semantics:
        :mod:`lqgltr.lti.discretize`).
    prewarp : float, optional
        Tustin only: frequency (rad/s, below Nyquist) at which the discrete response matches
        the continuous one exactly, ``s = w0/tan(w0 T/2) (z - 1)/(z + 1)``.

    Returns
    -------
    control.StateSpace
        Sampled system with ``dt`` set.

    Raises
    ------
    InputError
        A discrete or malformed ``K``; ``dt`` not a positive finite number, or a period at which
        the result is not finite (``dt``: an unstable mode with ``e^(lambda dt)`` beyond the
        float range); an unknown ``method``; a bad ``prewarp``.

    Notes
    -----
    zoh, foh, impulse and tustin give the matrices of :func:`scipy.signal.cont2discrete` (tustin
    is its ``bilinear``; zoh is computed as it does, with :func:`scipy.linalg.expm`:
    :mod:`lqgltr.lti.discretize`); matched follows MATLAB's ``c2d(sys, T, 'matched')``.
    Pre-warping is done by calling the plain bilinear transform with the period
    ``T' = 2 tan(w0 T / 2) / w0`` (Franklin, Powell & Workman 1998, sec. 6.3.2).
    """
    return discretize_data(K, dt, method, prewarp=prewarp).ss()


def discretize_data(K: Any, dt: float, method: str = "zoh", *, prewarp: float | None = None) -> SystemData:
    """:func:`discretize` as a :class:`lqgltr.lti.SystemData` (the same matrices, period and
    signal names), without building a python-control system: the ZOH plant of a study's discrete
    design (:mod:`lqgltr.study`). Arguments and errors are those of :func:`discretize`."""
    d = system_data("K", K, discrete=False)
    T = _dt(dt)
    check_method(method)
    Ad, Bd, Cd, Dd = c2d_matrices(d.A, d.B, d.C, d.D, T, method, prewarp=prewarp, name="K")
    return SystemData(Ad, Bd, Cd, Dd, T, d.input_labels, d.output_labels, d.state_labels)


#: MATLAB's name of :func:`discretize`: ``c2d(sys, dt)`` is the zero-order-hold equivalent.
c2d = discretize


def zoh_hold_factor(omega: np.ndarray, dt: float) -> np.ndarray:
    """Sampler + zero-order hold fundamental ``(1 - exp(-j w T)) / (j w T)`` at ``omega`` (rad/s).

    Franklin, Powell & Workman 1998, sec. 6.3; ``dt`` is the period ``T`` (s), > 0.

    Examples
    --------
    >>> import numpy as np, lqgltr
    >>> h = lqgltr.zoh_hold_factor([0.0, np.pi / 0.1], 0.1)   # DC and the Nyquist frequency
    >>> np.round(abs(h), 4), np.round(np.degrees(np.angle(h)), 1)
    (array([1.    , 0.6366]), array([  0., -90.]))
    """
    T = check_dt("dt", dt, continuous_ok=False)
    x = as_vector("omega", np.ravel(omega)).reshape(np.shape(omega)) * T
    out = np.ones(x.shape, dtype=complex)
    nz = x != 0
    out[nz] = (1.0 - np.exp(-1j * x[nz])) / (1j * x[nz])
    return out


def sampled_loop_deviation(
    P: Any,
    K: Any,
    dt: float,
    method: str = "zoh",
    omega: Any = None,
    *,
    side: str = "input",
    hold: bool = True,
    prewarp: float | None = None,
) -> float:
    """Relative departure of the sampled loop from the continuous one, below Nyquist.

    Parameters
    ----------
    P : control.StateSpace, TransferFunction or tuple
        Continuous plant, p x m.
    K : control.StateSpace, TransferFunction or tuple
        Continuous compensator, m x p, ``u = -K(s) y``.
    dt : float
        Sampling period (s).
    method : {"zoh", "tustin"}
        Discretization of ``K`` (see :func:`discretize`).
    omega : array_like, optional
        Frequencies (rad/s); those at or above the Nyquist frequency ``pi/dt`` are dropped.
        Default: a grid around the poles of ``P`` and ``K`` capped at Nyquist.
    side : {"input", "output"}
        Loop broken at the plant input (``K P``) or output (``P K``).
    hold : bool
        Include the sampler + ZOH factor ``h(w)`` (default). ``False`` measures only the
        approximation error of ``K_d(e^{jwT})`` against ``K(jw)``.
    prewarp : float, optional
        Tustin pre-warping frequency.

    Returns
    -------
    float
        ``max_w sigma_max[(L_c - L_s)(I + L_c)^{-1}]`` (input side; ``(I + L_c)^{-1}(L_c - L_s)``
        at the output).
    """
    Ap, Bp, Cp, Dp = _data("P", P)
    Ak, Bk, Ck, Dk = _data("K", K)
    p, m = Dp.shape
    if Dk.shape != (m, p):
        raise InputError("K", f"expected {m} outputs x {p} inputs to close the loop with P, got {Dk.shape[0]}x{Dk.shape[1]}")
    if side not in ("input", "output"):
        raise InputError("side", f"must be 'input' or 'output', got {side!r}")
    T = _dt(dt)
    Kd = discretize((Ak, Bk, Ck, Dk), T, method, prewarp=prewarp)
    wN = np.pi / T
    if omega is None:
        poles = np.concatenate([np.linalg.eigvals(Ap) if Ap.size else [], np.linalg.eigvals(Ak) if Ak.size else []])
        om = default_grid(poles, None, num=400)
    else:
        om = frequencies("omega", omega, positive=True)  # 1 to MAX_FREQUENCIES values > 0
    om = om[om < wN]
    if om.size == 0:
        raise InputError("omega", f"no frequency below the Nyquist frequency {wN:.4g} rad/s")
    Pj = freqresp(Ap, Bp, Cp, Dp, om)
    Kc = freqresp(Ak, Bk, Ck, Dk, om)
    Ks = freqresp(*(np.asarray(M, dtype=float) for M in (Kd.A, Kd.B, Kd.C, Kd.D)), om, T)
    if hold:
        Ks = Ks * zoh_hold_factor(om, T)[:, None, None]
    if side == "input":
        Lc, Ls = Kc @ Pj, Ks @ Pj
    else:
        Lc, Ls = Pj @ Kc, Pj @ Ks
    err = float(band_max(recovery_error_curve(Lc, Ls, side))[0])
    if not np.isfinite(err):
        raise InputError("omega", "every frequency hits a pole of the loop")
    return err


@dataclass(frozen=True, eq=False, kw_only=True)
class LQRDResult(LQRResult):
    """:func:`lqrd`: the discrete regulator and the sampled problem it solves.

    An :class:`~lqgltr.design.riccati.LQRResult` (``K``, ``P`` = MATLAB's ``S``, ``poles`` =
    ``e = eig(Ad - Bd K)``, ``dt``), so it can be passed wherever a regulator is expected
    (:func:`~lqgltr.design.lqg.lqg_compensator`), plus:

    Attributes
    ----------
    Ad, Bd : ndarray
        Zero-order-hold plant, ``Ad = e^{AT}``, ``Bd = int_0^T e^{As} ds B``.
    Qd, Rd, Nd : ndarray
        Weights of the equivalent discrete cost (:func:`sampled_cost`).
    """

    Ad: np.ndarray
    Bd: np.ndarray
    Qd: np.ndarray
    Rd: np.ndarray
    Nd: np.ndarray


def _weights(Q: Any, R: Any, N: Any, n: int, m: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Validated continuous weights ``(Q, R, N)`` of an n-state, m-input cost (``N`` zero if None)."""
    Qm = check_psd("Q", weight("Q", Q, n))
    Rm = check_pd("R", weight("R", R, m))
    if N is None:
        return Qm, Rm, np.zeros((n, m))
    Nm = as_matrix("N", real_array("N", N), (n, m))
    check_psd("[[Q, N], [N^T, R]]", np.block([[Qm, Nm], [Nm.T, Rm]]))
    return Qm, Rm, Nm


def sampled_cost(A: Any, B: Any, Q: Any, R: Any, dt: float, N: Any = None
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    r"""ZOH plant and the discrete weights equivalent to a continuous quadratic cost.

    For :math:`\dot x = A x + B u` with ``u`` held constant over each period ``T``, the
    continuous cost :math:`\int_0^\infty x^T Q x + u^T R u + 2 x^T N u \, dt` equals exactly
    :math:`\sum_k x_k^T Q_d x_k + u_k^T R_d u_k + 2 x_k^T N_d u_k` with

    .. math:: \begin{bmatrix} Q_d & N_d \\ N_d^T & R_d \end{bmatrix}
              = \int_0^T \Phi(\tau)^T \begin{bmatrix} Q & N \\ N^T & R \end{bmatrix} \Phi(\tau)\, d\tau,
              \qquad \Phi(\tau) = \exp\Big(\begin{bmatrix} A & B \\ 0 & 0 \end{bmatrix}\tau\Big)
              = \begin{bmatrix} e^{A\tau} & \Gamma(\tau) \\ 0 & I \end{bmatrix}

    (Franklin, Powell & Workman, *Digital Control of Dynamic Systems*, 3rd ed., 1998, sec. 9.4.4,
    the discrete equivalent of a continuous cost; MATLAB ``lqrd``). The integral is one matrix
    exponential (C. F. Van Loan, "Computing integrals involving the matrix exponential", IEEE
    TAC 23(3), 1978, Theorem 1): with :math:`F = [A, B; 0, 0]` and :math:`W` the weight,

    .. math:: \exp\Big(\begin{bmatrix} -F^T & W \\ 0 & F \end{bmatrix} T\Big)
              = \begin{bmatrix} \cdot & G \\ 0 & \Phi(T) \end{bmatrix}, \qquad
              \int_0^T \Phi^T W \Phi \, d\tau = \Phi(T)^T G .

    Parameters
    ----------
    A, B : array_like
        Continuous plant, n x n and n x m.
    Q, R, N : array_like
        Continuous weights as in :func:`lqrd` (``Q`` PSD, ``R`` positive definite, ``N`` None
        for zero, ``[[Q, N], [N^T, R]]`` PSD); matrices, diagonals or scalars.
    dt : float
        Sampling period ``T`` (s), > 0.

    Returns
    -------
    Ad, Bd, Qd, Rd, Nd : ndarray
        ``Ad = e^{AT}``, ``Bd = Gamma(T)``, and the discrete weights (symmetrized).

    Raises
    ------
    InputError
        Bad ``A``, ``B`` or weights (named); ``dt`` not a positive finite number, or a period at
        which the block exponential is not finite (``dt``).

    Notes
    -----
    The block exponential contains :math:`e^{-A^T T}`; for a plant with modes much faster than
    ``1/T`` it is large and the product :math:`\Phi^T G` loses relative accuracy (Van Loan
    1978, sec. 4). Sampling periods of interest (``|lambda| T`` of order one or less) are fine.

    Examples
    --------
    The integrator ``x' = u`` with ``Q = q``, ``R = r``: ``x(tau) = x + tau u``, so
    ``Qd = q T``, ``Nd = q T^2 / 2``, ``Rd = r T + q T^3 / 3``:

    >>> import numpy as np
    >>> Ad, Bd, Qd, Rd, Nd = sampled_cost([[0.0]], [[1.0]], [[3.0]], [[2.0]], 0.5)
    >>> float(Ad[0, 0]), float(Bd[0, 0]), float(Qd[0, 0]), float(Nd[0, 0]), round(float(Rd[0, 0]), 12)
    (1.0, 0.5, 1.5, 0.375, 1.125)
    """
    Am = as_matrix("A", A)
    n = Am.shape[0]
    if Am.shape != (n, n) or n == 0:
        raise InputError("A", f"must be square with at least one state, got {Am.shape[0]}x{Am.shape[1]}")
    Bm = as_matrix("B", B, (n, None))
    m = Bm.shape[1]
    if m == 0:
        raise InputError("B", "has no inputs")
    T = check_dt("dt", dt, continuous_ok=False)
    Q, R, Nm = _weights(Q, R, N, n, m)
    A, B = Am, Bm
    s = n + m
    F = np.zeros((s, s))
    F[:n, :n], F[:n, n:] = A, B
    W = np.block([[Q, Nm], [Nm.T, R]])
    with np.errstate(over="ignore", invalid="ignore"):
        E = sla.expm(np.block([[-F.T, W], [np.zeros((s, s)), F]]) * T)
    Phi = E[s:, s:]
    with np.errstate(over="ignore", invalid="ignore"):
        J = Phi.T @ E[:s, s:]
    require_finite((E, J), A, T, what="the sampled problem (plant and cost)")
    J = 0.5 * (J + J.T)
    return Phi[:n, :n], Phi[:n, n:], J[:n, :n], J[n:, n:], J[:n, n:]


def lqrd(sys: Any, Q: Any, R: Any, dt: Any, N: Any = None) -> LQRDResult:
    r"""Discrete LQR equivalent to a continuous quadratic cost, for a ZOH-sampled plant (MATLAB ``lqrd``).

    The continuous plant is sampled with a zero-order hold and the continuous cost
    :math:`\int_0^\infty x^T Q x + u^T R u + 2 x^T N u \, dt` is replaced by the discrete cost
    that equals it exactly for piecewise-constant inputs (:func:`sampled_cost`); the gain is the
    stabilizing DARE solution of that problem (with its cross term ``Nd``, present even when
    ``N = 0``), :math:`u[k] = -K_d x[k]`. ``K_d`` is therefore the sampled-data state feedback
    of least continuous-time cost at the rate ``1/dt``, and tends to the continuous ``lqr`` gain
    as ``dt -> 0`` (Franklin, Powell & Workman 1998, sec. 9.4.4; MATLAB ``lqrd``, which cites
    the 2nd edition, pp. 439-440; Van Loan 1978 for the integrals).

    Parameters
    ----------
    sys : control.StateSpace, TransferFunction or (A, B, C[, D])
        The **continuous** plant; only ``A`` and ``B`` enter (the state is fed back).
    Q : array_like
        Continuous state weight, symmetric PSD (n x n, a length-n diagonal, or a scalar).
    R : array_like
        Continuous input weight, symmetric positive definite (m x m, a diagonal, or a scalar).
    dt : float
        Sampling period of the regulator (s), > 0.
    N : array_like, shape (n, m), optional
        Continuous cross weight; ``[[Q, N], [N^T, R]]`` must be PSD.

    Returns
    -------
    LQRDResult
        ``K`` (m x n), ``P`` (the DARE solution, MATLAB's ``S``), ``poles`` (of ``Ad - Bd K``),
        ``dt``, and the sampled problem ``Ad, Bd, Qd, Rd, Nd``.

    Raises
    ------
    InputError
        A discrete ``sys`` (``sys``), weights of the wrong shape or not (semi)definite (``Q``,
        ``R``, ``N``), ``dt`` not a positive finite number or so long that the sampled plant and
        cost overflow (``dt``: an unstable mode with ``e^(lambda dt)`` beyond the float range), a
        sampled plant that is not
        stabilizable (``(A, B)``: unstabilizable plant, or a rate that makes two modes alias,
        ``|Im(lambda_i - lambda_j)| T = 2 pi k``).

    Examples
    --------
    Double integrator, unit weights, sampled at 10 Hz; at 1 kHz the gain is within 0.1 % of
    the continuous ``lqr`` gain ``[1, 1.7321]``:

    >>> import control, numpy as np, lqgltr
    >>> P = control.ss([[0, 1], [0, 0]], [[0], [1]], [[1, 0]], 0)
    >>> res = lqgltr.lqrd(P, np.eye(2), 1.0, 0.1)
    >>> np.round(res.K, 4)
    array([[0.9178, 1.6364]])
    >>> bool(np.all(abs(res.poles) < 1)), res.dt
    (True, 0.1)
    >>> np.round(lqgltr.lqrd(P, np.eye(2), 1.0, 1e-3).K, 3)
    array([[0.999, 1.731]])
    """
    d = system_data("sys", sys, discrete=False)
    n, m, _ = d.shape
    if n == 0:
        raise InputError("sys", "has no states")
    if m == 0:
        raise InputError("sys", "has no inputs")
    T = check_dt("dt", dt, continuous_ok=False)
    Ad, Bd, Qd, Rd, Nd = sampled_cost(d.A, d.B, Q, R, T, N)
    res = lqr(Ad, Bd, Qd, Rd, Nd, dt=T)
    return LQRDResult(K=res.K, P=res.P, poles=res.poles, dt=T, Ad=Ad, Bd=Bd, Qd=Qd, Rd=Rd, Nd=Nd)
