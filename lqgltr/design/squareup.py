r"""Squaring-up: dummy inputs (or outputs) that make a non-square plant square and minimum phase.

Loop transfer recovery at the plant input needs a *square*, *minimum-phase* plant (Doyle &
Stein 1979, 1981). For a plant with more outputs than inputs (``p > m``) the paper (Okamoto et
al. 2004, sec. III) adds a dummy column to ``B`` -- used only by the Kalman filter design -- and
a zero row to the LQR gain. This module chooses that column by **zero placement**, or, for
many free zeros, by a **Riccati output injection** on the zero dynamics.

The constructions are in two modules: :mod:`lqgltr.design.zero_placement` (zero placement,
and the determinism rule of every random choice, the discrete-time case) and
:mod:`lqgltr.design.squareup_injection` (many free zeros). This module validates the
arguments, picks the construction and the best candidate, and solves the output-side dual.

The output-side dual (``side="output"``, ``m > p``) adds dummy *rows* to ``C`` by applying
the same construction to ``(A^T, C^T, B^T)``; its refusals name the caller's own arguments
(``C`` where the dual's ``B`` is meant, rows for columns) because the construction is told the
names of the problem it solves (:class:`lqgltr.design.zero_placement.Names`), not because
messages are rewritten.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from lqgltr._validate import as_matrix
from lqgltr.design.squareup_injection import riccati_injection
from lqgltr.design.zero_placement import (
    INPUT,
    OUTPUT,
    Names,
    check_targets,
    default_zero_locations,
    fmt_values,
    placement_candidates,
    random_columns,
    s_plane,
)
from lqgltr.design.zeros import transmission_zeros
from lqgltr.errors import InputError
from lqgltr.lti import check_dt, is_system, system_data, unstable_part

__all__ = ["PLACEMENT_MAX_FREE", "check_seed", "default_zero_locations", "square_up"]

#: Most free zeros placed through the coefficients of the zero polynomial. Beyond it the roots
#: of that polynomial are too sensitive to its coefficients (Wilkinson 1963, ch. 2) and, when
#: ``rank(CB) = m``, the free zeros are put by the Riccati output injection of
#: :func:`lqgltr.design.squareup_injection.riccati_injection` instead.
PLACEMENT_MAX_FREE = 8


def check_seed(name: str, seed: Any) -> int:
    """A seed for :func:`numpy.random.default_rng`: a non-negative integer (``bool`` refused)."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise InputError(name, f"must be a non-negative integer, got {seed!r}")
    if seed < 0:
        raise InputError(name, f"must be a non-negative integer, got {seed}")
    return int(seed)


def _check_candidates(candidates: Any) -> int:
    if isinstance(candidates, bool) or not isinstance(candidates, (int, np.integer)) or candidates < 1:
        raise InputError("candidates", f"must be a positive integer, got {candidates!r}")
    return int(candidates)


def _square_up_input(A: np.ndarray, B: np.ndarray, C: np.ndarray, zeros: object | None, *,
                     seed: int, candidates: int, score: Callable[[np.ndarray], float] | None,
                     require_minimum_phase: bool, radius: float | None, dt: float | None = None,
                     names: Names = INPUT) -> np.ndarray:
    m = B.shape[1]
    p = C.shape[0]
    if p <= m:
        raise InputError(names.C, f"squaring-up needs more outputs than inputs, got p={p} <= m={m}")
    if np.linalg.matrix_rank(C) < p:
        raise InputError(names.C, f"its {p} {names.row}s are linearly dependent; every squared-up plant would be degenerate")
    tall = transmission_zeros((A, B, C))
    if tall.degenerate:
        raise InputError(
            names.B, f"the plant has normal rank {tall.normal_rank} < {min(p, m)}; no {names.dummy} can make it non-degenerate"
        )
    bad = unstable_part(tall.zeros, dt)
    if require_minimum_phase and bad.size:
        kind = "RHP zeros" if dt is None else "zeros outside the unit circle"
        raise InputError(
            "(A, B, C)", f"the plant has {kind} {fmt_values(bad)}, which every squared-up plant keeps; "
            "it cannot be made minimum phase"
        )
    rng = np.random.default_rng(seed)
    bnorm = float(np.sqrt(np.mean(np.sum(B**2, axis=0)))) or 1.0
    if radius is None:
        wn = np.abs(s_plane(np.concatenate([np.linalg.eigvals(A), tall.zeros]), dt))
        wn = wn[wn > 1e-8]
        radius = float(np.median(wn)) if wn.size else 1.0
        if dt is not None:
            radius = min(radius, 0.5 * np.pi / dt)  # keep the mapped pattern well inside Nyquist
    given = np.zeros(0, dtype=complex) if zeros is None else check_targets(zeros, dt)
    q = p - m
    if zeros is None and A.shape[0] - p - tall.zeros.size > PLACEMENT_MAX_FREE:
        Bd = riccati_injection(A, B, C, bnorm, seed, dt)
        if Bd is not None:
            res = transmission_zeros((A, np.hstack([B, Bd]), C))
            if not res.degenerate and not unstable_part(res.zeros, dt).size:
                return Bd
    problems: list[str] = []
    # with q > 1 the first q - 1 columns are random: retry a few draws if one fails
    for _attempt in range(1 if q == 1 else 5):
        first = random_columns(B, q - 1, bnorm, rng)
        Baug = np.hstack([B, first])
        good = placement_candidates(A, B, Baug, C, first, given, tall.zeros, radius, bnorm, rng,
                           candidates=candidates, score=score,
                           require_minimum_phase=require_minimum_phase,
                           explicit=zeros is not None, problems=problems, dt=dt, names=names)
        if good:
            # ties (within 0.1 %) go to the earliest candidate, i.e. the canonical one
            best = min(t[0] for t in good)
            thr = best + 1e-3 * abs(best) + 1e-12
            return next(Bd for sc, _, Bd in sorted(good, key=lambda t: t[1]) if sc <= thr)
    raise InputError("zeros", f"squaring-up failed ({problems[0] if problems else 'no candidate'})")


def square_up(
    A: object,
    B: object = None,
    C: object = None,
    zeros: Sequence[complex] | np.ndarray | None = None,
    *,
    side: str = "input",
    seed: int = 0,
    candidates: int = 1,
    score: Callable[[np.ndarray], float] | None = None,
    radius: float | None = None,
    require_minimum_phase: bool = True,
    dt: float | None = None,
) -> np.ndarray:
    """Dummy input columns (or output rows) giving a square, non-degenerate, minimum-phase plant.

    Call as ``square_up(A, B, C, zeros=None, ...)`` or ``square_up(sys, zeros=None, ...)``.

    Parameters
    ----------
    A, B, C : array_like
        Plant ``(n x n, n x m, p x n)``, ``D = 0``; or ``A`` a python-control system
        (continuous or discrete) and ``B``, ``C`` omitted (``B`` then may hold ``zeros``).
    zeros : sequence of complex, optional
        Where to put the *free* transmission zeros of the squared-up plant (open LHP, or inside
        the unit circle for a discrete plant; distinct,
        conjugate pairs complete). Missing free zeros go to a Butterworth pattern of radius
        ``radius``; omitted with more than :data:`PLACEMENT_MAX_FREE` free zeros and
        ``rank(CB) = m``, they are put by the Riccati injection instead (module docstring). The
        zeros of the non-square plant itself are fixed and always stay.
    side : {"input", "output"}
        ``"input"`` (``p > m``): return ``Bd``, ``n x (p - m)``, so that ``(A, [B Bd], C)`` is
        square. ``"output"`` (``m > p``): return ``Cd``, ``(m - p) x n``, so that
        ``(A, B, [C; Cd])`` is square (the dual construction).
    seed : int
        Seed of the random evaluation points and of the extra dummy directions.
    candidates : int
        Number of candidates that place the same zeros (they differ by components that move
        no zero); the one with the lowest ``score`` wins, scores within 0.1 % of the lowest
        counting as ties won by the earliest candidate (the canonical column is the first).
        Candidates are projections of seeded vectors, the same on every CPU and BLAS kernel
        up to round-off (module docstring, "Determinism").
    score : callable, optional
        ``score(Bd) -> float`` (lower is better), e.g. the recovery error of an LTR design
        (:func:`lqgltr.design.ltr.ltr` passes one). Default: the first candidate.
    radius : float, optional
        Radius of the default zero pattern; the median natural frequency of the plant's poles
        and zeros when omitted.
    require_minimum_phase : bool
        Refuse plants with RHP zeros (default). ``False`` keeps them (LTR then only partly
        recovers) and still places the free zeros in the LHP.
    dt : float, optional
        Sample time with matrix arguments: a discrete plant (z-plane zeros, ``|z| < 1``). A
        discrete system argument carries its own.

    Returns
    -------
    ndarray
        ``Bd`` (input side) or ``Cd`` (output side); columns/rows scaled to the RMS column norm
        of ``B`` (rows: of ``C``).

    Raises
    ------
    ValueError
        Wrong shapes or NaN/inf; ``p <= m`` (input side) / ``m <= p`` (output side); a
        degenerate plant; RHP plant zeros (named); requested zeros that are not placeable.

    Examples
    --------
    A 3-output, 2-input vehicle model (surge, sway, yaw rate, heading and a position error
    ``e_x`` driven by the surge speed), where ``rank(CB) = 1 < m``: only the ``e_x`` direction
    gives a non-degenerate squared plant, whose only zero is the fixed zero of the steering
    channel.

    >>> import numpy as np
    >>> from lqgltr.design.zeros import transmission_zeros
    >>> A = np.array([[-0.372, 0, 0, 0, 0], [0, -2.7815, -0.6315, 0, 0],
    ...               [0, -5.0016, -1.9732, 0, 0], [0, 0, 1, 0, 0], [-1, 0, 0, 0, 0]])
    >>> B = np.array([[0.032, 0], [0, 0.2821], [0, -1.5952], [0, 0], [0, 0]])
    >>> C = np.eye(5)[[0, 3, 4]]
    >>> Bd = square_up(A, B, C)
    >>> np.round(Bd.ravel(), 4) + 0.0
    array([0.    , 0.    , 0.    , 0.    , 1.1457])
    >>> z = transmission_zeros((A, np.hstack([B, Bd]), C))
    >>> z.degenerate, np.round(z.zeros.real, 3)
    (False, array([-3.666]))

    References
    ----------
    Misra, "A computational algorithm for squaring-up. Part I: zero input-output matrix",
    Proc. 31st IEEE CDC, 1992. Qu, Wiese, Annaswamy & Lavretsky, "Squaring-up method in the
    presence of transmission zeros", IFAC World Congress, 2014 (the zero dynamics of a squared
    plant with ``C Bs`` invertible, used for many free zeros). Doyle & Stein, IEEE TAC 26(1), 1981, sec. VI. Okamoto et al.
    (2004), sec. III (dummy column, zero gain row).
    """
    if is_system(A):
        if C is not None:
            raise TypeError("square_up(sys, zeros=None, ...): B and C come from the system")
        if B is not None:
            if zeros is not None:
                raise TypeError("square_up(sys, zeros): zeros given twice")
            zeros = B
        d = system_data("sys", A)
        if dt is not None and check_dt("dt", dt, continuous_ok=False) != d.dt:
            raise InputError("dt", f"given dt={dt!r} but sys has dt={d.dt}")
        A, B, C, T = d.A, d.B, d.C, d.dt
    else:
        if B is None or C is None:
            raise TypeError("square_up(A, B, C, ...) needs B and C (or a system as the first argument)")
        T = None if dt is None else check_dt("dt", dt, continuous_ok=False)
    A = as_matrix("A", A)
    n = A.shape[0]
    if A.shape[1] != n:
        raise InputError("A", f"must be square, got {A.shape[0]}x{A.shape[1]}")
    B = as_matrix("B", B, (n, None))
    C = as_matrix("C", C, (None, n))
    if side not in ("input", "output"):
        raise InputError("side", f"must be 'input' or 'output', got {side!r}")
    seed = check_seed("seed", seed)
    ncand = _check_candidates(candidates)
    if radius is not None and (isinstance(radius, bool) or not isinstance(radius, (int, float, np.floating, np.integer))
                               or not (np.isfinite(radius) and radius > 0)):
        raise InputError("radius", f"must be a positive finite number, got {radius!r}")
    if score is not None and not callable(score):
        raise InputError("score", f"must be a callable score(Bd) -> float, got {type(score).__name__}")
    if side == "input":
        return _square_up_input(A, B, C, zeros, seed=seed, candidates=ncand, score=score,
                                require_minimum_phase=require_minimum_phase, radius=radius, dt=T)
    m, p = B.shape[1], C.shape[0]
    if m <= p:
        raise InputError("B", f"output-side squaring needs more inputs than outputs, got m={m} <= p={p}")
    dual_score = None if score is None else (lambda Bd: score(Bd.T))
    # the dual problem (A^T, C^T, B^T) is told the caller's names, so its refusals name C / rows
    Bd = _square_up_input(A.T, C.T, B.T, zeros, seed=seed, candidates=ncand, score=dual_score,
                          require_minimum_phase=require_minimum_phase, radius=radius, dt=T,
                          names=OUTPUT)
    return Bd.T
