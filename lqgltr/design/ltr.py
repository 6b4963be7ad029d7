r"""Loop transfer recovery (LQG/LTR) in the sense of MATLAB ``ltrsyn``, continuous or discrete.

Input side (Doyle & Stein 1979, 1981; Stein & Athans 1987)
----------------------------------------------------------
The *target feedback loop* is the state-feedback loop broken at the plant input,
:math:`L_T(s) = F (sI - A)^{-1} B`, with a stabilizing gain :math:`F` (e.g. from LQR). For
each :math:`\rho` a Kalman filter is designed with the fictitious process noise

.. math:: W_\rho = G W_0 G^T + \rho\, \bar B \bar B^T, \qquad V,

:math:`\bar B = [B\; B_d]` the squared-up input matrix when ``p > m`` (paper, sec. III: a
dummy column in ``B`` and a zero row in the LQR gain, so :math:`\bar B \bar F = B F` with
:math:`\bar F = [F; 0]`). The compensator :math:`K_\rho(s) = F(sI - A + BF + L_\rho C)^{-1}
L_\rho` (``u = -K_\rho y``) gives the loop :math:`L_\rho = K_\rho P`; for a square
minimum-phase (squared) plant :math:`L_\rho(j\omega) \to L_T(j\omega)` pointwise as
:math:`\rho \to \infty` (Doyle & Stein 1979, Theorem 1).

Output side is the dual: target :math:`C (sI - A)^{-1} F` with a filter gain :math:`F`, and
regulators from :math:`Q_\rho = G W_0 G^T + \rho\, \bar C^T \bar C`, :math:`R = V`.

Discrete time (Maciejowski 1985)
--------------------------------
For a discrete plant (``dt > 0``) the same equation feeds the discrete Riccati equation, the
target is :math:`F (zI - A)^{-1} B` with a discrete LQR gain, and the loops are evaluated on
:math:`z = e^{j\omega T}` up to the Nyquist frequency. Which compensator recovers
(J. M. Maciejowski, "Asymptotic recovery for discrete-time systems", IEEE TAC 30(6):602-605,
1985): with the **current (filtered) estimator**, ``u[k] = -F x[k|k]``, the loop
:math:`K_\rho(z) P(z)` tends to the target as :math:`\rho \to \infty` when the (squared) plant
is minimum phase in the z-plane (zeros inside the unit circle) and :math:`C \bar B` is
invertible (the filter's innovation gain then tends to :math:`\bar B (C \bar B)^{-1}`). With the
**predictor** estimator, ``u[k] = -F x[k|k-1]``, the compensator keeps a one-step delay and
recovery is not achieved in general, whatever :math:`\rho`. A zero-order-hold plant of a
continuous plant of relative degree ``r`` has ``r - 1`` sampling zeros; for ``r >= 3`` one of
them lies outside the unit circle at fast sampling (-3.73 for ``r = 3``; Astrom, Hagander &
Sternby, Automatica 20(1), 1984), and for ``r = 2`` it tends to ``-1`` on the circle, which
bounds how well recovery can hold near the Nyquist frequency (``docs/discrete.md``).

The recovery error :math:`e(\rho) = \max_\omega \bar\sigma[E_\rho]` of each loop of the sweep,
its meaning (loss of robustness, small-gain stability) and the choice of :math:`\rho` from it
are in :mod:`lqgltr.design.recovery`.

Structure: :func:`validate_ltr` (arguments -> :class:`LTRProblem`), :func:`recovery_gains`
(the LTR equation), :func:`sweep` (gains and error curves over rho), :func:`score_squaring`
and :func:`choose_squaring` (the squaring-up choice), :func:`assemble` (the result).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from lqgltr._lazy import lazy_module
from lqgltr._validate import as_matrix, as_vector, check_pd, check_psd, frequencies
from lqgltr.design._common import band_max, fmt_complex, loop_data, loop_ss
from lqgltr.design._family import family_curves, riccati_family
from lqgltr.design.lqg import compensator_matrices
from lqgltr.design.recovery import RhoChoice, choose_rho, recovery_error_curve
from lqgltr.design.riccati import KalmanResult, LQRResult, kalman, lqr
from lqgltr.design.squareup import _check_candidates, check_seed
from lqgltr.design.squareup import square_up as _square_up
from lqgltr.design.zeros import ZerosResult, sorted_zeros, transmission_zeros
from lqgltr.errors import InputError
from lqgltr.lti import FreqResponse as Response
from lqgltr.lti import SystemData, default_omega, stable_region, system_data, unmovable_modes

if TYPE_CHECKING:
    import control
else:  # loaded on first use: importing it costs about a second (docs/performance.md)
    control = lazy_module("control")

__all__ = [
    "LTRProblem",
    "LTRResult",
    "RhoChoice",
    "Sweep",
    "assemble",
    "choose_rho",
    "choose_squaring",
    "ltr",
    "ltr_with_lqg",
    "recovery_error_curve",
    "recovery_gains",
    "score_squaring",
    "sweep",
    "validate_ltr",
]

#: Largest ``rho * ||B||_2^2`` (``||C||_2^2`` at the output) accepted: beyond it the Riccati
#: solvers overflow or lose every digit against the sensor-noise (control) weight.
RHO_SCALE_MAX = 1e150


@dataclass(frozen=True, eq=False)
class LTRResult:
    """A loop-transfer-recovery sweep over ``rho``.

    Attributes
    ----------
    rho : ndarray
        Recovery parameters, ascending.
    controllers : sequence of control.StateSpace
        ``K_rho``, ``u = -K y``; m outputs x p inputs (real inputs/outputs only), inputs named
        as the plant's outputs and outputs as its inputs. Indexable and iterable like a tuple;
        each system is built when first read (:meth:`controller_matrices` gives the matrices).
    target_loop : control.StateSpace
        ``F (sI - A)^{-1} B`` (input side, m x m) or ``C (sI - A)^{-1} F`` (output, p x p).
    loops : sequence of control.StateSpace
        ``K_rho P`` (input side) or ``P K_rho`` (output side), one per ``rho``; they keep the
        plant's signal names (input side: the plant's inputs; output side: its outputs).
    recovery_error : ndarray
        ``max_w sigma_max(E_rho(jw))`` over ``omega``, one per ``rho``.
    error_curves : ndarray, shape (len(rho), len(omega))
        ``sigma_max(E_rho(jw))`` at every frequency.
    dummy_columns : ndarray or None
        ``Bd`` (input side, n x (p-m)) or ``Cd`` (output side, (m-p) x n); None if unsquared.
    squared_plant : control.StateSpace or None
        ``(A, [B Bd], C)`` or ``(A, B, [C; Cd])``.
    plant_zeros : ndarray
        Transmission zeros of the plant used for recovery (the squared plant when squared).
    filter_gains, state_gains : tuple of ndarray
        Per ``rho``: input side ``L_rho`` (n x p) and the target ``F`` (m x n); output side the
        target ``F`` (n x p) and ``K_rho`` (m x n).
    omega : ndarray
        The frequency band (rad/s) of the recovery error (below Nyquist for a discrete plant).
    side : str
        ``"input"`` or ``"output"``.
    plant : control.StateSpace
        The plant ``(A, B, C, 0)`` with its sample time and signal names.
    dt : float or None
        Sample time of a discrete design, None for continuous time.
    estimator : str or None
        Discrete designs: ``"current"`` or ``"predictor"`` estimator form of the compensators.
    innovation_gains : tuple of ndarray
        Discrete input side, current form: ``M_rho`` (n x p) per rho; empty otherwise.
    systems : sequence
        ``(target_loop, squared_plant, plant)``, built when first read (the three properties).
    zeros : ZerosResult or None
        The transmission zeros of the plant used for recovery (``plant_zeros`` with its normal
        rank).
    plant_system : SystemData or None
        :attr:`plant` as matrices (with its sample time and signal names), read without building
        the python-control system.
    """

    rho: np.ndarray
    controllers: Sequence[control.StateSpace]
    loops: Sequence[control.StateSpace]
    recovery_error: np.ndarray
    error_curves: np.ndarray
    dummy_columns: np.ndarray | None
    plant_zeros: np.ndarray
    filter_gains: tuple[np.ndarray, ...]
    state_gains: tuple[np.ndarray, ...]
    omega: np.ndarray
    side: str
    systems: _Systems = field(repr=False)  # target loop, squared plant (or None), plant
    dt: float | None = None
    estimator: str | None = None
    innovation_gains: tuple[np.ndarray, ...] = ()
    zeros: ZerosResult | None = field(default=None, repr=False)
    plant_system: SystemData | None = field(default=None, repr=False)

    @property
    def controller(self) -> control.StateSpace:
        """The compensator of the largest ``rho``."""
        return self.controllers[-1]

    @property
    def target_loop(self) -> control.StateSpace:
        """``F (sI - A)^{-1} B`` (input side, m x m) or ``C (sI - A)^{-1} F`` (output, p x p)."""
        return self.systems[0]

    @property
    def squared_plant(self) -> control.StateSpace | None:
        """``(A, [B Bd], C)`` or ``(A, B, [C; Cd])``; None if unsquared."""
        return self.systems[1]

    @property
    def plant(self) -> control.StateSpace:
        """The plant ``(A, B, C, 0)`` with its sample time and signal names."""
        return self.systems[2]

    def target_matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(A, B, C, D)`` of :attr:`target_loop` without building the system object."""
        return self.systems.matrices(0) if isinstance(self.systems, _Systems) else tuple(
            np.asarray(X, dtype=float) for X in (self.target_loop.A, self.target_loop.B, self.target_loop.C,
                                                 self.target_loop.D))

    def loop_system(self, i: int) -> SystemData:
        """``loops[i]`` as :class:`lqgltr.lti.SystemData` (the same matrices, period and signal
        names) without building the python-control system: what the frequency-response
        functions and plots read."""
        if isinstance(self.loops, _Systems) and self.loops.data_specs is not None:
            return self.loops.data(i)
        return system_data(f"loops[{i}]", self.loops[i])

    def target_system(self) -> SystemData:
        """:attr:`target_loop` as :class:`lqgltr.lti.SystemData`, without building the system."""
        if isinstance(self.systems, _Systems) and self.systems.data_specs is not None:
            return self.systems.data(0)
        return system_data("target_loop", self.target_loop)

    def controller_system(self, i: int) -> SystemData:
        """``controllers[i]`` as :class:`lqgltr.lti.SystemData` (inputs named as the plant's
        outputs, outputs as its inputs, the plant's period) without building the python-control
        system: what the missions and the margins tables read."""
        if isinstance(self.controllers, _Systems) and self.controllers.data_specs is not None:
            return self.controllers.data(i)
        return system_data(f"controllers[{i}]", self.controllers[i])

    def controller_matrices(self, i: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(Ak, Bk, Ck, Dk)`` of ``controllers[i]`` without building the system object."""
        return self.controllers.matrices(i) if isinstance(self.controllers, _Systems) else tuple(
            np.asarray(X, dtype=float) for X in (self.controllers[i].A, self.controllers[i].B,
                                                 self.controllers[i].C, self.controllers[i].D))


class _Systems(Sequence):
    """A read-only sequence of python-control systems, each built when first read.

    Building a ``control.StateSpace`` costs about 0.1 ms (signal-name processing), and an LTR
    sweep has ``2 len(rho) + 3`` of them of which a study reads one or two; ``specs[i]`` is
    ``(build, args, kwargs)`` (module-level callables, so the sequence pickles), or None for an
    absent system.
    """

    def __init__(self, specs: Sequence[tuple[Callable[..., Any], tuple[Any, ...], dict[str, Any]] | None],
                 data_specs: Sequence[tuple[Callable[..., SystemData], tuple[Any, ...]] | None] | None = None) -> None:
        self._specs = tuple(specs)
        self._built: list[Any] = [None] * len(self._specs)
        self.data_specs = None if data_specs is None else tuple(data_specs)
        self._data: list[SystemData | None] = [None] * len(self._specs)

    def __len__(self) -> int:
        return len(self._specs)

    def __getitem__(self, i: Any) -> Any:
        if isinstance(i, slice):
            return tuple(self[j] for j in range(*i.indices(len(self))))
        j = range(len(self._specs))[i]
        if self._built[j] is None and self._specs[j] is not None:
            build, args, kwargs = self._specs[j]
            self._built[j] = build(*args, **kwargs)
        return self._built[j]

    def data(self, i: int) -> SystemData:
        """System ``i`` as :class:`SystemData` from ``data_specs[i]`` (``(build, args)``), built
        when first read, without python-control."""
        j = range(len(self._specs))[i]
        if self._data[j] is None:
            build, args = self.data_specs[j]
            self._data[j] = build(*args)
        return self._data[j]

    def matrices(self, i: int) -> tuple[np.ndarray, ...]:
        """The first four arguments of ``specs[i]`` (the state-space matrices of a compensator, a
        loop's plant data excepted)."""
        return tuple(self._specs[range(len(self._specs))[i]][1][:4])

    def __repr__(self) -> str:
        return f"<{len(self)} systems>"


@dataclass(frozen=True, eq=False)
class LTRProblem:
    """Validated arguments of :func:`ltr` (see there for the meaning of each)."""

    plant: SystemData
    F: np.ndarray
    W: np.ndarray
    V: np.ndarray
    rho: np.ndarray
    side: str
    omega: np.ndarray
    target_poles: np.ndarray
    estimator: str | None

    @property
    def dt(self) -> float | None:
        return self.plant.dt

    @property
    def current(self) -> bool:
        """Discrete input-side design with the current (filtered) estimator."""
        return self.plant.dt is not None and self.estimator == "current"

    @property
    def nonsquare(self) -> bool:
        _, m, p = self.plant.shape
        return (p > m) if self.side == "input" else (m > p)


@dataclass(frozen=True, eq=False)
class Sweep:
    """Gains and recovery-error curves of one squaring over a set of ``rho``.

    ``gains[i] = (L, K, M)``: filter (predictor) gain, state-feedback gain and (discrete current
    form) the innovation gain, else None. ``curves`` is (len(rho), len(omega)).
    """

    rho: np.ndarray
    gains: tuple[tuple[np.ndarray, np.ndarray, np.ndarray | None], ...]
    curves: np.ndarray


def _square_weight(name: str, value: Any, k: int) -> np.ndarray:
    """A k x k weight given as a matrix, a length-k diagonal or a scalar (times identity)."""
    try:
        nd = np.ndim(value)
    except (TypeError, ValueError):
        nd = 2
    if nd == 0:
        scalar = as_vector(name, value, 1)[0]
        return scalar * np.eye(k)
    if nd == 1:
        return np.diag(as_vector(name, value, k))
    return as_matrix(name, value, (k, k))


def _noise_weight(name: str, W0: Any, G: Any, n: int) -> np.ndarray:
    if G is None:
        return check_psd(name, _square_weight(name, W0, n))
    Gm = as_matrix("G", G, (n, None))
    W = check_psd(name, _square_weight(name, W0, Gm.shape[1]))
    return Gm @ W @ Gm.T


def _target_gain(F: Any) -> Any:
    if isinstance(F, LQRResult):
        return F.K
    if isinstance(F, KalmanResult):
        return F.L
    return F


def _same_time_domain(F: Any, dt: float | None) -> None:
    """Refuse a target designed in the other time domain (a continuous LQR on a sampled plant)."""
    if not isinstance(F, (LQRResult, KalmanResult)) or F.dt == dt:
        return
    kind = "LQRResult" if isinstance(F, LQRResult) else "KalmanResult"
    if dt is None:
        raise InputError("F", f"is a discrete {kind} (dt={F.dt}) but the plant is continuous; design the "
                              "target on the continuous plant")
    if F.dt is None:
        raise InputError("F", f"is a continuous {kind} but the plant is sampled (dt={dt}); design the target "
                              "on the sampled plant (lqr(plant_d, ...)) or use lqrd for a continuous cost")
    raise InputError("F", f"was designed at dt={F.dt} but the plant has dt={dt}")


def _check_rho(rho: Any) -> np.ndarray:
    rho_v = as_vector("rho", rho)
    if rho_v.size == 0:
        raise InputError("rho", "needs at least one value")
    if np.any(rho_v < 0):
        raise InputError("rho", f"values must be >= 0, got {rho_v.min():.3g}")
    rho_v = np.sort(rho_v)
    if np.any(np.diff(rho_v) == 0):
        raise InputError("rho", "values must be distinct")
    return rho_v


def validate_ltr(plant: Any, F: Any, W0: Any, V: Any, rho: Any, side: str = "input", G: Any = None,
                 omega: Any = None, *, estimator: str | None = None) -> LTRProblem:
    """Check every argument of :func:`ltr` and return them as matrices (:class:`LTRProblem`).

    Raises
    ------
    InputError
        Named after the argument at fault (see :func:`ltr`).
    """
    d = system_data("plant", plant)
    A, B, C, D = d.A, d.B, d.C, d.D
    n, m, p = d.shape
    if n == 0:
        raise InputError("plant", "has no states")
    if np.any(D != 0):
        raise InputError("plant", "D must be zero (LTR needs a strictly proper plant)")
    if side not in ("input", "output"):
        raise InputError("side", f"must be 'input' or 'output', got {side!r}")
    if d.dt is None:
        if estimator is not None:
            raise InputError("estimator", "only for a discrete plant (the continuous filter has one form)")
        form = None
    else:
        form = "current" if estimator is None else estimator
        if form not in ("current", "predictor"):
            raise InputError("estimator", f"must be 'current' or 'predictor', got {estimator!r}")
        if side == "output" and form == "current":
            if estimator is not None:
                raise InputError("estimator", "the discrete output side recovers with the predictor form only")
            form = "predictor"
    rho_v = _check_rho(rho)
    _same_time_domain(F, d.dt)
    F = _target_gain(F)
    inp = side == "input"
    # input side: F is m x n, V is p x p, needs p >= m; the output side is the dual
    Fm = as_matrix("F", F, (m, n) if inp else (n, p))
    W = _noise_weight("W0", W0, G, n)
    Vm = check_pd("V", _square_weight("V", V, p if inp else m))
    if (p < m) if inp else (m < p):
        need, other = ("p >= m", "output") if inp else ("m >= p", "input")
        raise InputError("plant", f"{side}-side LTR needs {need}, got p={p}, m={m}; use side='{other}'")
    target_poles = np.linalg.eigvals(A - B @ Fm if inp else A - Fm @ C)
    scale = float(np.linalg.norm(B if inp else C, 2)) ** 2
    if not np.isfinite(rho_v[-1] * max(scale, 1.0)) or rho_v[-1] * max(scale, 1.0) > RHO_SCALE_MAX:
        raise InputError("rho", f"{rho_v[-1]:.3g} is too large: rho * ||{'B' if side == 'input' else 'C'}||^2 "
                                f"must stay below {RHO_SCALE_MAX:.0e} for the Riccati solver")
    if unmovable_modes(A, B, d.dt).size:
        raise InputError("plant", "(A, B) is not stabilizable")
    if unmovable_modes(A.T, C.T, d.dt).size:
        raise InputError("plant", "(A, C) is not detectable")
    if not np.all(stable_region(target_poles, d.dt)):
        worst = target_poles[np.argmax(target_poles.real if d.dt is None else np.abs(target_poles))]
        raise InputError("F", f"the target loop is not stabilizing (closed-loop pole {fmt_complex(worst)})")
    if omega is None:
        zp = sorted_zeros(A, B, C, np.zeros((p, m)))  # the values only (no normal-rank test)
        om = default_omega(np.concatenate([np.linalg.eigvals(A), target_poles]), zp, d.dt)
    else:
        om = frequencies("omega", omega, positive=True)  # 1 to MAX_FREQUENCIES values > 0
        if d.dt is not None and np.any(om >= np.pi / d.dt):
            raise InputError("omega", f"frequencies must lie below the Nyquist frequency pi/dt = {np.pi / d.dt:.4g} rad/s")
    return LTRProblem(plant=d, F=Fm, W=W, V=Vm, rho=rho_v, side=side, omega=om,
                      target_poles=target_poles, estimator=form)


def recovery_gains(prob: LTRProblem, extra: np.ndarray | None, rho: float
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    r"""Gains ``(L, K, M)`` of the LTR compensator at one ``rho``.

    The LTR equation (Doyle & Stein 1979, eq. (6); Maciejowski 1985 in discrete time):
    input side :math:`W_\rho = W_0 + \rho \bar B \bar B^T` for the Kalman filter with the
    target ``K = F``; output side :math:`Q_\rho = Q_0 + \rho \bar C^T \bar C` for the regulator
    with the target filter ``L = F``. The detectability / stabilizability test was done once in
    :func:`validate_ltr`, so the Riccati solves skip it (``check=False``).
    """
    d = prob.plant
    T = d.dt
    if prob.side == "input":
        Bb = d.B if extra is None else np.hstack([d.B, extra])
        kf = kalman(d.A, d.C, prob.W + rho * (Bb @ Bb.T), prob.V, dt=T, check=False)  # W_rho = W0 + rho B̄ B̄ᵀ
        return kf.L, prob.F, (kf.M if prob.current else None)
    Cb = d.C if extra is None else np.vstack([d.C, extra])
    reg = lqr(d.A, d.B, prob.W + rho * (Cb.T @ Cb), prob.V, dt=T, check=False)  # Q_rho = Q0 + rho C̄ᵀ C̄
    return prob.F, reg.K, None


class _Loops:
    """Plant and target frequency responses on ``omega``, reused by every sweep."""

    def __init__(self, prob: LTRProblem, omega: np.ndarray) -> None:
        d = prob.plant
        n, m, p = d.shape
        self.omega = omega
        self.P = Response(d.A, d.B, d.C, d.D, d.dt)(omega)  # (k, p, m)
        if prob.side == "input":
            self.LT = Response(d.A, d.B, prob.F, np.zeros((m, m)), d.dt)(omega)
        else:
            self.LT = Response(d.A, prob.F, d.C, np.zeros((p, p)), d.dt)(omega)

    def error(self, prob: LTRProblem, gains: tuple[np.ndarray, np.ndarray, np.ndarray | None]) -> np.ndarray:
        d = prob.plant
        L, K, M = gains
        Ak, Bk, Ck, Dk = compensator_matrices(d.A, d.B, d.C, d.D, K, L, current=M is not None, M=M)
        Kjw = Response(Ak, Bk, Ck, Dk, d.dt)(self.omega)  # (k, m, p)
        Ljw = Kjw @ self.P if prob.side == "input" else self.P @ Kjw
        return recovery_error_curve(self.LT, Ljw, prob.side)

    def errors(self, prob: LTRProblem, gains: tuple[tuple[np.ndarray, np.ndarray, np.ndarray | None], ...]
               ) -> np.ndarray:
        """:meth:`error` of every gain set, the modal ones at once
        (:func:`lqgltr.design._family.family_curves`), the others one by one."""
        d = prob.plant
        out = np.full((len(gains), self.omega.size), np.nan)
        if not gains:
            return out
        done = np.zeros(len(gains), dtype=bool)
        if np.all(np.isfinite(self.P)) and np.all(np.isfinite(self.LT)):
            mats = [compensator_matrices(d.A, d.B, d.C, d.D, K, L, current=M is not None, M=M) for L, K, M in gains]
            stacks = tuple(np.stack([mk[j] for mk in mats]) for j in range(4))
            s = 1j * self.omega if d.dt is None else np.exp(1j * self.omega * d.dt)
            out, done = family_curves(stacks, self.P, self.LT, s, prob.side)
        for i in np.nonzero(~done)[0]:
            out[i] = self.error(prob, gains[i])
        return out


def _family_gains(prob: LTRProblem, extra: np.ndarray | None, rhos: np.ndarray
                  ) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray | None], ...]:
    """:func:`recovery_gains` of every ``rho`` at once: the Riccati equations of the family are
    solved together (:func:`lqgltr.design._family.riccati_family`); a ``rho`` whose batched
    solution is not accepted is solved by :func:`recovery_gains` (SciPy, and its diagnosis)."""
    d = prob.plant
    if prob.side == "input":
        Bb = d.B if extra is None else np.hstack([d.B, extra])
        Ws = prob.W[None] + rhos[:, None, None] * (Bb @ Bb.T)[None]  # W_rho = W0 + rho B̄ B̄ᵀ
        P, LT, ok = riccati_family(d.A.T, d.C.T, 0.5 * (Ws + np.swapaxes(Ws, 1, 2)), prob.V, d.dt)
    else:
        Cb = d.C if extra is None else np.vstack([d.C, extra])
        Qs = prob.W[None] + rhos[:, None, None] * (Cb.T @ Cb)[None]  # Q_rho = Q0 + rho C̄ᵀ C̄
        P, Kr, ok = riccati_family(d.A, d.B, 0.5 * (Qs + np.swapaxes(Qs, 1, 2)), prob.V, d.dt)
    out = []
    for i, r in enumerate(rhos):
        if not ok[i]:
            out.append(recovery_gains(prob, extra, float(r)))
        elif prob.side == "output":
            out.append((prob.F, Kr[i], None))
        else:
            M = None
            if prob.current:  # the innovation gain of the current estimate, as kalman() gives it
                M = np.linalg.solve(d.C @ P[i] @ d.C.T + prob.V, d.C @ P[i]).T
            out.append((LT[i].T, prob.F, M))
    return tuple(out)


def sweep(prob: LTRProblem, extra: np.ndarray | None, rhos: np.ndarray | None = None,
          omega: np.ndarray | None = None, *, loops: _Loops | None = None) -> Sweep:
    """Gains and recovery-error curves of the squaring ``extra`` over ``rhos`` (default: all)."""
    rhos = prob.rho if rhos is None else np.asarray(rhos, dtype=float)
    if loops is None:
        loops = _Loops(prob, prob.omega if omega is None else omega)
    gains = _family_gains(prob, extra, rhos)
    curves = loops.errors(prob, gains).reshape(len(rhos), loops.omega.size)
    return Sweep(rho=rhos, gains=gains, curves=curves)


def _probe(prob: LTRProblem, k: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """Few rho (log-spread over the sweep, the largest included) and a coarse grid for scoring."""
    r = prob.rho
    probe = r[np.unique(np.linspace(0, r.size - 1, min(k, r.size)).round().astype(int))]
    om = prob.omega
    coarse = om[np.unique(np.linspace(0, om.size - 1, min(om.size, 80)).round().astype(int))]
    return probe, coarse


def score_squaring(prob: LTRProblem, extra: np.ndarray, probe: np.ndarray, loops: _Loops) -> float:
    """Mean over the probe rho of the band-maximum recovery error of the squaring ``extra``."""
    return float(np.nanmean(band_max(sweep(prob, extra, probe, loops=loops).curves)))


def choose_squaring(prob: LTRProblem, square_up: Any, *, candidates: int, seed: int) -> np.ndarray | None:
    """The dummy columns (rows) used for recovery: ``"auto"`` (scored), explicit, or None.

    ``"auto"`` builds ``candidates`` squarings with :func:`lqgltr.design.squareup.square_up`
    and keeps the one with the lowest :func:`score_squaring` on a coarse grid (80 points) and
    three rho of the sweep; the plant and target responses on that grid are computed once.
    """
    d = prob.plant
    n, m, p = d.shape
    if not prob.nonsquare:
        if square_up is not None and not isinstance(square_up, str):
            raise InputError("square_up", "the plant is already square on this side; pass 'auto' or None")
        if isinstance(square_up, str) and square_up != "auto":
            raise InputError("square_up", f"must be 'auto', an array or None, got {square_up!r}")
        return None
    if square_up is None:
        return None
    if isinstance(square_up, str):
        if square_up != "auto":
            raise InputError("square_up", f"must be 'auto', an array or None, got {square_up!r}")
        probe, coarse = _probe(prob)
        loops = _Loops(prob, coarse)
        try:
            return _square_up(d.A, d.B, d.C, side=prob.side, seed=seed, candidates=candidates,
                              score=lambda X: score_squaring(prob, X, probe, loops),
                              require_minimum_phase=False, dt=d.dt)
        except InputError as exc:
            raise InputError("square_up", f"automatic squaring-up failed ({exc})") from None
    shape = (n, p - m) if prob.side == "input" else (m - p, n)
    return as_matrix("square_up", square_up, shape)


def assemble(prob: LTRProblem, extra: np.ndarray | None, sw: Sweep, zeros: ZerosResult) -> LTRResult:
    """The :class:`LTRResult` of a full sweep (compensators, loops and target with signal names;
    their ``control.StateSpace`` objects are built when first read)."""
    d = prob.plant
    n, m, p = d.shape
    extra_dt = () if d.dt is None else (d.dt,)
    klabels: dict[str, Any] = {}
    if d.output_labels:
        klabels["inputs"] = list(d.output_labels)
    if d.input_labels:
        klabels["outputs"] = list(d.input_labels)
    comps, comp_data, loops, loop_datas = [], [], [], []
    for L, K, M in sw.gains:
        mats = compensator_matrices(d.A, d.B, d.C, d.D, K, L, current=M is not None, M=M)
        comps.append((_ss, (*mats, *extra_dt), klabels))
        comp_data.append((SystemData, (*mats, d.dt, d.output_labels, d.input_labels)))
        loops.append((loop_ss, (d, mats, prob.side), {}))
        loop_datas.append((loop_data, (d, mats, prob.side)))
    if prob.side == "input":
        labels = tuple(d.input_labels) if d.input_labels else None
        target_mats = (d.A, d.B, prob.F, np.zeros((m, m)))
    else:
        labels = tuple(d.output_labels) if d.output_labels else None
        target_mats = (d.A, prob.F, d.C, np.zeros((p, p)))
    names = {"inputs": list(labels), "outputs": list(labels)} if labels else {}
    target = (_ss, (*target_mats, *extra_dt), names)
    target_data = (SystemData, (*target_mats, d.dt, labels, labels))
    if extra is None:
        squared = None
    elif prob.side == "input":
        squared = (_ss, (d.A, np.hstack([d.B, extra]), d.C, np.zeros((p, p)), *extra_dt), {})
    else:
        squared = (_ss, (d.A, d.B, np.vstack([d.C, extra]), np.zeros((m, m)), *extra_dt), {})
    return LTRResult(
        rho=sw.rho,
        controllers=_Systems(comps, comp_data),
        loops=_Systems(loops, loop_datas),
        recovery_error=band_max(sw.curves),
        error_curves=sw.curves,
        dummy_columns=extra,
        plant_zeros=zeros.zeros,
        filter_gains=tuple(g[0] for g in sw.gains),
        state_gains=tuple(g[1] for g in sw.gains),
        omega=prob.omega,
        side=prob.side,
        systems=_Systems([target, squared, (d.ss, (), {})], [target_data, None, None]),
        dt=d.dt,
        estimator=prob.estimator,
        innovation_gains=tuple(g[2] for g in sw.gains) if prob.current else (),
        zeros=zeros,
        plant_system=d,
    )


def _ss(*args: Any, **kwargs: Any) -> control.StateSpace:
    """``control.ss`` looked up when a system is built (python-control is imported on first use)."""
    return control.ss(*args, **kwargs)


def _squaring_and_zeros(prob: LTRProblem, square_up: Any, candidates: int, seed: int
                        ) -> tuple[np.ndarray | None, ZerosResult]:
    """The squaring of :func:`ltr` and the zeros of the squared plant (warning when some are
    non-minimum-phase; refusing a degenerate squared plant)."""
    extra = choose_squaring(prob, square_up, candidates=candidates, seed=seed)
    d = prob.plant
    side = prob.side
    if extra is None:
        Bs, Cs = d.B, d.C
    elif side == "input":
        Bs, Cs = np.hstack([d.B, extra]), d.C
    else:
        Bs, Cs = d.B, np.vstack([d.C, extra])
    zres = replace(transmission_zeros((d.A, Bs, Cs)), dt=d.dt)
    if extra is not None and zres.degenerate:
        raise InputError(
            "square_up", f"the dummy {'columns' if side == 'input' else 'rows'} give a degenerate squared "
            f"plant (normal rank {zres.normal_rank} < {max(d.shape[1], d.shape[2])})"
        )
    bad = zres.rhp() if d.dt is None else zres.zeros[np.abs(zres.zeros) >= 1]
    if bad.size:
        where = "" if d.dt is None else " (outside the unit circle)"
        warnings.warn(
            f"plant: non-minimum-phase zeros {fmt_complex(bad)}{where}; LTR cannot fully recover the target loop",
            UserWarning,
            stacklevel=3,
        )
    return extra, zres


def ltr_with_lqg(plant: Any, F: Any, W0: Any, V: Any, rho: Any, side: str = "input", G: Any = None,
                 square_up: Any = "auto", *, candidates: int = 4, seed: int = 0,
                 estimator: str | None = None) -> tuple[LTRResult, LTRResult]:
    """``ltr(plant, F, W0, V, rho, ...)`` and the plain-LQG design ``ltr(..., [0.0], square_up=
    <its dummy columns>, omega=<its grid>)`` from one validation and one batched sweep.

    The numbers are those of the two :func:`ltr` calls (the arguments are validated once: the
    plain-LQG call differs only in ``rho = [0]``); a study designs both (:mod:`lqgltr.study`).
    """
    ncand = _check_candidates(candidates)
    seed = check_seed("seed", seed)
    prob = validate_ltr(plant, F, W0, V, rho, side, G, None, estimator=estimator)
    extra, zres = _squaring_and_zeros(prob, square_up, ncand, seed)
    zero = np.zeros(1)
    sw = sweep(prob, extra, np.concatenate([zero, prob.rho]))
    res = assemble(prob, extra, Sweep(rho=prob.rho, gains=sw.gains[1:], curves=sw.curves[1:]), zres)
    lqg = assemble(replace(prob, rho=zero), extra, Sweep(rho=zero, gains=sw.gains[:1], curves=sw.curves[:1]), zres)
    return res, lqg


def ltr(
    plant: Any,
    F: Any,
    W0: Any,
    V: Any,
    rho: Any,
    side: str = "input",
    G: Any = None,
    square_up: Any = "auto",
    omega: Any = None,
    *,
    candidates: int = 4,
    seed: int = 0,
    estimator: str | None = None,
) -> LTRResult:
    r"""Loop transfer recovery sweep (Doyle & Stein 1979/1981; MATLAB ``ltrsyn``; Maciejowski 1985).

    Parameters
    ----------
    plant : control.StateSpace, TransferFunction or (A, B, C[, D])
        Strictly proper plant (``D = 0``), ``(A, B)`` stabilizable, ``(A, C)`` detectable;
        continuous, or discrete (``dt > 0``: the z-domain design of the module docstring).
    F : array_like, LQRResult or KalmanResult
        Input side: target state-feedback gain (m x n, ``A - B F`` stable, e.g.
        ``lqr(...).K``). Output side: target filter gain (n x p, ``A - F C`` stable). Discrete
        plants need a discrete gain (``lqr(sys_d, Q, R)``).
    W0 : array_like or float
        Input side: nominal process-noise intensity (n x n, or k x k through ``G``).
        Output side: nominal state weight ``Q0`` (same shapes, entering as ``G Q0 G^T``).
        Symmetric PSD; a vector is a diagonal, a scalar a multiple of the identity.
    V : array_like or float
        Input side: sensor-noise intensity (p x p); output side: control weight ``R`` (m x m).
        Symmetric positive definite; vectors and scalars as for ``W0``.
    rho : array_like
        Recovery parameters ``>= 0`` (sorted ascending in the result; duplicates refused).
    side : {"input", "output"}
        Where the loop is broken and recovered.
    G : array_like, optional
        n x k matrix through which ``W0`` enters: ``G W0 G^T``.
    square_up : "auto", ndarray or None
        ``"auto"``: dummy columns (rows) from :func:`lqgltr.design.squareup.square_up`, the best
        of ``candidates`` by mean recovery error over three ``rho`` of the sweep on a coarse
        grid; an explicit ``Bd`` (n x (p - m)) or ``Cd`` ((m - p) x n); or ``None`` (no
        squaring; recovery is then not guaranteed for non-square plants).
    omega : array_like, optional
        Frequencies (rad/s, > 0, below Nyquist for a discrete plant) of the recovery error;
        default a grid two decades around the poles of the plant and of the target loop and
        the plant zeros (discrete: their s-plane equivalents, capped at Nyquist).
    candidates : int
        Number of square-up candidates tried by ``square_up="auto"``.
    seed : int
        Seed of the square-up construction (a non-negative integer).
    estimator : {"current", "predictor"}, optional
        Discrete plants only: the estimator form of the compensators (default ``"current"``,
        the form that recovers; the output side uses the predictor form).

    Returns
    -------
    LTRResult

    Raises
    ------
    InputError
        Shapes, NaN/inf, weights that are not symmetric PSD/PD, ``D != 0``, (A, B) not
        stabilizable, (A, C) not detectable, a target gain that is not stabilizing, fewer
        outputs than inputs at the input (fewer inputs than outputs at the output), a
        degenerate squared plant, ``rho`` out of range, ``estimator`` with a continuous plant.

    Warns
    -----
    UserWarning
        Non-minimum-phase (squared) plant: the zeros are named; LTR cannot fully recover.

    Examples
    --------
    Doyle & Stein (1979): ``P = (s + 2)/((s + 1)(s + 3))``, target ``F = [50, 10]``, nominal
    noise through ``G = [35, -61]^T``:

    >>> import numpy as np
    >>> A, B, C = [[0, 1], [-3, -4]], [[0], [1]], [[2, 1]]
    >>> res = ltr((A, B, C), [[50, 10]], 1.0, 1.0, [0, 1e4, 1e8], G=[[35], [-61]])
    >>> np.round(res.filter_gains[0].ravel(), 1)  # the published Kalman gain [30, -50]
    array([ 30., -50.])
    >>> bool(res.recovery_error[-1] < 1e-3 * res.recovery_error[0])
    True
    """
    ncand = _check_candidates(candidates)
    seed = check_seed("seed", seed)
    prob = validate_ltr(plant, F, W0, V, rho, side, G, omega, estimator=estimator)
    extra, zres = _squaring_and_zeros(prob, square_up, ncand, seed)
    return assemble(prob, extra, sweep(prob, extra), zres)
