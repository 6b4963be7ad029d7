"""``choose_rho_margin`` with the disk-margin routine supplied by the analysis layer.

:func:`lqgltr.design.recovery.choose_rho_margin` sits in the design layer, below
:mod:`lqgltr.analysis`, so it takes the margin routine as a callable. This wrapper, the one
exported as ``lqgltr.choose_rho_margin``, makes that callable optional: by default the
multiloop disk margin of :func:`~lqgltr.analysis.diskmargin.disk_margins` (Seiler, Packard &
Gahinet 2020), with the ``skew`` given here.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from lqgltr.analysis.diskmargin import _multiloop_alpha
from lqgltr.design.recovery import RhoMarginChoice
from lqgltr.design.recovery import choose_rho_margin as _choose
from lqgltr.errors import InputError
from lqgltr.lti import SystemData

if TYPE_CHECKING:  # annotations only: importing python-control costs about a second
    import control

__all__ = ["choose_rho_margin", "multiloop_alpha"]


def multiloop_alpha(loop: control.StateSpace | SystemData, skew: float = 0.0) -> float:
    """Multiloop disk margin ``alpha`` of a square loop (continuous or sampled; a python-control
    system, a :class:`lqgltr.lti.SystemData` or an ``(A, B, C[, D])`` tuple).

    ``disk_margins(loop, skew=skew).multiloop.alpha`` (Seiler, Packard & Gahinet 2020) without
    computing the loop-at-a-time margins: with two or more channels their exact peaks serve
    :func:`~lqgltr.analysis.diskmargin.disk_margins` only as a floor of the mu peak, replaced here
    by the largest ``|M_ii|`` on the search grid; the value agrees with ``disk_margins`` to
    round-off (5e-14 relative on the REMUS sweep, ``tests/test_family.py``) at half the cost.
    """
    return float(_multiloop_alpha(loop, skew))


def choose_rho_margin(result: Any, fraction: float, alpha: Callable[[control.StateSpace], float] | None = None,
                      *, skew: float = 0.0, **kwargs: Any) -> RhoMarginChoice:
    """Smallest ``rho`` whose loop reaches ``fraction`` of the target's multiloop disk margin.

    As :func:`lqgltr.design.recovery.choose_rho_margin` (same keywords: ``dt``, ``method``,
    ``sides``, ``baseline``), with ``alpha`` optional: by default :func:`multiloop_alpha` with
    ``skew`` (0, the balanced disk). A callable ``alpha`` is used as given (``skew`` must then
    stay 0).

    Examples
    --------
    >>> import numpy as np, lqgltr
    >>> A, B, C = np.array([[0, 1.0], [-2, -3]]), np.array([[0], [1.0]]), np.array([[1.0, 1]])
    >>> res = lqgltr.ltr((A, B, C), lqgltr.lqr(A, B, np.eye(2), 1.0), np.eye(2), 1.0, [0, 1e2, 1e4])
    >>> lqgltr.choose_rho_margin(res, 0.5).rho >= 0
    True
    """
    if alpha is None:  # lqgltr's routine reads the loops as matrices: no python-control system is built
        return _choose(result, fraction, lambda L: multiloop_alpha(L, skew), **{**kwargs, "as_data": True})
    if skew != 0.0:
        raise InputError("skew", "applies to the default margin routine; build it into alpha instead")
    return _choose(result, fraction, alpha, **kwargs)
