"""Margins table of the design output: LQR target vs LQG vs LQG/LTR, at the plant input and output.

For every named loop the table lists, per channel, the loop-at-a-time classical margins
(:func:`lqgltr.analysis.margins.loop_margins`) and disk margins, and per side one row with the
multiloop disk margin (:func:`lqgltr.analysis.diskmargin.disk_margins`) and the guaranteed
``sigma_min(I + L)`` margins (:func:`lqgltr.analysis.guaranteed.guaranteed_margins`). The LQR
target loop ``F (sI - A)^{-1} B`` (Doyle & Stein 1981, eq. (21); Okamoto et al. 2004, Sec. III
"target feedback loop") exists only at the plant input.

:func:`check_lqr_guarantees` checks a state-feedback loop against the LQR guarantees
(Safonov & Athans, "Gain and phase margin for multiloop LQG regulators", IEEE TAC 22(2), 1977):
with diagonal ``R``, every channel has ``GM ⊇ [1/2, inf)`` and ``PM >= 60 deg``, and the return
difference satisfies ``sigma_min(R^{1/2} (I + L) R^{-1/2}) >= 1`` (Kalman's inequality).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from lqgltr._validate import as_matrix, check_pd
from lqgltr.analysis.diskmargin import disk_margins
from lqgltr.analysis.guaranteed import guaranteed_margins
from lqgltr.analysis.loopsens import series_data
from lqgltr.analysis.margins import loop_margins, sensitivity
from lqgltr.analysis.sigma import peak_gain
from lqgltr.design.riccati import LQRResult
from lqgltr.errors import InputError
from lqgltr.lti import SystemData, same_dt, sampled_ss_data, ss_data

if TYPE_CHECKING:  # annotations only: importing it costs about a second (docs/performance.md)
    import control

__all__ = [
    "MarginsRow",
    "MarginsTable",
    "check_lqr_guarantees",
    "margins_table",
    "state_feedback_data",
    "state_feedback_loop",
]

SIDES = ("input", "output")


@dataclass(frozen=True)
class MarginsRow:
    """One row: a channel of a loop (``channel`` = its label) or the multiloop row (``"all"``).

    Classical fields (``gm_*``, ``pm*``, ``delay_margin``) are ``nan`` on multiloop rows; the
    guaranteed ``sigma_min`` fields are ``nan`` on channel rows.
    """

    loop: str
    side: str
    channel: str
    stable: bool
    gm_lower: float
    gm_upper: float
    gm_lower_frequency: float
    gm_upper_frequency: float
    phase_margin: float
    pm_frequency: float
    delay_margin: float
    disk_alpha: float
    disk_gm_lower: float
    disk_gm_upper: float
    disk_phase_margin: float
    disk_frequency: float
    sigma_min_I_plus_L: float
    guaranteed_gm_lower: float
    guaranteed_gm_upper: float
    guaranteed_pm: float


#: Significant digits of the frequency of the disk-margin minimum in JSON. The location of the
#: minimum of a flat curve is known only to ~sqrt(round-off): it moves by up to 4e-6 (relative)
#: from one BLAS kernel to another, while the margin at it agrees to 1e-9.
DISK_FREQUENCY_DIGITS = 4


def _json(x: Any) -> Any:
    if isinstance(x, float):
        if math.isnan(x):
            return None
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
    return x


@dataclass(frozen=True)
class MarginsTable:
    """Rows of :func:`margins_table` in the order loops x sides x (channels, multiloop)."""

    rows: tuple[MarginsRow, ...]
    skew: float

    @property
    def loops(self) -> tuple[str, ...]:
        """Loop names in table order."""
        return tuple(dict.fromkeys(r.loop for r in self.rows))

    def select(
        self, loop: str | None = None, side: str | None = None, channel: str | None = None
    ) -> tuple[MarginsRow, ...]:
        """Rows matching the given loop name, side and channel label (``None`` = any)."""
        return tuple(
            r
            for r in self.rows
            if (loop is None or r.loop == loop)
            and (side is None or r.side == side)
            and (channel is None or r.channel == channel)
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly dict: ``inf`` -> ``"inf"``, ``nan`` -> ``None``; ``disk_frequency`` to
        :data:`DISK_FREQUENCY_DIGITS` significant digits."""
        return {
            "skew": self.skew,
            "columns": list(MarginsRow.__dataclass_fields__),
            "rows": [{k: _json(float(f"{v:.{DISK_FREQUENCY_DIGITS}g}") if k == "disk_frequency" else v)
                      for k, v in asdict(r).items()} for r in self.rows],
        }


def state_feedback_loop(P: Any, F: Any) -> control.StateSpace:
    """:func:`state_feedback_data` as a :class:`control.StateSpace`."""
    return state_feedback_data(P, F).ss()


def state_feedback_data(P: Any, F: Any) -> SystemData:
    """LQR loop broken at the plant input, ``L(s) = F (sI - A)^{-1} B`` (``u = -F x``); for a
    discrete plant ``L(z) = F (zI - A)^{-1} B`` with the plant's ``dt``.

    Parameters
    ----------
    P : StateSpace, TransferFunction or (A, B, C[, D])
        Plant (only ``A`` and ``B`` are used).
    F : array_like, shape (m, n), or LQRResult
        State-feedback gain; an :class:`~lqgltr.design.riccati.LQRResult` must have been
        designed in the plant's time domain (same ``dt``).

    Returns
    -------
    lqgltr.lti.SystemData
        ``(A, B, F, 0)`` with the plant's ``dt`` (:func:`state_feedback_loop`: the same loop as
        a python-control system); the margins table reads it without python-control.
    """
    A, B, _, _, dt = sampled_ss_data("P", P)
    n, m = B.shape
    if isinstance(F, LQRResult):
        if F.dt != dt:
            raise InputError("F", f"is an LQRResult with dt={F.dt} but the plant has dt={dt}")
        F = F.K
    return SystemData(A, B, as_matrix("F", F, (m, n)), np.zeros((m, m)), dt)


def _labels(sys: Any, attr: str, k: int, prefix: str) -> list[str]:
    lab = getattr(sys, attr, None)
    if isinstance(lab, (list, tuple)) and len(lab) == k:
        return [str(x) for x in lab]
    return [f"{prefix}[{i}]" for i in range(k)]


def _rows(
    name: str, side: str, L: Any, labels: list[str], skew: float, omega: Any
) -> list[MarginsRow]:
    nan = math.nan
    cm = loop_margins(L)
    dm = disk_margins(L, skew=skew, omega=omega)
    gm = guaranteed_margins(L, omega=omega)
    rows = []
    for c, d, lab in zip(cm, dm.loop_at_a_time, labels):
        rows.append(
            MarginsRow(
                name,
                side,
                lab,
                c.stable,
                c.gain_margin[0],
                c.gain_margin[1],
                c.gm_frequency[0],
                c.gm_frequency[1],
                c.phase_margin,
                c.pm_frequency,
                c.delay_margin_seconds,
                d.alpha,
                d.gain_margin[0],
                d.gain_margin[1],
                d.phase_margin,
                d.frequency,
                nan,
                nan,
                nan,
                nan,
            )
        )
    mm = dm.multiloop
    rows.append(
        MarginsRow(
            name,
            side,
            "all",
            dm.stable,
            nan,
            nan,
            nan,
            nan,
            nan,
            nan,
            nan,
            mm.alpha,
            mm.gain_margin[0],
            mm.gain_margin[1],
            mm.phase_margin,
            mm.frequency,
            gm.beta_S,
            gm.gain_margin_S[0],
            gm.gain_margin_S[1],
            gm.phase_margin_S,
        )
    )
    return rows


def margins_table(
    P: Any,
    controllers: dict[str, Any],
    F: Any = None,
    *,
    skew: float = 0.0,
    sides: tuple[str, ...] = SIDES,
    omega: Any = None,
) -> MarginsTable:
    """Margins of several loops around one plant, side by side (the design-output table).

    Parameters
    ----------
    P : StateSpace, TransferFunction or (A, B, C[, D])
        Plant, p outputs x m inputs.
    controllers : dict of str -> StateSpace or None
        Named compensators ``K`` (m outputs x p inputs, ``u = -K y``), e.g.
        ``{"LQR target": None, "LQG (rho=0)": K0, "LQG/LTR (rho=1e-6)": K}``. ``None`` names the
        LQR target loop ``F (sI - A)^{-1} B``, which needs ``F`` and is reported at the input only.
    F : array_like, optional
        LQR gain (m x n) for the target loop.
    skew : float
        Disk-margin skew (Seiler, Packard & Gahinet 2020).
    sides : tuple of {"input", "output"}
        Loop-breaking points: input ``L_i = K P``, output ``L_o = P K``.
    omega : array_like, optional
        Frequency grid used to start every peak search.

    Returns
    -------
    MarginsTable
    """
    if not isinstance(controllers, dict) or not controllers:
        raise ValueError("controllers: must be a non-empty dict of name -> StateSpace or None")
    bad = [s for s in sides if s not in SIDES]
    if bad or not sides:
        raise ValueError(f"sides: must be a non-empty subset of {SIDES}, got {sides!r}")
    *Pd, dt = sampled_ss_data("P", P)
    p, m = Pd[3].shape
    in_lab = _labels(P, "input_labels", m, "u")
    out_lab = _labels(P, "output_labels", p, "y")
    rows: list[MarginsRow] = []
    for name, K in controllers.items():
        if not isinstance(name, str) or not name:
            raise ValueError(f"controllers: names must be non-empty strings, got {name!r}")
        if K is None:
            if F is None:
                raise ValueError(
                    f"F: needed for the state-feedback loop {name!r} (controller None)"
                )
            if "input" in sides:
                rows += _rows(name, "input", state_feedback_data(P, F), in_lab, skew, omega)
            continue
        *Kd, dtK = sampled_ss_data(f"controllers[{name!r}]", K)
        same_dt(f"controllers[{name!r}]", dtK, "P", dt)
        if Kd[3].shape != (m, p):
            raise ValueError(
                f"controllers[{name!r}]: must have {m} outputs x {p} inputs for this plant, "
                f"got {Kd[3].shape[0]}x{Kd[3].shape[1]}"
            )
        if "input" in sides:
            Li = SystemData(*series_data(Pd, Kd), dt)  # the loops as matrices: no python-control
            rows += _rows(name, "input", Li, in_lab, skew, omega)
        if "output" in sides:
            Lo = SystemData(*series_data(Kd, Pd), dt)
            rows += _rows(name, "output", Lo, out_lab, skew, omega)
    return MarginsTable(tuple(rows), float(skew))


def check_lqr_guarantees(L: Any, *args: Any, tol: float = 1e-6) -> tuple[str, ...]:
    """Violations of the LQR robustness guarantees by a state-feedback loop (empty if none).

    Call as ``check_lqr_guarantees(L, R[, tol])`` or ``check_lqr_guarantees(P, res, R[, tol])``
    with ``res`` an :class:`~lqgltr.design.riccati.LQRResult` of the plant ``P`` (the loop is
    then :func:`state_feedback_loop` ``(P, res)``).

    Parameters
    ----------
    L : StateSpace
        ``F (sI - A)^{-1} B`` with ``F`` the LQR gain (see :func:`state_feedback_loop`), or the
        plant ``P`` when an ``LQRResult`` follows.
    R : array_like
        Input weight of the LQR design (m x m, positive definite).
    tol : float
        Relative slack for round-off.

    Returns
    -------
    tuple of str
        One message per violated guarantee. The checks: stable closed loop; Kalman's return
        difference inequality ``sigma_min(R^{1/2} (I + L) R^{-1/2}) >= 1`` (any ``R``); and, when
        ``R`` is diagonal, per channel ``GM_lower <= 1/2``, ``GM_upper = inf``, ``PM >= 60 deg``
        (Safonov & Athans 1977; Anderson & Moore, *Optimal Control*, 1990, sec. 5.4).
    """
    if args and isinstance(args[0], LQRResult):
        L, args = state_feedback_data(L, args[0]), args[1:]
    if not args or len(args) > 2:
        raise TypeError("check_lqr_guarantees(L, R[, tol]) or check_lqr_guarantees(P, LQRResult, R[, tol])")
    R = args[0]
    if len(args) == 2:
        tol = args[1]
    A, B, C, D = ss_data("L", L)
    m = D.shape[0]
    if D.shape[1] != m:
        raise ValueError(f"L: must be square, got {D.shape[0]}x{D.shape[1]}")
    Rm = check_pd("R", as_matrix("R", R, (m, m)))
    if not (0 < tol < 0.1):
        raise ValueError(f"tol: must be in (0, 0.1), got {tol}")
    out: list[str] = []
    As, Bs, Cs, Ds = sensitivity(A, B, C, D)
    ev = np.linalg.eigvals(As) if As.size else np.zeros(0)
    if ev.size and not np.all(ev.real < 0):
        return (f"closed loop unstable (max real part {ev.real.max():.3g})",)
    lam, U = np.linalg.eigh(Rm)
    Rh = U @ np.diag(np.sqrt(lam)) @ U.T
    Rih = U @ np.diag(1.0 / np.sqrt(lam)) @ U.T
    pk = peak_gain((As, Bs @ Rih, Rh @ Cs, Rh @ Ds @ Rih))
    if 1.0 / pk.value < 1.0 - tol:
        out.append(
            f"return difference: sigma_min(R^1/2 (I+L) R^-1/2) = {1.0 / pk.value:.6g} < 1 at w = {pk.frequency:.4g} rad/s"
        )
    if np.allclose(Rm, np.diag(np.diag(Rm)), rtol=0, atol=1e-12 * np.abs(Rm).max()):
        for c in loop_margins((A, B, C, D)):
            lo, hi = c.gain_margin
            if not c.stable:
                out.append(f"channel {c.channel}: loop-at-a-time closed loop unstable")
                continue
            if lo > 0.5 * (1 + tol):
                out.append(f"channel {c.channel}: lower gain margin {lo:.6g} > 1/2")
            if math.isfinite(hi):
                out.append(f"channel {c.channel}: finite upper gain margin {hi:.6g} (expected inf)")
            if c.phase_margin < 60.0 * (1 - tol):
                out.append(f"channel {c.channel}: phase margin {c.phase_margin:.6g} deg < 60 deg")
    return tuple(out)
