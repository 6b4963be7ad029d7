"""Structured singular value ``mu`` for independent complex scalar uncertainties.

For ``Delta = diag(delta_1, ..., delta_m)`` (complex scalars), Doyle's bounds are

    max_Q rho(Q M) <= mu(M) <= min_D sigma_max(D M D^-1),

``Q`` diagonal unitary, ``D`` diagonal positive (Doyle, "Analysis of feedback systems with
structured uncertainties", IEE Proc. D 129(6), 1982). The D-scaled upper bound is convex in
``log d`` (Sezginer & Overton, Systems & Control Letters 14, 1990) and equals ``mu`` for
``m <= 3`` scalar blocks (Packard & Doyle, "The complex structured singular value",
Automatica 29(1), 1993, sec. 9.1: 2S + F <= 3); the lower bound certifies how tight it is for any
``m``. :func:`lqgltr.analysis.diskmargin.disk_margins` evaluates the upper bound over a
frequency grid (vectorized over the stack) for the multiloop disk margin.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from lqgltr.errors import InputError

__all__ = ["mu_bounds"]

#: Bound on |log d| of the D-scales (decoupled channels drive the optimum to infinity).
_LOGD_MAX = 30.0


def _smax_uv(X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Largest singular value and its singular vectors ``(sigma, u, v)``, ``X v = sigma u``.

    3x3 stacks: ``sigma^2`` from :func:`_smax`'s closed form, ``v`` the null vector of
    ``X^H X - sigma^2 I`` as the largest cross product of two of its rows (a row ``r`` of a
    singular matrix is bilinearly orthogonal to the null vector), then ``u = X v / sigma``. A
    (nearly) repeated ``sigma_max`` or a degenerate cross product falls back to the SVD.
    """
    if X.shape[-1] == 3 and X.shape[-2] == 3 and X.ndim == 3:
        s = _smax(X)
        H = np.conj(np.swapaxes(X, -1, -2)) @ X
        R = H - (s**2)[:, None, None] * np.eye(3)[None]
        c = np.stack(
            [
                np.cross(R[:, 0], R[:, 1]),
                np.cross(R[:, 0], R[:, 2]),
                np.cross(R[:, 1], R[:, 2]),
            ],
            axis=1,
        )  # (k, 3 pairs, 3)
        nrm = np.linalg.norm(c, axis=2)
        j = np.argmax(nrm, axis=1)
        r = np.arange(X.shape[0])
        v = c[r, j] / np.maximum(nrm[r, j], 1e-300)[:, None]
        scale = np.maximum(np.sum(np.abs(H) ** 2, axis=(1, 2)), 1e-300)
        u = np.einsum("kij,kj->ki", X, v) / np.maximum(s, 1e-300)[:, None]
        # accept only well-separated, accurately resolved triplets
        ok = (nrm[r, j] ** 2 > 1e-12 * scale**2) & (np.abs(np.linalg.norm(u, axis=1) - 1) < 1e-6)
        if not np.all(ok):
            bad = np.flatnonzero(~ok)
            U, sv, Vh = np.linalg.svd(X[bad])
            s[bad], u[bad], v[bad] = sv[:, 0], U[:, :, 0], np.conj(Vh[:, 0, :])
        return s, u, v
    U, s, Vh = np.linalg.svd(X)
    return s[..., 0], U[..., :, 0], np.conj(Vh[..., 0, :])


def _smax(X: np.ndarray) -> np.ndarray:
    """Largest singular value of a stack; 3x3 by the closed-form eigenvalues of ``X^H X``
    (Smith, "Eigenvalues of a symmetric 3x3 matrix", CACM 4(4), 1961), else batched SVD."""
    if X.shape[-1] != 3:
        return np.linalg.svd(X, compute_uv=False)[..., 0]
    H = np.conj(np.swapaxes(X, -1, -2)) @ X
    h11, h22, h33 = H[..., 0, 0].real, H[..., 1, 1].real, H[..., 2, 2].real
    h12, h13, h23 = H[..., 0, 1], H[..., 0, 2], H[..., 1, 2]
    q = (h11 + h22 + h33) / 3.0
    p1 = np.abs(h12) ** 2 + np.abs(h13) ** 2 + np.abs(h23) ** 2
    p2 = (h11 - q) ** 2 + (h22 - q) ** 2 + (h33 - q) ** 2 + 2.0 * p1
    p = np.sqrt(p2 / 6.0)
    a, b, c = h11 - q, h22 - q, h33 - q
    det = (
        a * b * c
        + 2.0 * (h12 * h23 * np.conj(h13)).real
        - a * np.abs(h23) ** 2
        - b * np.abs(h13) ** 2
        - c * np.abs(h12) ** 2
    )
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.where(p > 0, det / (2.0 * p**3), 0.0)
    phi = np.arccos(np.clip(r, -1.0, 1.0)) / 3.0
    lam = q + 2.0 * p * np.cos(phi)
    return np.sqrt(np.maximum(lam, 0.0))


def _scaled(M: np.ndarray, logd: np.ndarray) -> np.ndarray:
    d = np.exp(logd)
    return d[..., :, None] * M / d[..., None, :]


def _osborne(M: np.ndarray, sweeps: int = 10) -> np.ndarray:
    """Osborne balancing of the off-diagonal magnitudes of a stack (k, m, m): ``log d`` making
    row and column norms of ``|D M D^-1|`` equal (Osborne, "On pre-conditioning of matrices",
    J. ACM 7(4), 1960), a cheap and usually close start for the D-scaled mu upper bound."""
    k, m, _ = M.shape
    logd = np.zeros((k, m))
    off = np.abs(M) * (1 - np.eye(m))[None]
    for _ in range(sweeps):
        for i in range(m):
            d = np.exp(logd)
            col = np.sum((off[:, :, i] * d) ** 2, axis=1) / d[:, i] ** 2
            row = np.sum((off[:, i, :] / d) ** 2, axis=1) * d[:, i] ** 2
            ok = (col > 0) & (row > 0)
            logd[ok, i] += 0.25 * np.log(col[ok] / row[ok])
        logd = np.clip(logd - logd[:, :1], -_LOGD_MAX, _LOGD_MAX)
    return logd


def _osborne_bound(M: np.ndarray) -> np.ndarray:
    """``sigma_max`` of the Osborne-balanced stack: a cheap upper bound of ``mu``."""
    X = _scaled(M, _osborne(M))
    return _smax(X) if M.shape[-1] == 3 else np.linalg.svd(X, compute_uv=False)[..., 0]


def _mu_upper_screened(M: np.ndarray, tol: float = 1e-9) -> tuple[np.ndarray, np.ndarray]:
    """D-scaled mu upper bounds of a stack, optimized only where they can matter for the peak.

    Every Osborne-balanced ``sigma_max`` is already an upper bound ``u0 >= mu``. The optimized
    bound is computed first at the largest ``u0``, then at every point whose ``u0`` exceeds the
    largest optimized value found so far (at most a few rounds: that value only grows); the
    others keep ``u0``, which lies below the peak. So ``max`` of the result equals ``max`` of the
    fully optimized curve, at a fraction of the cost. Returns ``(bounds, logd)``.
    """
    k, m, _ = M.shape
    if m <= 2 or k <= 16:
        return _mu_upper_batch(M, iters=60, tol=tol)
    logd = _osborne(M)
    X = _scaled(M, logd)
    u = _smax(X) if m == 3 else np.linalg.svd(X, compute_uv=False)[:, 0]
    done = np.zeros(k, dtype=bool)
    idx = np.argsort(-u)[: max(8, k // 25)]
    while idx.size:
        s, ld = _mu_upper_batch(M[idx], iters=60, tol=tol)
        u[idx], logd[idx] = np.minimum(s, u[idx]), ld
        done[idx] = True
        idx = np.flatnonzero(~done & (u > u[done].max()))
    return u, logd


#: Rows optimized per batch by :func:`_mu_upper_peak`.
PEAK_BATCH = 8


def _mu_upper_peak(M: np.ndarray) -> float:
    """``max`` over a stack of :func:`_mu_upper_batch`'s bounds (default settings), optimizing only
    the rows that can hold it.

    Each row's optimized bound is at most its Osborne-balanced ``sigma_max`` ``u0`` (the search
    starts there and keeps its best point), and rows are optimized independently of each other, so
    taking the rows in decreasing ``u0``, :data:`PEAK_BATCH` at a time, and stopping when the next
    ``u0`` lies below the largest optimized bound (by more than round-off) gives the maximum of the
    whole stack's optimized curve."""
    k = M.shape[0]
    if M.shape[1] <= 2 or k <= 2 * PEAK_BATCH:
        return float(np.max(_mu_upper_batch(M)[0]))
    u0 = _osborne_bound(M)
    order = np.argsort(-u0, kind="stable")
    best = -math.inf
    for i0 in range(0, k, PEAK_BATCH):
        idx = order[i0:i0 + PEAK_BATCH]
        if u0[idx[0]] < best * (1.0 - 1e-9):
            break
        best = max(best, float(np.max(_mu_upper_batch(M[idx])[0])))
    return best


def _mu_upper_batch(
    M: np.ndarray,
    iters: int = 60,
    logd0: np.ndarray | None = None,
    step: float = 0.3,
    tol: float = 1e-11,
    grad_steps: int = 10,
) -> tuple[np.ndarray, np.ndarray]:
    """``min_d sigma_max(diag(e^d) M diag(e^-d))`` for a stack (k, m, m), vectorized.

    Osborne balancing of ``|M|`` as a start, then gradient descent with per-frequency Armijo
    steps: the gradient of ``sigma_max`` in ``log d_i`` is ``sigma (|u_i|^2 - |v_i|^2)``
    (convex in log d: Sezginer & Overton, Systems & Control Letters 14, 1990). ``tol`` is the
    relative spread of the final Nelder-Mead simplex values at which a frequency stops;
    ``grad_steps`` caps the gradient steps (0 for a warm start ``logd0`` known to be close).
    """
    k, m, _ = M.shape
    if m == 2:
        return _mu2(M)
    logd = _osborne(M) if logd0 is None else np.array(logd0, dtype=float).reshape(k, m)
    if grad_steps == 0:
        logd, s2 = _nelder_mead_batch(M, logd, _smax(_scaled(M, logd)), iters, step, tol)
        return s2, logd
    s, u, v = _smax_uv(_scaled(M, logd))
    t = np.ones(k)
    for _ in range(min(iters, grad_steps)):
        g = s[:, None] * (np.abs(u) ** 2 - np.abs(v) ** 2)
        gn = np.sum(g**2, axis=1)
        if not np.any(gn > 1e-30 * np.maximum(s, 1e-300) ** 2):
            break
        trial = np.clip(logd - (t / np.maximum(s, 1e-300))[:, None] * g, -_LOGD_MAX, _LOGD_MAX)
        s2, u2, v2 = _smax_uv(_scaled(M, trial))
        acc = s2 < s - 1e-4 * t * gn / np.maximum(s, 1e-300)
        logd[acc], s[acc], u[acc], v[acc] = trial[acc], s2[acc], u2[acc], v2[acc]
        t = np.where(acc, np.minimum(2 * t, 4.0), 0.5 * t)
    # The optimum is often non-smooth (repeated sigma_max), where gradient steps stall:
    # finish with a Nelder-Mead search run in parallel for all frequencies.
    logd, s2 = _nelder_mead_batch(M, logd, s, iters, step, tol)
    return s2, logd


def _nelder_mead_batch(
    M: np.ndarray,
    logd: np.ndarray,
    f0: np.ndarray,
    iters: int,
    step: float = 0.3,
    tol: float = 1e-11,
) -> tuple[np.ndarray, np.ndarray]:
    """Vectorized Nelder-Mead (standard coefficients 1, 2, 1/2, 1/2) on ``log d_2..d_m``.

    Lagarias et al., "Convergence properties of the Nelder-Mead simplex method in low
    dimensions", SIAM J. Optim. 9(1), 1998. Every frequency keeps its own simplex and stops on
    its own once the simplex values agree to ``tol`` (relative): each iteration works only on
    the frequencies still active, and evaluates the expansion and contraction points only
    where the reflection selects them, so one iteration costs about two batched ``sigma_max``
    evaluations of the active stack.
    """
    k, m = logd.shape
    dim = m - 1

    def f(x: np.ndarray, Ms: np.ndarray) -> np.ndarray:  # x: (j, dim)
        ld = np.concatenate([np.zeros((x.shape[0], 1)), np.clip(x, -_LOGD_MAX, _LOGD_MAX)], axis=1)
        return _smax(_scaled(Ms, ld))

    x0 = logd[:, 1:] - logd[:, :1]
    X = np.repeat(x0[:, None, :], dim + 1, axis=1)
    for i in range(dim):
        X[:, i + 1, i] += step
    F = np.stack([f0] + [f(X[:, i + 1], M) for i in range(dim)], axis=1)
    act = np.arange(k)
    for _ in range(iters):
        Xa, Fa = X[act], F[act]
        order = np.argsort(Fa, axis=1)
        Xa = np.take_along_axis(Xa, order[:, :, None], axis=1)
        Fa = np.take_along_axis(Fa, order, axis=1)
        X[act], F[act] = Xa, Fa
        live = Fa[:, -1] - Fa[:, 0] > tol * np.maximum(Fa[:, 0], 1e-300)
        if not np.any(live):
            break
        act, Xa, Fa = act[live], Xa[live], Fa[live]
        Ma = M[act]
        c = Xa[:, :-1].mean(axis=1)
        xw, fw, fsw, fb = Xa[:, -1], Fa[:, -1], Fa[:, -2], Fa[:, 0]
        xr = 2 * c - xw
        fr = f(xr, Ma)
        new_x, new_f = xw.copy(), fw.copy()
        ref_ok = (fr >= fb) & (fr < fsw)
        new_x[ref_ok], new_f[ref_ok] = xr[ref_ok], fr[ref_ok]
        e = np.flatnonzero(fr < fb)  # try the expansion
        if e.size:
            xe = 3 * c[e] - 2 * xw[e]
            fe = f(xe, Ma[e])
            ok = fe < fr[e]
            new_x[e] = np.where(ok[:, None], xe, xr[e])
            new_f[e] = np.where(ok, fe, fr[e])
        shrink = np.zeros(act.size, dtype=bool)
        o = np.flatnonzero((fr >= fsw) & (fr < fw))  # outside contraction
        if o.size:
            xo = 1.5 * c[o] - 0.5 * xw[o]
            fo = f(xo, Ma[o])
            ok = fo <= fr[o]
            new_x[o[ok]], new_f[o[ok]] = xo[ok], fo[ok]
            shrink[o[~ok]] = True
        i_ = np.flatnonzero(fr >= fw)  # inside contraction
        if i_.size:
            xi = 0.5 * (c[i_] + xw[i_])
            fi = f(xi, Ma[i_])
            ok = fi < fw[i_]
            new_x[i_[ok]], new_f[i_[ok]] = xi[ok], fi[ok]
            shrink[i_[~ok]] = True
        Xa[:, -1], Fa[:, -1] = new_x, new_f
        if np.any(shrink):
            Xs = Xa[shrink]
            Xs[:, 1:] = Xs[:, :1] + 0.5 * (Xs[:, 1:] - Xs[:, :1])
            Xa[shrink] = Xs
            for i in range(1, dim + 1):
                Fa[shrink, i] = f(Xs[:, i], Ma[shrink])
        X[act], F[act] = Xa, Fa
    j = np.argmin(F, axis=1)
    xb = X[np.arange(k), j]
    return np.concatenate([np.zeros((k, 1)), np.clip(xb, -_LOGD_MAX, _LOGD_MAX)], axis=1), F[
        np.arange(k), j
    ]


def _mu2(M: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Closed-form D-scaled bound for 2x2 stacks (exact mu for two complex scalars).

    ``det(D M D^-1) = det M`` is invariant, so with ``sigma_1^2 + sigma_2^2 = ||X||_F^2`` and
    ``sigma_1 sigma_2 = |det M|`` minimizing ``sigma_1`` is minimizing the Frobenius norm, whose
    optimum ``|X_12| = |X_21|`` gives ``f = |m11|^2 + |m22|^2 + 2 |m12 m21|`` and
    ``mu = sqrt((f + sqrt(f^2 - 4 |det M|^2)) / 2)``.
    """
    a12, a21 = np.abs(M[:, 0, 1]), np.abs(M[:, 1, 0])
    f = np.abs(M[:, 0, 0]) ** 2 + np.abs(M[:, 1, 1]) ** 2 + 2.0 * a12 * a21
    det = np.abs(M[:, 0, 0] * M[:, 1, 1] - M[:, 0, 1] * M[:, 1, 0])
    mu = np.sqrt(0.5 * (f + np.sqrt(np.maximum(f**2 - 4.0 * det**2, 0.0))))
    logd = np.zeros((M.shape[0], 2))
    with np.errstate(divide="ignore", invalid="ignore"):
        ld = 0.5 * (np.log(a12) - np.log(a21))
    logd[:, 1] = np.clip(np.nan_to_num(ld, nan=0.0), -_LOGD_MAX, _LOGD_MAX)
    return mu, logd


def _mu_upper_point(
    M: np.ndarray, logd0: np.ndarray, polish: bool = True
) -> tuple[float, np.ndarray]:
    """Upper bound at one frequency: warm-started gradient steps, then (``polish``) Nelder-Mead
    on the convex log-d function to settle a non-smooth (repeated sigma_max) optimum."""
    m = M.shape[0]
    if m == 1:
        return float(abs(M[0, 0])), np.zeros(1)
    if m == 2:
        mu, ld = _mu2(M[None])
        return float(mu[0]), ld[0]

    def f(x: np.ndarray) -> float:
        ld = np.concatenate([[0.0], np.clip(x, -_LOGD_MAX, _LOGD_MAX)])
        return float(np.linalg.svd(_scaled(M, ld), compute_uv=False)[0])

    sb, lb = _mu_upper_batch(M[None], iters=40, logd0=logd0[None])
    x0 = lb[0, 1:] - lb[0, 0]
    if not polish:
        return float(sb[0]), lb[0]
    # loaded here: importing scipy.optimize costs 0.2 s (docs/performance.md)
    from scipy.optimize import minimize

    res = minimize(
        f,
        x0,
        method="Nelder-Mead",
        options={"xatol": 1e-9, "fatol": 1e-14 * max(float(sb[0]), 1e-300), "maxiter": 400 * m},
    )
    best = min(float(res.fun), f(x0))
    x = res.x if float(res.fun) <= f(x0) else x0
    return best, np.concatenate([[0.0], x])


def _mu_lower_point(M: np.ndarray, logd: np.ndarray, upper: float | None = None) -> float:
    """Lower bound ``max_Q rho(Q M)`` over diagonal unitary ``Q`` (Doyle 1982), local search.

    Started from the phases aligning the top singular vectors of the optimally scaled matrix,
    which is the maximizer when the optimal upper bound is attained at a simple singular value.
    """
    m = M.shape[0]
    if m == 1:
        return float(abs(M[0, 0]))
    _, u, v = _smax_uv(_scaled(M, logd))
    th0 = np.angle(v) - np.angle(u)

    def negrho(th: np.ndarray) -> float:
        q = np.exp(1j * np.concatenate([[0.0], th]))
        return -float(np.max(np.abs(np.linalg.eigvals(q[:, None] * M))))

    starts = [th0[1:] - th0[0], np.zeros(m - 1), np.full(m - 1, np.pi)]
    best = max(-negrho(x) for x in starts)
    target = math.inf if upper is None else upper * (1 - 1e-10)

    def reached(intermediate_result: Any) -> None:
        # the lower bound only has to meet the upper bound: stop the search once it does
        if -float(intermediate_result.fun) >= target:
            raise StopIteration

    for x in starts:
        if best >= target:
            break
        # loaded here, if ever: importing scipy.optimize costs 0.2 s (docs/performance.md)
        from scipy.optimize import minimize

        res = minimize(
            negrho,
            x,
            method="Nelder-Mead",
            callback=reached,
            options={"xatol": 1e-10, "fatol": 1e-15, "maxiter": 300 * m},
        )
        best = max(best, -float(res.fun))
    return best


def mu_bounds(M: Any) -> tuple[float, float]:
    """Lower and upper bounds of ``mu`` of a complex matrix for independent complex scalars.

    Parameters
    ----------
    M : array_like, shape (m, m)
        Complex matrix.

    Returns
    -------
    (lower, upper) : tuple of float
        ``max_Q rho(QM) <= mu(M) <= min_D sigma_max(D M D^-1)`` (Doyle 1982; Packard & Doyle
        1993). Equal for ``m <= 3``.
    """
    try:
        Mc = np.asarray(M, dtype=complex)
    except (TypeError, ValueError):
        raise InputError("M", f"must be a numeric square matrix, got {type(M).__name__}") from None
    if Mc.ndim != 2 or Mc.shape[0] != Mc.shape[1] or Mc.shape[0] == 0:
        raise InputError("M", f"must be a non-empty square matrix, got shape {Mc.shape}")
    if not np.all(np.isfinite(Mc)):
        raise InputError("M", "contains NaN or inf")
    s, ld = _mu_upper_batch(Mc[None])
    return _bounds_from(Mc, ld[0], float(s[0]))


def _bounds_from(M: np.ndarray, logd0: np.ndarray, ub0: float = math.inf) -> tuple[float, float]:
    """:func:`mu_bounds` started from D-scales ``logd0`` (bound ``ub0``) already near the optimum."""
    ub, ld1 = _mu_upper_point(M, logd0)
    ub = min(ub, ub0)
    lb = _mu_lower_point(M, ld1, ub)
    return min(lb, ub), ub
