"""Guaranteed simultaneous MIMO gain/phase margins from ``sigma_min(I + L)`` and ``sigma_min(I + L^-1)``.

Lehtomaki, Sandell & Athans, "Robustness results in linear-quadratic Gaussian based
multivariable control designs", IEEE TAC 26(1):75-93, 1981; Skogestad & Postlethwaite,
*Multivariable Feedback Control*, 2nd ed., 2005, sec. 9.1 (LQR margins). With ``beta_S = min_w sigma_min(I + L(jw)) = 1 / ||S||_inf`` the loop stays
stable for simultaneous, independent (even unstructured) perturbations ``L (I + Delta)^{-1}``
with ``sigma_max(Delta) < beta_S``, which contains diagonal gains in
``(1/(1 + beta_S), 1/(1 - beta_S))`` and phases up to ``2 arcsin(beta_S/2)`` in every channel;
``beta_T = min_w sigma_min(I + L^-1) = 1 / ||T||_inf`` covers ``L (I + Delta)`` with gains in
``(1 - beta_T, 1 + beta_T)`` and the same phase formula. These are the full-block counterparts of
the disk margins with skew +1 and -1.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lqgltr.analysis.margins import closed_loop_poles, is_stable, sampled_loop_data, sensitivity
from lqgltr.analysis.sigma import peak_gain
from lqgltr.lti import SystemData

__all__ = ["GuaranteedMargins", "guaranteed_margins"]


@dataclass(frozen=True)
class GuaranteedMargins:
    """Simultaneous-perturbation margins implied by the return-difference singular values.

    Attributes
    ----------
    beta_S, beta_S_frequency : float
        ``min_w sigma_min(I + L)`` and where it is attained.
    gain_margin_S : tuple of float
        ``(1/(1 + beta_S), 1/(1 - beta_S))`` (upper ``inf`` when ``beta_S >= 1``).
    phase_margin_S : float
        ``2 arcsin(beta_S / 2)`` [deg] (180 when ``beta_S >= 2``).
    beta_T, beta_T_frequency : float
        ``min_w sigma_min(I + L^-1)`` and where it is attained (its peak search runs when one of
        the ``*_T`` attributes is first read: the margins table needs only the ``S`` side).
    gain_margin_T : tuple of float
        ``(max(0, 1 - beta_T), 1 + beta_T)``.
    phase_margin_T : float
        ``2 arcsin(beta_T / 2)`` [deg].
    stable : bool
        Nominal closed-loop stability (all margins are 0 / (1, 1) otherwise).
    """

    beta_S: float
    beta_S_frequency: float
    gain_margin_S: tuple[float, float]
    phase_margin_S: float
    stable: bool
    #: ``||T||_inf``: its peak search, run when a ``*_T`` attribute is first read (the margins
    #: table reads only the ``S`` side), or its (value, frequency) for an unstable loop.
    t_peak: Any = field(default=None, repr=False, compare=False)

    @functools.cached_property
    def _t(self) -> tuple[float, float]:
        if isinstance(self.t_peak, tuple) and len(self.t_peak) == 2:
            return self.t_peak
        As, Bs, Cs, Ds, tdt, omega = self.t_peak
        m = Ds.shape[0]
        pT = peak_gain(SystemData(As, Bs, -Cs, np.eye(m) - Ds, None if tdt == 0 else tdt), omega=omega)
        return (1.0 / pT.value if pT.value > 0 else math.inf), float(pT.frequency)

    @property
    def beta_T(self) -> float:
        """``min_w sigma_min(I + L^-1) = 1 / ||T||_inf`` (0 for an unstable loop)."""
        return float(self._t[0])

    @property
    def beta_T_frequency(self) -> float:
        """Where ``beta_T`` is attained."""
        return self._t[1]

    @property
    def gain_margin_T(self) -> tuple[float, float]:
        """``(max(0, 1 - beta_T), 1 + beta_T)``; ``(1, 1)`` for an unstable loop."""
        return (max(0.0, 1.0 - self.beta_T), 1.0 + self.beta_T) if self.stable else (1.0, 1.0)

    @property
    def phase_margin_T(self) -> float:
        """``2 arcsin(beta_T / 2)`` [deg]."""
        return _pm(self.beta_T) if self.stable else 0.0


def _pm(beta: float) -> float:
    return 180.0 if beta >= 2.0 else math.degrees(2.0 * math.asin(beta / 2.0))


def guaranteed_margins(L: Any, omega: Any = None) -> GuaranteedMargins:
    """Guaranteed multiloop margins of a square loop from ``||S||_inf`` and ``||T||_inf``.

    Parameters
    ----------
    L : StateSpace, TransferFunction or (A, B, C[, D])
        Square loop under negative feedback, continuous or discrete (``dt > 0``: the peaks are
        over ``0 <= w <= pi/dt``).
    omega : array_like, optional
        Initial grid for the peak searches (the minima are refined off the grid).

    Returns
    -------
    GuaranteedMargins
        See the module docstring for the formulas (Lehtomaki et al. 1981).
    """
    (A, B, C, D), dt = sampled_loop_data("L", L)
    if not is_stable(closed_loop_poles(A, B, C, D), dt):
        nan = math.nan
        return GuaranteedMargins(0.0, nan, (1.0, 1.0), 0.0, False, t_peak=(0.0, nan))
    As, Bs, Cs, Ds = sensitivity(A, B, C, D)
    tdt = 0 if dt is None else dt
    pS = peak_gain(SystemData(As, Bs, Cs, Ds, dt), omega=omega)  # matrices: no python-control
    bS = 1.0 / pS.value if pS.value > 0 else math.inf
    gS = (1.0 / (1.0 + bS), math.inf if bS >= 1.0 else 1.0 / (1.0 - bS))
    return GuaranteedMargins(float(bS), float(pS.frequency), gS, _pm(bS), True,
                             t_peak=(As, Bs, Cs, Ds, tdt, omega))
