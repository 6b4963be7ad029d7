"""Uncertain state-space systems (MATLAB ``uss``) as upper LFTs of a certain system.

``USS`` keeps its system matrix ``S(Delta) = [[A, B], [C, D]]`` as one uncertain matrix, so the
uncertain system is exactly ``F_u(H, Delta)`` with the certain system ``H`` (inputs ``[w; u]``,
outputs ``[z; y]``, ``w = Delta z``): with ``S = F_u(N, Delta)``,

    dx = A0 x + N21_x w + B0 u,   z = N12_x x + N11 w + N12_u u,   y = C0 x + N21_y w + D0 u

(Zhou, Doyle & Glover 1996, sec. 10.1-10.2; Skogestad & Postlethwaite 2005, sec. 8.2 and 8.3,
the ``N Delta``-structure). Interconnections (series, parallel, feedback) are formed on the
system matrices with exact LFT arithmetic, so the closed loop is again a USS whose parameters are
repeated only as :func:`lqgltr.uncertain.lft.reduce` leaves them. Continuous (``dt=None``) and
discrete (``dt > 0``) time.
"""

from __future__ import annotations

import functools
import sys
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from lqgltr._lazy import lazy_module
from lqgltr.errors import InputError
from lqgltr.lti import SystemData, check_dt, same_dt, sampled_ss_data
from lqgltr.uncertain import lft as _lft
from lqgltr.uncertain.matrices import UMatrix, as_umatrix, normalized, umat

if TYPE_CHECKING:
    import control
else:  # loaded when a python-control system is built: the analyses work on arrays
    control = lazy_module("control")

__all__ = ["USS", "as_system", "as_uss", "feedback", "lft", "usample", "uss", "usubs"]


def _is_control(x: Any) -> bool:
    """``x`` is a python-control ``StateSpace`` or ``TransferFunction`` (without loading
    python-control: such an object exists only once it is loaded)."""
    mod = sys.modules.get("control")
    return mod is not None and isinstance(x, (mod.StateSpace, mod.TransferFunction))


class USS:
    """An uncertain linear time-invariant system.

    Attributes
    ----------
    nominal : control.StateSpace
        The system with every parameter at its nominal value.
    uncertainties : dict of str to UReal
    lft : tuple (control.StateSpace, blocks)
        ``H`` with inputs ``[w; u]`` and outputs ``[z; y]`` and ``blocks = ((name, reps), ...)``:
        the system is ``F_u(H, Delta)``, ``Delta`` in normalized units (``[-1, 1]`` the box).
    nstates, ninputs, noutputs : int
    dt : float or None

    A USS is immutable: its parts ``A``, ``B``, ``C``, ``D`` (each a structured reduction of the
    system matrix) and ``lft`` are computed once, when first read.
    """

    __array_ufunc__ = None

    def __init__(self, S: UMatrix, nstates: int, dt: float | None) -> None:
        self.S, self.nstates, self.dt = S, int(nstates), dt
        self.noutputs = S.shape[0] - self.nstates
        self.ninputs = S.shape[1] - self.nstates

    # ---------------------------------------------------------------- parts
    @functools.cached_property
    def A(self) -> UMatrix:
        n = self.nstates
        return self.S[:n, :n]

    @functools.cached_property
    def B(self) -> UMatrix:
        n = self.nstates
        return self.S[:n, n:]

    @functools.cached_property
    def C(self) -> UMatrix:
        n = self.nstates
        return self.S[n:, :n]

    @functools.cached_property
    def D(self) -> UMatrix:
        n = self.nstates
        return self.S[n:, n:]

    @property
    def uncertainties(self) -> dict[str, Any]:
        return self.S.uncertainties

    @property
    def nominal(self) -> control.StateSpace:
        return self._ss(self.S.nominal)

    @functools.cached_property
    def lft(self) -> tuple[control.StateSpace, _lft.Blocks]:
        A, B, C, D, blocks = self.lft_matrices
        return control.ss(A, B, C, D, 0 if self.dt is None else self.dt), blocks

    @functools.cached_property
    def lft_matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, _lft.Blocks]:
        """``(A, B, C, D, blocks)`` of :attr:`lft` as arrays (without python-control)."""
        M, blocks = self.S.lft
        q, n = sum(r for _, r in blocks), self.nstates
        # rows of M: [z; x'; y], columns: [w; x; u]  ->  H: states x, inputs [w; u], outputs [z; y]
        z, x, y = slice(0, q), slice(q, q + n), slice(q + n, None)
        A = M[x, x]
        B = np.hstack([M[x, z], M[x, y]])
        C = np.vstack([M[z, x], M[y, x]])
        D = np.block([[M[z, z], M[z, y]], [M[y, z], M[y, y]]])
        return A, B, C, D, blocks

    def _ss(self, S: np.ndarray) -> control.StateSpace:
        n = self.nstates
        return control.ss(S[:n, :n], S[:n, n:], S[n:, :n], S[n:, n:], 0 if self.dt is None else self.dt)

    def usubs(self, values: Mapping[str, float]) -> control.StateSpace:
        """The system at actual parameter values (missing names at nominal)."""
        return self._ss(self.S.usubs(values))

    def matrices_at(self, values: Mapping[str, float]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(A, B, C, D)`` of :meth:`usubs` as arrays, without building a ``control.StateSpace``
        (the searches over the box evaluate thousands of points)."""
        S, n = self.S.usubs(values), self.nstates
        return tuple(np.ascontiguousarray(X, dtype=float) for X in (S[:n, :n], S[:n, n:], S[n:, :n], S[n:, n:]))

    def sample(self, n: int, seed: Any = None) -> list[tuple[dict[str, float], control.StateSpace]]:
        """``n`` systems at parameters drawn uniformly in the normalized box (MATLAB ``usample``).

        Returns a list of ``(values, system)``, ``values`` the actual parameter values. The same
        ``seed`` gives the same draws (``numpy.random.default_rng``, one uniform per name in
        sorted name order per sample).
        """
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
            raise InputError("n", f"must be a non-negative integer, got {n!r}")
        rng = np.random.default_rng(seed)
        elems = self.uncertainties
        out = []
        for _ in range(int(n)):
            vals = {k: e.value(float(rng.uniform(-1.0, 1.0))) for k, e in elems.items()}
            out.append((vals, self.usubs(vals)))
        return out

    def __repr__(self) -> str:
        reps = ", ".join(f"{k}: {r}x" for k, r in self.S.lft[1]) or "certain"
        t = "continuous" if self.dt is None else f"dt={self.dt:g}"
        return (f"USS({self.nstates} states, {self.noutputs} outputs, {self.ninputs} inputs, {t}; "
                f"{reps})")

    # ----------------------------------------------------- interconnections
    def __mul__(self, other: Any) -> USS:
        return series(as_uss(other, "other", self.dt), self)

    def __rmul__(self, other: Any) -> USS:
        return series(self, as_uss(other, "other", self.dt))

    def __add__(self, other: Any) -> USS:
        return parallel(self, as_uss(other, "other", self.dt))

    def __radd__(self, other: Any) -> USS:
        return parallel(as_uss(other, "other", self.dt), self)

    def __neg__(self) -> USS:
        n = self.nstates
        return _make(self.A, self.B, -self.C, -self.D, n, self.dt) if n else USS(umat([[-self.D]]), 0, self.dt)

    def __sub__(self, other: Any) -> USS:
        return parallel(self, -as_uss(other, "other", self.dt))

    def __rsub__(self, other: Any) -> USS:
        return parallel(as_uss(other, "other", self.dt), -self)

    def __getitem__(self, key: Any) -> USS:
        """``usys[outputs, inputs]``: the subsystem on the same states."""
        if not isinstance(key, tuple) or len(key) != 2:
            raise InputError("key", "index a system as usys[outputs, inputs]")
        n = self.nstates
        rows = np.atleast_1d(np.arange(self.noutputs)[key[0]])
        cols = np.atleast_1d(np.arange(self.ninputs)[key[1]])
        r = np.concatenate([np.arange(n), n + rows])
        c = np.concatenate([np.arange(n), n + cols])
        return USS(self.S[r, :][:, c], n, self.dt)

    def __truediv__(self, other: Any) -> USS:
        g = as_umatrix(other, "other")
        if g.shape != (1, 1):
            raise InputError("other", f"a system can only be divided by a scalar, got shape {g.shape}")
        return series(USS(g.inv() * np.eye(self.ninputs), 0, self.dt), self)

    def feedback(self, other: Any = 1, sign: int = -1) -> USS:
        """``feedback(self, other, sign)`` (see :func:`feedback`)."""
        return feedback(self, other, sign)


def _make(A: Any, B: Any, C: Any, D: Any, n: int, dt: float | None) -> USS:
    if n == 0:
        return USS(as_umatrix(D, "D"), 0, dt)
    return USS(umat([[A, B], [C, D]]), n, dt)


def uss(A: Any, B: Any, C: Any, D: Any, dt: Any = None) -> USS:
    """Uncertain state-space system from uncertain or plain matrices, MATLAB ``uss(A, B, C, D)``.

    Parameters
    ----------
    A, B, C, D : array_like or UMatrix
        ``n x n``, ``n x m``, ``p x n``, ``p x m`` (numbers, arrays, ureals, uncertain matrices,
        or nested lists of them as for :func:`~lqgltr.uncertain.matrices.umat`).
    dt : float, optional
        Sampling period [s]; ``None`` (or 0) for continuous time.

    Returns
    -------
    USS
    """
    dtv = check_dt("dt", dt)
    Am, Bm, Cm, Dm = (umat(x) if isinstance(x, list) else as_umatrix(x, k)
                      for k, x in (("A", A), ("B", B), ("C", C), ("D", D)))
    n = Am.shape[0]
    if Am.shape != (n, n):
        raise InputError("A", f"must be square, got {Am.shape[0]}x{Am.shape[1]}")
    if Bm.shape[0] != n:
        raise InputError("B", f"must have {n} rows, got {Bm.shape[0]}")
    if Cm.shape[1] != n:
        raise InputError("C", f"must have {n} columns, got {Cm.shape[1]}")
    if Dm.shape != (Cm.shape[0], Bm.shape[1]):
        raise InputError("D", f"must be {Cm.shape[0]}x{Bm.shape[1]}, got {Dm.shape[0]}x{Dm.shape[1]}")
    return _make(Am, Bm, Cm, Dm, n, dtv)


def as_uss(x: Any, name: str, dt: float | None = None) -> USS:
    """A USS from a USS, a python-control system, a :class:`lqgltr.lti.SystemData`, or a
    (possibly uncertain) static gain."""
    if isinstance(x, USS):
        return x
    if _is_control(x) or isinstance(x, SystemData):
        A, B, C, D, xdt = sampled_ss_data(name, x)
        return _make(A, B, C, D, A.shape[0], xdt)
    return USS(as_umatrix(x, name), 0, dt)


def as_system(x: Any, name: str) -> USS:
    """A USS from a USS or a python-control system with at least one state: the argument of an
    analysis over time or frequency. A number, an array, an uncertain matrix or anything else
    raises :class:`InputError` naming ``name``."""
    if not (isinstance(x, (USS, SystemData)) or _is_control(x)):
        raise InputError(name, "must be an uncertain system (lqgltr.uss) or a python-control system, "
                               f"got {type(x).__name__}")
    g = as_uss(x, name)
    if g.nstates == 0:
        raise InputError(name, "is a static gain (no states): there is no dynamics to analyse")
    return g


def _certain_part(x: Any, name: str) -> None:
    """Check one certain part of :func:`feedback` (a python-control system, a number or a real
    matrix), so that python-control is never handed a string or an object it rejects."""
    if not (_is_control(x) or isinstance(x, SystemData)):
        as_umatrix(x, name)  # raises InputError naming ``name``


def _dt(a: USS, b: USS) -> float | None:
    """Common sampling period; a static gain (no state) fits any."""
    if a.nstates == 0:
        return b.dt
    if b.nstates == 0:
        return a.dt
    same_dt("other", b.dt, "the uncertain system", a.dt)
    return a.dt


def _zeros(r: int, c: int) -> np.ndarray:
    return np.zeros((r, c))


def series(g1: USS, g2: USS) -> USS:
    """``g2 * g1``: ``g1``'s output drives ``g2`` (python-control's ``g2 * g1``)."""
    g1, g2 = _scalar_promote(g1, g2.ninputs), g2
    if g2.ninputs != g1.noutputs:
        raise InputError("other", f"{g1.noutputs} outputs cannot drive {g2.ninputs} inputs")
    n1, n2, dt = g1.nstates, g2.nstates, _dt(g1, g2)
    D = g2.D @ g1.D
    if n1 + n2 == 0:
        return USS(D, 0, dt)
    A = _blocks([[g1.A, _zeros(n1, n2)], [g2.B @ g1.C, g2.A]], n1, n2, n1, n2)
    B = _blocks([[g1.B], [g2.B @ g1.D]], n1, n2, g1.ninputs, None)
    C = _blocks([[g2.D @ g1.C, g2.C]], None, None, n1, n2)
    return _make(A, B, C, D, n1 + n2, dt)


def parallel(g1: USS, g2: USS) -> USS:
    """``g1 + g2`` (same input and output counts; a scalar gain broadcasts)."""
    g1 = _scalar_promote(g1, g2.noutputs, square=True) if g1.nstates == 0 else g1
    g2 = _scalar_promote(g2, g1.noutputs, square=True) if g2.nstates == 0 else g2
    if (g1.noutputs, g1.ninputs) != (g2.noutputs, g2.ninputs):
        raise InputError("other", f"sizes {g1.noutputs}x{g1.ninputs} and {g2.noutputs}x{g2.ninputs} differ")
    n1, n2, dt = g1.nstates, g2.nstates, _dt(g1, g2)
    D = g1.D + g2.D
    if n1 + n2 == 0:
        return USS(D, 0, dt)
    A = _blocks([[g1.A, _zeros(n1, n2)], [_zeros(n2, n1), g2.A]], n1, n2, n1, n2)
    B = _blocks([[g1.B], [g2.B]], n1, n2, g1.ninputs, None)
    C = _blocks([[g1.C, g2.C]], None, None, n1, n2)
    return _make(A, B, C, D, n1 + n2, dt)


def _blocks(rows: list[list[Any]], r1: int | None, r2: int | None, c1: int | None, c2: int | None) -> UMatrix:
    """Block matrix that drops the block rows/columns of an empty (0-state) part."""
    keep_r = [i for i, r in enumerate([r1, r2][: len(rows)]) if r is None or r > 0]
    keep_c = [j for j, c in enumerate([c1, c2][: len(rows[0])]) if c is None or c > 0]
    return umat([[rows[i][j] for j in keep_c] for i in keep_r])


def _scalar_promote(g: USS, k: int, square: bool = False) -> USS:
    """A 1x1 static gain times ``I_k`` (python-control's scalar broadcasting)."""
    if g.nstates == 0 and (g.noutputs, g.ninputs) == (1, 1) and k != 1:
        return USS(g.D * np.eye(k), 0, g.dt)
    return g


def feedback(sys1: Any, sys2: Any = 1, sign: int = -1) -> Any:
    """Feedback interconnection ``u1 = r + sign * sys2 y1``, ``y = y1``, MATLAB/python-control
    ``feedback(sys1, sys2, sign)``, for certain and uncertain systems alike.

    Parameters
    ----------
    sys1, sys2 : USS, control.StateSpace, TransferFunction, UMatrix, number or array
        Forward and feedback paths (``sys2`` defaults to the unit gain).
    sign : {-1, 1}
        -1 (default) negative feedback.

    Returns
    -------
    USS or control.StateSpace
        A ``control.StateSpace`` (from :func:`control.feedback`) when neither part is uncertain.

    Notes
    -----
    With ``F = (I - sign D2 D1)^{-1}`` (an exact LFT inverse when the D matrices are uncertain)
    the closed loop is ``A = [[A1 + s B1 F D2 C1, s B1 F C2], [B2 (I + s D1 F D2) C1,
    A2 + s B2 D1 F C2]]``, ``B = [[B1 F], [B2 D1 F]]``, ``C = [(I + s D1 F D2) C1, s D1 F C2]``,
    ``D = D1 F`` (``s = sign``).
    """
    if sign not in (-1, 1) or isinstance(sign, bool):
        raise InputError("sign", f"must be -1 or 1, got {sign!r}")
    if not isinstance(sys1, (USS, UMatrix)) and not isinstance(sys2, (USS, UMatrix)):
        _certain_part(sys1, "sys1")
        _certain_part(sys2, "sys2")
        sys1, sys2 = (x.ss() if isinstance(x, SystemData) else x for x in (sys1, sys2))
        return control.feedback(sys1, sys2, sign=sign)
    g1 = as_uss(sys1, "sys1", getattr(sys2, "dt", None) or None)
    g2 = _scalar_promote(as_uss(sys2, "sys2", g1.dt), g1.noutputs)
    if (g2.ninputs, g2.noutputs) != (g1.noutputs, g1.ninputs):
        raise InputError("sys2", f"must be {g1.ninputs}x{g1.noutputs} to close the loop of sys1, "
                                 f"got {g2.noutputs}x{g2.ninputs}")
    dt, s = _dt(g1, g2), float(sign)
    n1, n2 = g1.nstates, g2.nstates
    F = (as_umatrix(np.eye(g1.ninputs), "I") - s * (g2.D @ g1.D)).inv()
    E = as_umatrix(np.eye(g1.noutputs), "I") + s * (g1.D @ F @ g2.D)
    D = g1.D @ F
    if n1 + n2 == 0:
        return USS(D, 0, dt)
    A = _blocks([[g1.A + s * (g1.B @ F @ g2.D @ g1.C), s * (g1.B @ F @ g2.C)],
                 [g2.B @ E @ g1.C, g2.A + s * (g2.B @ g1.D @ F @ g2.C)]], n1, n2, n1, n2)
    B = _blocks([[g1.B @ F], [g2.B @ g1.D @ F]], n1, n2, g1.ninputs, None)
    C = _blocks([[E @ g1.C, s * (g1.D @ F @ g2.C)]], None, None, n1, n2)
    return _make(A, B, C, D, n1 + n2, dt)


def lft(F: Any, K: Any) -> Any:
    """Lower LFT ``F_l(F, K)``: ``K`` closes the last outputs of ``F`` onto its last inputs
    (MATLAB ``lft(F, K)`` with ``K`` the smaller system). States of ``F`` and ``K`` are kept once.

    With ``R = (I - Dk D22)^{-1}`` and ``u2 = R (Ck xk + Dk C2 x + Dk D21 w)`` the closed loop is
    formed on the partitions (Zhou, Doyle & Glover 1996, sec. 10.1); uncertain matrices make an
    exact LFT.
    """
    f = as_uss(F, "F")
    k = as_uss(K, "K", f.dt)
    nu, ny = k.noutputs, k.ninputs
    if nu > f.ninputs or ny > f.noutputs:
        raise InputError("K", f"{k.noutputs}x{k.ninputs} does not fit F ({f.noutputs}x{f.ninputs})")
    dt, n, nk = _dt(f, k), f.nstates, k.nstates
    m1, p1 = f.ninputs - nu, f.noutputs - ny
    B, C, D = f.B, f.C, f.D
    B1, B2, C1, C2 = B[:, :m1], B[:, m1:], C[:p1, :], C[p1:, :]
    D11, D12, D21, D22 = D[:p1, :m1], D[:p1, m1:], D[p1:, :m1], D[p1:, m1:]
    R = (as_umatrix(np.eye(nu), "I") - k.D @ D22).inv()
    Uw = R @ k.D @ D21
    Dcl = D11 + D12 @ Uw
    if n + nk == 0:
        return USS(Dcl, 0, dt)
    Ux = R @ k.D @ C2 if n else None
    Uk = R @ k.C if nk else None
    rows_a, rows_b = [], []
    if n:
        rows_a.append([f.A + B2 @ Ux] + ([B2 @ Uk] if nk else []))
        rows_b.append([B1 + B2 @ Uw])
    if nk:
        y2x = [k.B @ (C2 + D22 @ Ux)] if n else []
        rows_a.append(y2x + [k.A + k.B @ D22 @ Uk])
        rows_b.append([k.B @ (D21 + D22 @ Uw)])
    Ccl = umat([([C1 + D12 @ Ux] if n else []) + ([D12 @ Uk] if nk else [])])
    return _make(umat(rows_a), umat(rows_b), Ccl, Dcl, n + nk, dt)


def usubs(usys: Any, values: Mapping[str, float]) -> Any:
    """Substitute actual parameter values (MATLAB ``usubs``); missing names stay nominal.

    Returns a ``control.StateSpace`` for a :class:`USS` and an ndarray for an uncertain matrix.
    """
    if isinstance(usys, (USS, UMatrix)):
        return usys.usubs(values)
    raise InputError("usys", f"must be an uncertain system or matrix, got {type(usys).__name__}")


def usample(usys: USS, n: int, seed: Any = None) -> list[tuple[dict[str, float], control.StateSpace]]:
    """``usys.sample(n, seed)``."""
    if not isinstance(usys, USS):
        raise InputError("usys", f"must be an uncertain system, got {type(usys).__name__}")
    return usys.sample(n, seed)


def delta_of(usys: USS | UMatrix, values: Mapping[str, float]) -> dict[str, float]:
    """Normalized ``delta`` of actual values (the inverse of each element's map)."""
    return normalized(usys.uncertainties, values)
