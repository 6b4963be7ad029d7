"""Constant upper linear fractional transformations with repeated real scalar blocks.

An uncertain matrix is ``X(Delta) = F_u(M, Delta) = M22 + M21 Delta (I - M11 Delta)^{-1} M12``
with ``Delta = blockdiag(delta_1 I_{r_1}, ..., delta_k I_{r_k})``, one real scalar ``delta_i`` in
normalized units per uncertain parameter, repeated ``r_i`` times (Zhou, Doyle & Glover, *Robust
and Optimal Control*, 1996, sec. 10.2; Skogestad & Postlethwaite, *Multivariable Feedback
Control*, 2nd ed., 2005, sec. 8.2). Sums, products, inverses and block concatenations of LFTs are
LFTs (Zhou, Doyle & Glover 1996, sec. 10.2, Lemma 10.3 and the star-product formulas), so every
rational function of the parameters is represented exactly.

Repetitions are kept small by :func:`reduce`: an exact structured Kalman reduction. The span of
``Delta M12`` and its images under ``Delta M11`` is a direct sum of subspaces of the blocks'
coordinates; projecting each block onto an orthonormal basis of its part commutes with
``Delta``, so ``F_u`` is unchanged for every ``Delta``; the dual (observability) projection
follows. For a parameter that enters affinely (``X = X0 + f(p) X1``, ``f`` the normalizing map
of :mod:`lqgltr.uncertain.elements`) the reduction leaves ``rank(X1)`` repetitions, not one per
entry; in general a parameter keeps at most the sum of the ranks of the terms it enters (a
polynomial of degree ``d`` in it, ``d`` per rank). Minimality of multidimensional realizations is
open in general (Beck & Doyle, "A necessary and sufficient minimality condition for uncertain
systems", IEEE TAC 44(10), 1999 give the structured-similarity condition); this reduction removes
every structurally uncontrollable or unobservable direction found by orthogonal projection.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from lqgltr.errors import InputError

__all__ = [
    "LFT",
    "Blocks",
    "add",
    "concat",
    "constant",
    "evaluate",
    "inverse",
    "kron_eye",
    "matmul",
    "reduce",
    "select",
    "transpose",
]

#: ``((name, repetitions), ...)`` in the order of the rows of ``M11``, names sorted, unique.
Blocks = tuple[tuple[str, int], ...]

#: Relative threshold (of the largest entry of M) under which a direction is dropped.
RANK_TOL = 1e-11


@dataclass(frozen=True)
class LFT:
    """``F_u(M, Delta)`` stored by its four partitions and the block structure of ``Delta``."""

    M11: np.ndarray
    M12: np.ndarray
    M21: np.ndarray
    M22: np.ndarray
    blocks: Blocks

    @property
    def shape(self) -> tuple[int, int]:
        return self.M22.shape

    @property
    def q(self) -> int:
        return self.M11.shape[0]

    def matrix(self) -> np.ndarray:
        """The full coefficient matrix ``[[M11, M12], [M21, M22]]``."""
        return np.block([[self.M11, self.M12], [self.M21, self.M22]])


def constant(X: np.ndarray) -> LFT:
    """A certain matrix (no uncertain channel)."""
    X = np.atleast_2d(np.asarray(X, dtype=float))
    r, c = X.shape
    return LFT(np.zeros((0, 0)), np.zeros((0, c)), np.zeros((r, 0)), X.copy(), ())


def expand(blocks: Blocks) -> list[str]:
    """The name of every row of ``Delta`` (a block of ``r`` repetitions gives ``r`` rows)."""
    return [name for name, r in blocks for _ in range(r)]


def delta_diag(blocks: Blocks, delta: Mapping[str, float]) -> np.ndarray:
    """Diagonal of ``Delta`` for normalized values ``delta`` (missing names are 0, nominal)."""
    return np.array([float(delta.get(name, 0.0)) for name in expand(blocks)], dtype=float)


def evaluate(a: LFT, delta: Mapping[str, float]) -> np.ndarray:
    """``F_u(M, Delta)`` at normalized values; an ill-posed ``I - M11 Delta`` is refused."""
    if a.q == 0:
        return a.M22.copy()
    d = delta_diag(a.blocks, delta)
    E = np.eye(a.q) - a.M11 * d[None, :]
    if np.linalg.cond(E) > 1e13:
        raise InputError("values", "the uncertain model is not defined there (I - M11 Delta is singular)")
    return a.M22 + (a.M21 * d[None, :]) @ np.linalg.solve(E, a.M12)


def _group(a: LFT) -> LFT:
    """Permute the channels so that equal names are adjacent and sorted (stable)."""
    names = expand(a.blocks)
    order = sorted(range(len(names)), key=lambda i: names[i])
    p = np.array(order, dtype=int)
    blocks: list[tuple[str, int]] = []
    for i in p:
        if blocks and blocks[-1][0] == names[i]:
            blocks[-1] = (names[i], blocks[-1][1] + 1)
        else:
            blocks.append((names[i], 1))
    return LFT(a.M11[np.ix_(p, p)], a.M12[p, :], a.M21[:, p], a.M22, tuple(blocks))


def _stack(a: LFT, b: LFT, M11: np.ndarray, M12: np.ndarray, M21: np.ndarray, M22: np.ndarray) -> LFT:
    return reduce(_group(LFT(M11, M12, M21, M22, a.blocks + b.blocks)))


def add(a: LFT, b: LFT) -> LFT:
    """``F_u(a) + F_u(b)`` (same shape)."""
    z12 = np.zeros((a.q, b.q))
    M11 = np.block([[a.M11, z12], [z12.T, b.M11]])
    return _stack(a, b, M11, np.vstack([a.M12, b.M12]), np.hstack([a.M21, b.M21]), a.M22 + b.M22)


def matmul(a: LFT, b: LFT) -> LFT:
    """``F_u(a) @ F_u(b)``: ``z_a`` sees ``b``'s output, so ``M11`` is block upper triangular."""
    M11 = np.block([[a.M11, a.M12 @ b.M21], [np.zeros((b.q, a.q)), b.M11]])
    M12 = np.vstack([a.M12 @ b.M22, b.M12])
    M21 = np.hstack([a.M21, a.M22 @ b.M21])
    return _stack(a, b, M11, M12, M21, a.M22 @ b.M22)


def concat(a: LFT, b: LFT, axis: int) -> LFT:
    """``[F_u(a), F_u(b)]`` (``axis=1``) or ``[F_u(a); F_u(b)]`` (``axis=0``)."""
    if a.shape[1 - axis] != b.shape[1 - axis]:
        raise InputError("blocks", f"shapes {a.shape} and {b.shape} do not concatenate along axis {axis}")
    z = np.zeros((a.q, b.q))
    M11 = np.block([[a.M11, z], [z.T, b.M11]])
    if axis == 1:
        M12 = _block_diag(a.M12, b.M12)
        M21 = np.hstack([a.M21, b.M21])
        M22 = np.hstack([a.M22, b.M22])
    else:
        M12 = np.vstack([a.M12, b.M12])
        M21 = _block_diag(a.M21, b.M21)
        M22 = np.vstack([a.M22, b.M22])
    return _stack(a, b, M11, M12, M21, M22)


def inverse(a: LFT) -> LFT:
    """``F_u(a)^{-1}``, which needs the nominal ``M22`` invertible (Zhou, Doyle & Glover 1996,
    sec. 10.2): ``[[M11 - M12 M22^-1 M21, M12 M22^-1], [-M22^-1 M21, M22^-1]]``."""
    r, c = a.shape
    if r != c:
        raise InputError("matrix", f"must be square to invert, got {r}x{c}")
    if np.linalg.cond(a.M22) > 1e13:
        raise InputError("matrix", "its nominal value is singular: no LFT inverse")
    Mi = np.linalg.inv(a.M22)
    return reduce(LFT(a.M11 - a.M12 @ Mi @ a.M21, a.M12 @ Mi, -Mi @ a.M21, Mi, a.blocks))


def transpose(a: LFT) -> LFT:
    """``F_u(a)^T = F_u(M^T)`` (``Delta`` is diagonal, hence symmetric)."""
    return LFT(a.M11.T.copy(), a.M21.T.copy(), a.M12.T.copy(), a.M22.T.copy(), a.blocks)


def select(a: LFT, rows: np.ndarray, cols: np.ndarray) -> LFT:
    """Sub-matrix ``F_u(a)[rows][:, cols]`` (index arrays)."""
    return reduce(LFT(a.M11, a.M12[:, cols], a.M21[rows, :], a.M22[np.ix_(rows, cols)], a.blocks))


def kron_eye(a: LFT, k: int) -> LFT:
    """``I_k (x) F_u(a)`` as block-diagonal copies, each parameter repeated ``k`` times more."""
    eye = np.eye(k)
    out = LFT(np.kron(eye, a.M11), np.kron(eye, a.M12), np.kron(eye, a.M21), np.kron(eye, a.M22),
              tuple((name, r * k) for name, r in a.blocks))
    # kron(eye, .) interleaves the copies block by block: regroup by name
    names = [name for _ in range(k) for name in expand(a.blocks)]
    order = np.array(sorted(range(len(names)), key=lambda i: names[i]), dtype=int)
    return reduce(LFT(out.M11[np.ix_(order, order)], out.M12[order], out.M21[:, order], out.M22, out.blocks))


def _block_diag(*blocks: np.ndarray) -> np.ndarray:
    """``scipy.linalg.block_diag`` of 2-D arrays (the same matrix): the reductions place blocks
    thousands of times per interconnection, where scipy's array-API dispatch costs 15x the copy."""
    out = np.zeros((sum(b.shape[0] for b in blocks), sum(b.shape[1] for b in blocks)),
                   dtype=np.result_type(*blocks) if blocks else float)
    i = j = 0
    for b in blocks:
        out[i:i + b.shape[0], j:j + b.shape[1]] = b
        i, j = i + b.shape[0], j + b.shape[1]
    return out


def _orth(X: np.ndarray, tol: float) -> np.ndarray:
    if X.size == 0:
        return np.zeros((X.shape[0], 0))
    U, s, _ = np.linalg.svd(X, full_matrices=False)
    return U[:, : int(np.sum(s > tol))]


def _slices(blocks: Blocks) -> list[slice]:
    out, i = [], 0
    for _, r in blocks:
        out.append(slice(i, i + r))
        i += r
    return out


def _reachable(M11: np.ndarray, M12: np.ndarray, sl: list[slice], tols: list[float]) -> list[np.ndarray]:
    """Per-block orthonormal bases of the smallest block-structured subspace containing the
    block rows of ``M12`` and invariant under ``P_i M11`` (``P_i`` the block projections);
    directions of block ``i`` with singular values below ``tols[i]`` are dropped."""
    V = [_orth(M12[s_, :], t) for s_, t in zip(sl, tols)]
    changed = True
    while changed:
        changed = False
        for i, si in enumerate(sl):
            parts = [V[i]] + [M11[si, sj] @ V[j] for j, sj in enumerate(sl) if V[j].shape[1]]
            W = _orth(np.hstack(parts), tols[i])
            if W.shape[1] > V[i].shape[1]:
                V[i], changed = W, True
    return V


def _norms(a: LFT) -> tuple[np.ndarray, np.ndarray]:
    """Norms of every channel's row of ``[M11, M12]`` and column of ``[M11; M21]``."""
    rows = np.linalg.norm(np.hstack([a.M11, a.M12]), axis=1)
    cols = np.linalg.norm(np.vstack([a.M11, a.M21]), axis=0)
    return rows, cols


def _tols(a: LFT, ref: list[float], side: int) -> list[float]:
    """Rank thresholds per block: :data:`RANK_TOL` times the block's largest channel
    contribution ``ref`` (row norm x column norm, measured before any cancellation) divided by
    the current size of the other side (columns for the controllability pass, ``side=1``;
    rows for the observability pass, ``side=0``). The decision is invariant to the scaling of
    a channel and of the certain part (large controller gains keep their parameters), and
    exact cancellations (``p - p``) fall below it."""
    rows, cols = _norms(a)
    other = cols if side == 1 else rows
    dim = sum(a.M11.shape) + sum(a.M22.shape)
    out = []
    for s_, r in zip(_slices(a.blocks), ref):
        o = float(other[s_].max(initial=0.0))
        out.append(RANK_TOL * dim * r / o if o > 0 else np.inf)
    return out


def _project(a: LFT, V: list[np.ndarray]) -> LFT:
    """Restrict every block to the span of its basis ``V[i]`` (dropping empty blocks)."""
    T = _block_diag(*V)
    blocks = tuple((name, v.shape[1]) for (name, _), v in zip(a.blocks, V) if v.shape[1])
    return LFT(T.T @ a.M11 @ T, T.T @ a.M12, a.M21 @ T, a.M22, blocks)


def reduce(a: LFT) -> LFT:
    """Exact structured controllability then observability reduction (module docstring)."""
    if a.q == 0:
        return a
    rows, cols = _norms(a)
    ref = [float((rows[s_] * cols[s_]).max(initial=0.0)) for s_ in _slices(a.blocks)]
    c = _project(a, _reachable(a.M11, a.M12, _slices(a.blocks), _tols(a, ref, 1)))
    if c.q == 0:
        return constant(c.M22)
    kept = {n for n, _ in c.blocks}
    ref = [r for r, (n, _) in zip(ref, a.blocks) if n in kept]
    t = transpose(c)
    o = _project(t, _reachable(t.M11, t.M12, _slices(t.blocks), _tols(c, ref, 0)))
    return transpose(o) if o.q else constant(c.M22)

