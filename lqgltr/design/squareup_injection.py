r"""Squaring-up with many free zeros: dummy columns from a Riccati output injection.

The construction :func:`lqgltr.design.squareup.square_up` uses, without requested zeros, when
the squared plant has more than :data:`lqgltr.design.squareup.PLACEMENT_MAX_FREE` free zeros
and ``rank(CB) = m`` (Qu, Wiese, Annaswamy & Lavretsky 2014).

Many free zeros: the Riccati injection
--------------------------------------
Placing ``k`` zeros through the coefficients of a degree-``k`` polynomial loses accuracy fast
with ``k`` (a 200-state plant has ~200 free zeros; the placed polynomial's roots then land
anywhere). Without requested zeros, when there are more than :data:`PLACEMENT_MAX_FREE` free
zeros and ``rank(CB) = m``, the columns come instead from a Riccati equation on the zero
dynamics (:func:`riccati_injection`): ``C [B Bd]`` is invertible and the zeros are the
eigenvalues of ``A11 - G0 A21 - H Nc^T A21``, stabilized by the observer gain ``H`` of that pair
(Qu, Wiese, Annaswamy & Lavretsky 2014). When the Riccati equation has no stabilizing solution
the zero-placement construction is used.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from lqgltr.design.riccati import lqr
from lqgltr.errors import InputError

__all__ = ["riccati_injection"]


def riccati_injection(A: np.ndarray, B: np.ndarray, C: np.ndarray, bnorm: float, seed: int,
                         dt: float | None) -> np.ndarray | None:
    """Dummy columns making ``C [B Bd]`` invertible, with the zero dynamics stabilized by a Riccati
    output injection; None when ``rank(CB) < m`` or the zero dynamics are not detectable.

    With ``V`` an orthonormal basis of ``ker C``, ``C^+`` the pseudo-inverse and ``C Bs``
    invertible, the zeros of ``(A, Bs, C)`` are the eigenvalues of the zero dynamics
    ``V^T (I - Bs (C Bs)^{-1} C) A V = A11 - G A21`` with ``A11 = V^T A V``, ``A21 = C A V`` and
    ``G = V^T Bs (C Bs)^{-1}`` (Qu, Wiese, Annaswamy & Lavretsky 2014, sec. 3). The first ``m``
    columns of ``Bs`` are ``B``, so ``G CB = V^T B``: ``G = G0 + H Nc^T`` with
    ``G0 = V^T B (CB)^+``, ``Nc`` an orthonormal basis of the left null space of ``CB`` and ``H``
    free. Choosing ``H`` is an observer design for ``(A11 - G0 A21, Nc^T A21)``; the stabilizing
    solution of its Riccati equation (identity weights) is unique, so the columns
    ``Bd = V H + C^+ Nc`` are a continuous function of the plant: no search, no tie.
    """
    m = B.shape[1]
    p = C.shape[0]
    CB = C @ B
    Uc, sc, _ = np.linalg.svd(CB)
    if sc.size < m or sc[-1] <= 1e-9 * max(1.0, sc[0]) * max(1.0, float(np.linalg.norm(C, 2)) * bnorm):
        return None
    # canonical basis of the left null space of CB: Gram-Schmidt of the projections of seeded
    # vectors (an SVD's basis of a subspace of dimension > 1 changes with round-off)
    proj = Uc[:, m:] @ Uc[:, m:].T
    Nc, Rq = np.linalg.qr(proj @ np.random.default_rng(seed).standard_normal((p, p - m)))
    Nc = Nc * np.where(np.diag(Rq) < 0, -1.0, 1.0)
    V = sla.null_space(C)
    Cp = np.linalg.pinv(C)
    G0 = V.T @ B @ np.linalg.pinv(CB)
    A11, A21 = V.T @ A @ V, C @ A @ V
    At, Ct = A11 - G0 @ A21, Nc.T @ A21
    k = At.shape[0]
    try:  # the observer gain of (At, Ct) is the transpose of the LQR gain of the dual (At^T, Ct^T)
        H = lqr(At.T, Ct.T, np.eye(k), np.eye(p - m), dt=dt).K.T
    except InputError:  # a zero-dynamics mode that no H moves and that is not stable
        return None
    Bd = V @ H + Cp @ Nc
    if not np.all(np.isfinite(Bd)):
        return None
    return bnorm * Bd / np.linalg.norm(Bd, axis=0)
