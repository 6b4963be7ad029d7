r"""Zero placement for squaring-up: the dummy column that puts the free zeros of the squared plant.

The construction behind :func:`lqgltr.design.squareup.square_up` for a few free zeros
(Misra 1992); :mod:`lqgltr.design.squareup_injection` handles many. Also the pieces both
share: how a refusal names the caller's arguments (:class:`Names`), the short listing of zeros
in a message (:func:`fmt_values`), the default zero pattern and the checks of requested zeros.

Zero-placement construction
---------------------------
Let ``M(s) = [[sI - A, -B], [C, 0]]``, ``(n+p) x (n+m)``, of full column rank except at the
zeros of the tall plant. With one dummy column ``b`` the squared plant has system matrix
``[M(s), [-b; 0]]``, which is singular iff ``y(s)^T [b; 0] = 0`` where ``y(s)`` spans the left
null space of ``M(s)``. Writing ``y_x(s)`` for its state part,

.. math:: z \text{ is a zero of } (A, [B\;b], C) \iff y_x(z)^T b = 0
          \quad\text{or } z \text{ is a zero of } (A, B, C),

so the zero polynomial ``det S(s) = kappa(s) * y_x(s)^T b`` is **linear in b**. Hence

* the *degenerate directions* ``N = {b : y_x(s)^T b = 0 for all s}`` (a subspace found from
  ``y_x`` at random points) give a squared plant that is singular for every ``s`` -- for the
  5-state plant of the example of :func:`square_up`, where ``rank(CB) = 1 < m``, this is four
  of the five state directions; only
  the component of ``b`` in the complement ``R = N^perp`` counts;
* the zeros of the tall plant are zeros of every squared-up plant (they cannot be removed),
  so a tall plant with RHP zeros cannot be squared up to a minimum-phase plant;
* placing the ``k`` *free* zeros at ``lambda_1..lambda_k`` is the linear problem
  ``y_x(lambda_j)^T b = 0`` (real and imaginary parts), ``b in R``: the approach of
  Misra, "A computational algorithm for squaring-up, Part I: zero input-output matrix",
  IEEE CDC 1992, in its zero-assignment form.

With ``q = p - m > 1`` dummy columns the first ``q - 1`` are seeded random directions
(orthogonal to ``B``) and the last one places the zeros as above. Components of ``b`` in ``N``
do not move any zero; they are the freedom used, through ``score``, to prefer the candidate
that recovers best.

Determinism (the rule)
----------------------
The answer depends on the plant and the seed only, not on the last bits of the arithmetic
(another BLAS kernel or CPU):

* every random member of a subspace (a generic column of ``R``, the degenerate components of
  the candidates) is the orthogonal projection ``V V^T r`` of a seeded vector ``r``, which does
  not depend on the basis ``V`` an SVD returns (arbitrary within a subspace of dimension > 1,
  and different from one kernel to the next); the candidates are therefore continuous
  functions of ``(A, B, C)``;
* a null vector's sign is fixed (largest entry positive), bases from QR have a positive
  diagonal;
* scores within 0.1 % of the best are ties, won by the lowest index (the canonical column
  first): round-off (~1e-12 relative in the recovery-error score) can change the choice only for
  scores within round-off of that 0.1 % boundary;
* the Riccati injection (:mod:`lqgltr.design.squareup_injection`) has one answer (the
  stabilizing solution), no search at all.

Discrete time
-------------
The zero polynomial is the same algebra in the z-plane; only the stability region changes. With
``dt`` (or a discrete system) requested zeros must lie inside the unit circle, the default
locations are the Butterworth pattern mapped by ``z = e^{sT}``, and "minimum phase" means every
zero inside the unit circle.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
import scipy.linalg as sla

from lqgltr.design._common import fmt_complex
from lqgltr.design.zeros import transmission_zeros
from lqgltr.errors import InputError
from lqgltr.lti import unstable_part

__all__ = ["INPUT", "OUTPUT", "Names", "canonical_sign", "check_targets", "default_zero_locations", "fmt_values",
           "in_span", "left_null_state", "place_last", "placement_candidates", "random_columns", "s_plane",
           "with_conjugates"]


class Names(NamedTuple):
    """How the caller names the pieces of the problem being solved (the dual swaps them)."""

    B: str = "B"  # the matrix that gets the dummy columns
    C: str = "C"  # the other one
    col: str = "column"
    row: str = "row"
    dummy: str = "dummy input"


INPUT = Names()
OUTPUT = Names(B="C", C="B", col="row", row="column", dummy="dummy output")


#: Most values a refusal lists (a 200-state plant has ~200 zeros; a message stays one short line).
_FMT_MAX = 4


def fmt_values(z: Any) -> str:
    """:func:`~lqgltr.design._common.fmt_complex` of at most :data:`_FMT_MAX` values, then the count."""
    vals = np.atleast_1d(np.asarray(z, dtype=complex)).ravel()
    if vals.size <= _FMT_MAX:
        return fmt_complex(vals)
    return f"{fmt_complex(vals[:_FMT_MAX])}, ... ({vals.size} in all)"


def default_zero_locations(k: int, radius: float) -> np.ndarray:
    """``k`` well-damped LHP locations: a Butterworth pattern of the given radius.

    Angles ``pi/2 + (2i - 1) pi / (2k)``, ``i = 1..k``; the least damped pair has damping
    ratio ``sin(pi / (2k))`` (0.71 for ``k = 2``), odd ``k`` includes ``-radius``.
    """
    if k <= 0:
        return np.zeros(0, dtype=complex)
    ang = np.pi / 2 + (2 * np.arange(1, k + 1) - 1) * np.pi / (2 * k)
    z = radius * np.exp(1j * ang)
    z = np.where(np.abs(z.imag) < 1e-12 * radius, z.real + 0j, z)
    return z[np.lexsort((z.imag, z.real))]


def left_null_state(A: np.ndarray, B: np.ndarray, C: np.ndarray, s: complex) -> np.ndarray:
    """State part of the left null vector of ``[[sI - A, -B], [C, 0]]`` (one dummy column missing)."""
    n = A.shape[0]
    p = C.shape[0]
    m = B.shape[1]
    # y^T M = 0 with y = [y_x; y_y]: y_x^T (sI - A) = -y_y^T C and y_x^T B = 0, so y_y spans the
    # left null space of G(s) = C (sI - A)^{-1} B (p x m, small) and y_x = -(sI - A)^{-T} C^T y_y:
    # one n x n solve instead of an SVD of the (n + p) x (n + m) system matrix
    try:
        X = np.linalg.solve((s * np.eye(n) - A).T, C.T.astype(complex))  # (sI - A)^{-T} C^T
        Gs = X.T @ B  # G(s)
        U, sv, _ = np.linalg.svd(Gs)
        if m and sv[-1] <= 1e-12 * max(1.0, sv[0]) and m >= p:
            raise np.linalg.LinAlgError("G(s) square: no left null vector")
        yy = U[:, -1].conj()
        y = np.concatenate([-(X @ yy), yy])
        if np.all(np.isfinite(y)) and np.linalg.norm(y) > 0:
            return y[:n] / np.linalg.norm(y)
    except np.linalg.LinAlgError:
        pass
    M = np.block([[s * np.eye(n) - A, -B], [C.astype(complex), np.zeros((p, m))]])
    U, _, _ = np.linalg.svd(M)
    y = U[:, -1].conj()  # y^T M = 0 for y = conj(last left singular vector)
    return y[:n]


def _row_space(rows: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Orthonormal bases of the row space and of the null space of a real matrix."""
    _, sv, Vt = np.linalg.svd(rows)
    r = int(np.sum(sv > tol * max(1.0, sv[0] if sv.size else 1.0)))
    return Vt[:r].T, Vt[r:].T


def _realify(vecs: list[np.ndarray]) -> np.ndarray:
    out = []
    for v in vecs:
        out.append(v.real)
        if np.linalg.norm(v.imag) > 1e-12 * max(1.0, np.linalg.norm(v)):
            out.append(v.imag)
    return np.array(out)


def place_last(A: np.ndarray, Baug: np.ndarray, C: np.ndarray, targets: np.ndarray,
                rng: np.random.Generator, names: Names = INPUT
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Column ``b`` (unit norm, in R) placing ``targets``; also bases of R and N and the free count."""
    n = A.shape[0]
    scale = max(1.0, float(np.linalg.norm(A, 2)))
    pts = scale * (rng.standard_normal(2 * n + 2) + 1j * rng.standard_normal(2 * n + 2))
    Y = _realify([left_null_state(A, Baug, C, s) for s in pts])
    R, N = _row_space(Y, 1e-9)
    if R.shape[1] == 0:
        raise InputError(names.B, f"every dummy {names.col} gives a degenerate squared-up plant")
    # free zeros = finite zeros of a generic member minus the fixed (tall-plant) zeros
    b_gen = in_span(R, rng.standard_normal(n))
    n_gen = transmission_zeros((A, np.hstack([Baug, b_gen[:, None]]), C)).zeros.size
    n_fix = transmission_zeros((A, Baug, C)).zeros.size
    free = max(n_gen - n_fix, 0)
    if targets.size == 0:
        # nothing to place: the first basis vector of R (R is one-dimensional when there is no
        # free zero, since dim R <= free + 1)
        return canonical_sign(R[:, 0].copy()), R, N, free
    Phi = _realify([left_null_state(A, Baug, C, z) for z in targets]) @ R
    _, sv, Vt = np.linalg.svd(Phi)
    rank = int(np.sum(sv > 1e-9 * max(1.0, sv[0])))
    if rank >= R.shape[1]:
        raise InputError(
            "zeros", f"cannot place {fmt_values(targets)} with one dummy {names.col} (the zero polynomial has "
            f"only {R.shape[1]} free coefficients)"
        )
    b = R @ Vt[-1]
    return canonical_sign(b / np.linalg.norm(b)), R, N, free


def in_span(basis: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Orthogonal projection of ``v`` onto the span of the orthonormal columns of ``basis``.

    The projector ``basis @ basis.T`` depends only on the subspace, not on the basis an SVD
    happens to return (within a subspace of dimension > 1 that basis is arbitrary and changes
    with the last bits of the data, e.g. with the BLAS kernel), so a seeded ``v`` gives the same
    member of the subspace on every machine, up to round-off.
    """
    return basis @ (basis.T @ v)


def canonical_sign(b: np.ndarray) -> np.ndarray:
    """``b`` with its largest-magnitude entry positive (a null vector's sign is arbitrary)."""
    return -b if b[np.argmax(np.abs(b))] < 0 else b


def check_targets(zeros: object, dt: float | None = None) -> np.ndarray:
    try:
        z = np.atleast_1d(np.asarray(zeros, dtype=complex)).ravel()
    except (TypeError, ValueError):
        raise InputError("zeros", f"must be a sequence of complex numbers, got {zeros!r}") from None
    if not np.all(np.isfinite(z)):
        raise InputError("zeros", "contains NaN or inf")
    bad = unstable_part(z, dt)
    if bad.size:
        where = "the open left half plane" if dt is None else "the open unit disk (|z| < 1)"
        raise InputError("zeros", f"must lie in {where}, got {fmt_values(bad)}")
    for v in z[np.abs(z.imag) > 0]:
        if not np.any(np.abs(z - v.conjugate()) <= 1e-9 * max(1.0, abs(v))):
            raise InputError("zeros", f"complex zeros must come in conjugate pairs ({fmt_values(np.array([v]))})")
    d = np.abs(z[:, None] - z[None, :]) + np.eye(z.size)
    if z.size > 1 and d.min() <= 1e-9:
        raise InputError("zeros", "must be distinct (repeated zeros cannot be placed)")
    # keep one of each conjugate pair (the placement uses real and imaginary parts)
    return z[z.imag >= 0]


def with_conjugates(z: np.ndarray) -> np.ndarray:
    out = np.concatenate([z, z[z.imag > 0].conj()])
    return out[np.lexsort((out.imag, out.real))]


def s_plane(z: np.ndarray, dt: float | None) -> np.ndarray:
    """Equivalent s-plane values ``log(z)/T`` of z-plane roots (continuous: unchanged)."""
    if dt is None:
        return z
    z = z[np.abs(z) > 1e-12]
    return np.log(z.astype(complex)) / dt


def random_columns(B: np.ndarray, k: int, bnorm: float, rng: np.random.Generator) -> np.ndarray:
    """``k`` seeded random unit directions orthogonal to range(B) and each other, scaled to bnorm."""
    n = B.shape[0]
    basis = sla.orth(B)
    cols = []
    for _ in range(k):
        v = rng.standard_normal(n)
        v = v - basis @ (basis.T @ v)
        v = v / np.linalg.norm(v)
        basis = np.hstack([basis, v[:, None]])
        cols.append(bnorm * v)
    return np.column_stack(cols) if cols else np.zeros((n, 0))


def placement_candidates(A: np.ndarray, B: np.ndarray, Baug: np.ndarray, C: np.ndarray, first: np.ndarray,
                         given: np.ndarray, fixed: np.ndarray, radius: float, bnorm: float,
                         rng: np.random.Generator, *, candidates: int,
                         score: Callable[[np.ndarray], float] | None, require_minimum_phase: bool,
                         explicit: bool, problems: list[str], dt: float | None = None,
                         names: Names = INPUT) -> list[tuple[float, int, np.ndarray]]:
    """Verified candidates ``(score, index, Bd)`` for one choice of the first q - 1 columns."""
    _, R, N, free = place_last(A, Baug, C, np.zeros(0, dtype=complex), rng, names)
    n_given = with_conjugates(given).size
    if n_given > free:
        raise InputError(
            "zeros", f"{n_given} requested but the squared-up plant has only {free} free zero(s) "
            f"(fixed zeros of the plant: {fmt_values(fixed) or 'none'})"
        )
    # default locations for the remaining free zeros, kept apart from the requested and the
    # fixed zeros (the placement condition is degenerate at a fixed zero)
    taken = np.concatenate([with_conjugates(given), fixed])
    extra = default_zero_locations(free - n_given, radius)
    scale = radius
    if dt is not None:
        extra, scale = np.exp(extra * dt), 1.0
    for _ in range(8):
        if not (taken.size and extra.size) or np.min(np.abs(extra[:, None] - taken[None, :])) > 1e-3 * scale:
            break
        extra = extra * 1.37 if dt is None else extra * 0.8
    targets_half = np.concatenate([given, extra[extra.imag >= 0]])
    want = with_conjugates(targets_half)
    try:
        b, R, N, _ = place_last(A, Baug, C, targets_half, rng, names)
        cands = [b]
    except ValueError:
        if explicit:
            raise
        # the zero polynomials reachable from R have gaps in degree: no exact placement, so
        # draw members of R and keep those that are minimum phase
        want = np.zeros(0, dtype=complex)
        cands = [in_span(R, rng.standard_normal(R.shape[0])) for _ in range(20)]
        cands = [canonical_sign(c / np.linalg.norm(c)) for c in cands]
        b = cands[0]
    for _ in range(max(candidates - 1, 0)):
        if N.shape[1] == 0:
            break
        c = b + in_span(N, rng.standard_normal(N.shape[0])) * rng.uniform(0.1, 1.0)
        cands.append(c / np.linalg.norm(c))
    good: list[tuple[float, int, np.ndarray]] = []
    for i, c in enumerate(cands):
        Bd = np.hstack([first, bnorm * c[:, None]])
        res = transmission_zeros((A, np.hstack([B, Bd]), C))
        if res.degenerate:
            problems.append("the squared plant is degenerate")
            continue
        placed = all(np.min(np.abs(res.zeros - w), initial=np.inf) <= 1e-6 * max(1.0, abs(w)) for w in want)
        # the default locations only serve to get a minimum-phase plant: when a high-degree zero
        # polynomial is placed inexactly (ill-conditioned for many free zeros), a result that is
        # minimum phase all the same is kept; explicitly requested zeros must be met
        if not placed and explicit:
            problems.append(f"placing {fmt_values(want)} gave zeros {fmt_values(res.zeros)}")
            continue
        if not placed and unstable_part(res.zeros, dt).size:
            bad = unstable_part(res.zeros, dt)
            problems.append(f"placing {want.size} default zeros was inexact and left {bad.size} unstable: {fmt_values(bad)}")
            continue
        if require_minimum_phase and unstable_part(res.zeros, dt).size:
            problems.append(f"non-minimum-phase zeros {fmt_values(unstable_part(res.zeros, dt))}")
            continue
        good.append((float(score(Bd)) if score is not None else 0.0, i, Bd))
    return good
