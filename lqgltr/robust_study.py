"""Robustness of a study's designs over its plants' ``uncertainty:`` boxes (pure: no files).

For every plant with an ``uncertainty:`` section (:mod:`lqgltr.uncertainty_spec`) this builds

1. the uncertain design plant: the registered model's matrices evaluated with uncertain
   arithmetic (:class:`lqgltr.models.ParametricModel`, exact for rational dependence) and the
   named matrix entries ``A[i][j]``, ``B[i][j]``, ``C[i][j]`` added as ``(p - p0) E_ij``
   (:func:`uncertain_plant`);
2. for a plant designed in discrete time (``design_rate``) its zero-order-hold equivalent
   (:func:`uncertain_zoh`): the ZOH map ``exp([[A, B], [0, 0]] T)`` is not rational in the
   parameters, so it is replaced by its diagonal Padé approximant of order ``[2/2]`` (rational,
   exact LFT) corrected so that the nominal is the exact ZOH plant of the design; the remaining
   error is ``O(|X|^5 / 720)`` in the parameter dependence, ``X = [[A, B], [0, 0]] T`` (Moler &
   Van Loan 2003, sec. 3), and every destabilizing point is re-checked on the exact ZOH plant;
3. the three closed loops of the design (the target loop, plain LQG and LQG/LTR at the chosen
   ρ), and for each: the robust stability margin bounds, the critical frequency and the
   destabilizing parameter values (:func:`lqgltr.robstab`, MATLAB semantics: 1 is the declared
   box), and the worst-case disk margin at the side the loop is broken
   (:func:`lqgltr.wcdiskmargin`).

The result (:class:`PlantRobustness`) goes into ``design.json`` / ``results.json`` under the key
``robustness`` (``docs/record.md``) and into the report's section "Robustness to parameter
uncertainty". See ``docs/robust.md``, "In a study".
"""

from __future__ import annotations

import concurrent.futures
import multiprocessing
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.linalg

from lqgltr._lazy import lazy_module
from lqgltr.analysis import disk_margins
from lqgltr.analysis.robust import robstab
from lqgltr.analysis.robust_disk import wcdiskmargin
from lqgltr.config import ResolvedPlant
from lqgltr.errors import InputError
from lqgltr.lti import SystemData, c2d_matrices
from lqgltr.models import model_parameters
from lqgltr.study import LQG_LOOP, TARGET_LOOP, PlantDesign, StudyDesign, ltr_loop_name
from lqgltr.uncertain import feedback, ureal, uss
from lqgltr.uncertain.matrices import umat

if TYPE_CHECKING:
    import control
else:  # loaded when a python-control system is built (plant_at, the nominal disk margin)
    control = lazy_module("control")

__all__ = ["LoopRobustness", "PlantRobustness", "closed_loops", "plant_at", "plant_robustness", "study_robustness",
           "uncertain_plant", "uncertain_zoh"]

#: Order of the diagonal Padé approximant of the ZOH map of an uncertain plant.
PADE_ORDER = 2
#: Loop keys of the record, in the order of the margins table.
LOOP_KEYS = ("target", "lqg", "ltr")


#: Significant digits of the mu and ray curves in the record (figure data).
CURVE_DIGITS = 6
#: A distance from the stability boundary below this is round-off (recorded as 0).
BOUNDARY_ZERO = 1e-9


def _sig(x: float, digits: int) -> float:
    return float(f"{x:.{digits - 1}e}") if np.isfinite(x) else float(x)


def _sigs(xs: Sequence[float]) -> list[float]:
    return [_sig(float(x), CURVE_DIGITS) for x in xs]


def _elements(box: Sequence[Any]) -> dict[str, Any]:
    """A ureal per :class:`lqgltr.uncertainty_spec.UncertainParameter` of the box."""
    return {u.name: ureal(u.name, u.nominal, range=(u.low, u.high)) for u in box}


def uncertain_plant(d: ResolvedPlant) -> Any:
    """The continuous design plant of ``d`` over its box, as an uncertain system (:func:`lqgltr.uss`).

    Coefficients go through the model's :class:`~lqgltr.models.ParametricModel` (their nominal is
    the registered plant); an entry parameter ``A[i][j]`` adds ``(a - a0) E_ij``. Raises
    :class:`InputError` when ``d`` has no uncertainty.
    """
    if not d.uncertainty:
        raise InputError("d", f"plant {d.name!r} has no uncertainty: section")
    elems = _elements(d.uncertainty)
    coeffs = {u.name: elems[u.name] for u in d.uncertainty if u.entry is None}
    mats: dict[str, Any] = {"A": np.array(d.A), "B": np.array(d.B), "C": np.array(d.C)}
    if coeffs:
        pm = model_parameters(next(u.model for u in d.uncertainty if u.entry is None))
        if pm is None:
            raise InputError("d", f"plant {d.name!r}: its model declares no coefficients")
        A, B, C, _ = pm.matrices(coeffs)
        mats = {"A": A, "B": B, "C": C}
    for u in d.uncertainty:
        if u.entry is not None:
            k, i, j = u.entry
            E = np.zeros(np.shape(d.A if k == "A" else d.B if k == "B" else d.C))
            E[i, j] = 1.0
            mats[k] = (elems[u.name] - u.nominal) * E + mats[k]
    return uss(mats["A"], mats["B"], mats["C"], np.array(d.D))


def plant_at(d: ResolvedPlant, values: Mapping[str, float]) -> control.StateSpace:
    """The continuous design plant of ``d`` at parameter values ``values`` (actual units; names
    left out stay nominal), in floats: the model's coefficient map and the entry offsets that
    :func:`uncertain_plant` builds uncertain (``uncertain_plant(d).usubs(values)``, without the
    cost of the uncertain arithmetic)."""
    return control.ss(*_plant_matrices(d, values))


def _plant_matrices(d: ResolvedPlant, values: Mapping[str, float]) -> tuple[np.ndarray, ...]:
    """``(A, B, C, D)`` of :func:`plant_at` (arrays, without python-control)."""
    vals = {u.name: float(values.get(u.name, u.nominal)) for u in d.uncertainty}
    A, B, C = np.array(d.A, dtype=float), np.array(d.B, dtype=float), np.array(d.C, dtype=float)
    coeffs = {u.name: vals[u.name] for u in d.uncertainty if u.entry is None}
    if coeffs:
        pm = model_parameters(next(u.model for u in d.uncertainty if u.entry is None))
        if pm is None:
            raise InputError("d", f"plant {d.name!r}: its model declares no coefficients")
        A, B, C, _ = (np.array(X, dtype=float) for X in pm.matrices(coeffs))
    mats = {"A": A, "B": B, "C": C}
    for u in d.uncertainty:
        if u.entry is not None:
            k, i, j = u.entry
            mats[k][i, j] += vals[u.name] - u.nominal
    return mats["A"], mats["B"], mats["C"], np.array(d.D, dtype=float)


def uncertain_zoh(P: Any, dt: float) -> Any:
    """Zero-order-hold equivalent of an uncertain continuous plant at sample time ``dt``.

    ``[[Phi, Gamma], [0, I]] = exp(X)``, ``X = [[A, B], [0, 0]] dt`` (Franklin, Powell & Workman
    1998, sec. 6.3), with ``exp`` replaced by the ``[2/2]`` Padé approximant
    ``N(X) D(X)^{-1} = I + X D(X)^{-1}``, ``D(X) = I - X/2 + X^2/12``, then shifted by the exact
    nominal: ``Phi(p) = Phi_zoh(p0) + Phi_pade(p) - Phi_pade(p0)`` (likewise ``Gamma``). Exact at
    the nominal, rational in the parameters (an exact LFT), error ``O(|X|^5/720)`` in the
    parameter dependence.
    """
    n, m = P.nstates, P.ninputs
    X = umat([[P.A, P.B], [np.zeros((m, n)), np.zeros((m, m))]]) * float(dt)
    eye = np.eye(n + m)
    Dm = -0.5 * X + (X @ X) * (1.0 / 12.0) + eye
    E = X @ Dm.inv() + eye
    S0 = P.S.nominal  # [[A, B], [C, D]] at the nominal
    exact_A, exact_B, _, _ = c2d_matrices(S0[:n, :n], S0[:n, n:], S0[n:, :n], S0[n:, n:], float(dt), "zoh")
    Epade0 = E.nominal
    Phi = E[:n, :n] + (np.asarray(exact_A) - Epade0[:n, :n])
    Gam = E[:n, n:] + (np.asarray(exact_B) - Epade0[:n, n:])
    return uss(Phi, Gam, P.C, P.D, dt=float(dt))


@dataclass(frozen=True)
class LoopRobustness:
    """Robustness of one closed loop of a design over the box.

    Attributes
    ----------
    key, name : str
        ``target`` / ``lqg`` / ``ltr`` and the margins-table name of the loop.
    lower, upper : float
        Bounds on the robust stability margin (normalized: 1 = the declared box; the loop is
        stable for every parameter in the box scaled by less than ``lower``).
    critical_frequency : float
        rad/s (continuous) or rad/s of the sampled loop's ``exp(j w T)`` (discrete).
    destabilizing : dict of str to float
        Parameter values (actual units) putting a closed-loop pole on the stability boundary.
    verified : bool
        The analysis confirmed the pole on the boundary at ``destabilizing``.
    exact_boundary : float
        Spectral abscissa (continuous) or radius minus 1 (discrete) of the exact closed loop at
        ``destabilizing``, on the exact ZOH plant for a discrete design (0 = on the boundary).
    disk_nominal : float
        Nominal multiloop disk margin alpha at the loop's side (NaN when not computed).
    disk_worst : (float, float)
        Bounds on the worst-case multiloop disk margin alpha over the box (NaN when not computed).
    disk_worst_values : dict of str to float
        The parameter values of the worst case (empty when not computed).
    omega, mu_upper : tuple of float
        The mixed-mu upper bound over frequency behind ``lower`` (``lower = 1 / max mu_upper``).
    ray : (tuple of float, tuple of float)
        The exact closed loop along the line from the nominal to ``destabilizing``: scales ``s``
        (normalized units, ``s = upper`` at the destabilizing point) and the distance from the
        stability boundary at each (as ``exact_boundary``); empty without a destabilizing point.
    """

    key: str
    name: str
    verified: bool
    destabilizing: Mapping[str, float]
    lower: float
    upper: float
    critical_frequency: float
    exact_boundary: float
    disk_nominal: float
    disk_worst: tuple[float, float]
    disk_worst_values: Mapping[str, float]
    omega: tuple[float, ...] = ()
    mu_upper: tuple[float, ...] = ()
    ray: tuple[tuple[float, ...], tuple[float, ...]] = ((), ())

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly form. The curves are figure data, rounded to :data:`CURVE_DIGITS`
        significant digits, and ``exact_boundary`` to 3 (a distance from the boundary below
        :data:`BOUNDARY_ZERO`, there and on the ray, is round-off, written as 0): the record is the
        same on every BLAS kernel."""
        eb = self.exact_boundary
        return {"key": self.key, "name": self.name, "margin": {"lower": self.lower, "upper": self.upper},
                "critical_frequency": self.critical_frequency, "destabilizing": dict(self.destabilizing),
                "verified": self.verified, "exact_boundary": 0.0 if abs(eb) < BOUNDARY_ZERO else _sig(eb, 3),
                "disk_margin": {"nominal": self.disk_nominal, "worst_lower": self.disk_worst[0],
                                "worst_upper": self.disk_worst[1], "worst_values": dict(self.disk_worst_values)},
                "mu": {"omega": _sigs(self.omega), "upper": _sigs(self.mu_upper)},
                "ray": {"scale": _sigs(self.ray[0]),
                        "boundary": [0.0 if abs(x) < BOUNDARY_ZERO else x for x in _sigs(self.ray[1])]}}


@dataclass(frozen=True)
class PlantRobustness:
    """Robustness of one plant's designs over its box (see the module docstring)."""

    plant: str
    side: str
    box: tuple[Any, ...]  # lqgltr.uncertainty_spec.UncertainParameter
    loops: tuple[LoopRobustness, ...]
    discretization: str | None = None
    repetitions: Mapping[str, int] = field(default_factory=dict)

    def loop(self, key: str) -> LoopRobustness:
        """The loop ``target``, ``lqg`` or ``ltr``."""
        for lp in self.loops:
            if lp.key == key:
                return lp
        raise InputError("key", f"no loop {key!r} (have {', '.join(lp.key for lp in self.loops)})")

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly form (the ``robustness`` entries of design.json / results.json)."""
        return {"plant": self.plant, "side": self.side, "box": [u.to_dict() for u in self.box],
                "discretization": self.discretization, "repetitions": dict(self.repetitions),
                "loops": [lp.to_dict() for lp in self.loops]}


def _design_plant(pd: PlantDesign) -> Any:
    P = uncertain_plant(pd.data)
    return P if pd.dt is None else uncertain_zoh(P, pd.dt)


def closed_loops(pd: PlantDesign, P: Any | None = None,
                 keys: Sequence[str] = LOOP_KEYS) -> dict[str, tuple[Any, Any, Any]]:
    """The loops of a design over the box: key -> (closed loop, open-loop plant, compensator).

    ``target``: the target loop (input side: state feedback ``u = -F x`` on ``(A, B, I)``; output
    side: the Kalman-filter loop ``C (sI - A)^{-1} L`` closed by ``I``); ``lqg`` and ``ltr``: the
    plant under ``u = -K y`` with the plain LQG and the chosen LQG/LTR compensators (as
    :class:`lqgltr.lti.SystemData`, the matrices of the design's ``control.StateSpace``). The
    compensators are the designed, certain ones; only the plant is uncertain. ``keys``: the loops
    to build (default all three).
    """
    P = _design_plant(pd) if P is None else P
    n = P.nstates
    loops: dict[str, tuple[Any, Any, Any]] = {}
    if pd.data.side == "input":
        Pt = uss(P.A, P.B, np.eye(n), np.zeros((n, P.ninputs)), dt=P.dt)
        Kt = np.asarray(pd.target.K, dtype=float)
    else:
        L = np.asarray(pd.target.L, dtype=float)
        Pt = uss(P.A, L, P.C, np.zeros((P.noutputs, L.shape[1])), dt=P.dt)
        Kt = np.eye(P.noutputs)
    if "target" in keys:
        loops["target"] = (feedback(Pt, Kt), Pt, Kt)
    for key, res, i in (("lqg", pd.lqg, 0), ("ltr", pd.ltr, pd.choice.index)):
        if key in keys:
            # the compensator's arrays, as its control.StateSpace holds them (none is built)
            K = SystemData(*res.controller_matrices(i), pd.dt)
            loops[key] = (feedback(P, K), P, K)
    return loops


def _boundaries(pd: PlantDesign, points: Sequence[Mapping[str, float]], key: str) -> np.ndarray:
    """Distance of the exact closed loop from the stability boundary (0 = on it) at each of
    ``points`` (parameter values): the float plant (:func:`plant_at`), its exact ZOH equivalent
    for a sampled design (``expm`` of ``[[A, B], [0, 0]] T``, batched over the points), and the
    loop's certain compensator."""
    plants = [_plant_matrices(pd.data, v) for v in points]
    A = np.stack([np.asarray(P[0], dtype=float) for P in plants])
    B = np.stack([np.asarray(P[1], dtype=float) for P in plants])
    C = np.asarray(plants[0][2], dtype=float)
    D = np.asarray(plants[0][3], dtype=float)
    n, m = B.shape[1], B.shape[2]
    if pd.dt is not None:
        X = np.zeros((len(plants), n + m, n + m))
        X[:, :n, :n], X[:, :n, n:] = A, B
        E = scipy.linalg.expm(X * float(pd.dt))
        A, B = E[:, :n, :n], E[:, :n, n:]
    if key == "target":
        Acl = A - B @ np.asarray(pd.target.K, dtype=float) if pd.data.side == "input" else \
            A - np.asarray(pd.target.L, dtype=float)[None] @ C[None]
    else:
        res, i = (pd.lqg, 0) if key == "lqg" else (pd.ltr, pd.choice.index)
        Ak, Bk, Ck, Dk = (np.asarray(M, dtype=float) for M in res.controller_matrices(i))
        # u = -K y, y = C x + D u: u = -E (Dk C x + Ck xk), E = (I + Dk D)^-1
        Ek = np.linalg.inv(np.eye(m) + Dk @ D)
        top = np.concatenate([A - B @ (Ek @ Dk @ C), -B @ (Ek @ Ck)], axis=2)
        Cy = C - D @ Ek @ Dk @ C
        bot = np.concatenate([np.broadcast_to(Bk @ Cy, (len(plants), *(Bk @ Cy).shape)),
                              np.broadcast_to(Ak - Bk @ D @ Ek @ Ck, (len(plants), *Ak.shape))], axis=2)
        Acl = np.concatenate([top, bot], axis=1)
    ev = np.linalg.eigvals(Acl)
    return np.max(np.abs(ev), axis=1) - 1.0 if pd.dt is not None else np.max(ev.real, axis=1)


def _boundary(pd: PlantDesign, values: Mapping[str, float], key: str) -> float:
    """:func:`_boundaries` at one point."""
    return float(_boundaries(pd, [values], key)[0])


def _nominal_alpha(P: Any, K: Any, side: str) -> float:
    """Multiloop disk margin (skew 0) of the nominal loop ``K P`` (input) or ``P K`` (output)."""
    if isinstance(K, SystemData):
        Ks = control.ss(K.A, K.B, K.C, K.D, P.dt)
    else:
        Ks = K if isinstance(K, control.StateSpace) else control.ss([], [], [], np.asarray(K, dtype=float), P.dt)
    L = Ks * P if side == "input" else P * Ks
    return float(disk_margins(L).multiloop.alpha)


#: Points of the ray from the nominal to (1.25 times) the destabilizing point.
RAY_POINTS = 41


def _ray(pd: PlantDesign, dest: Mapping[str, float], key: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The exact closed loop along the straight line (in normalized units) from the nominal to
    1.25 times the destabilizing point: ``(scales, boundary distances)``."""
    elems = _elements(pd.data.uncertainty)
    dn = {k: elems[k].normalize(v) for k, v in dest.items()}
    size = max(abs(x) for x in dn.values())
    if not np.isfinite(size) or size == 0.0:
        return (), ()
    scales = np.linspace(0.0, 1.25 * size, RAY_POINTS)
    dist = _boundaries(pd, [{k: elems[k].value(float(s * x / size)) for k, x in dn.items()} for s in scales], key)
    return tuple(float(s) for s in scales), tuple(float(x) for x in dist)


def plant_robustness(pd: PlantDesign, *, loops: Sequence[str] = LOOP_KEYS, disk: bool = True) -> PlantRobustness:
    """Robust stability and worst-case disk margins of the loops of ``pd`` over its box.

    Parameters
    ----------
    pd : PlantDesign
        A design whose plant has an ``uncertainty:`` box.
    loops : sequence of {"target", "lqg", "ltr"}
        The loops to analyse (default all three; ``lqgltr design`` prints the LQG/LTR loop's).
    disk : bool
        Also compute the worst-case disk margins (default True).
    """
    if not isinstance(pd, PlantDesign):
        raise InputError("pd", f"expected a PlantDesign, got {type(pd).__name__}")
    bad = [k for k in loops if k not in LOOP_KEYS]
    if bad or not loops:
        raise InputError("loops", f"expected a non-empty subset of {', '.join(LOOP_KEYS)}, got {list(loops)!r}")
    P = _design_plant(pd)
    side = pd.data.side
    names = {"target": TARGET_LOOP if side == "input" else "Kalman-filter target", "lqg": LQG_LOOP,
             "ltr": ltr_loop_name(pd.choice.rho)}
    out = []
    nan = float("nan")
    for key, (cl, Pl, K) in closed_loops(pd, P, keys=tuple(loops)).items():
        rs = robstab(cl)
        dest = {k: float(v) for k, v in sorted(rs.destabilizing.items())}
        dn, dw, dv = nan, (nan, nan), {}
        if disk:
            # the multiloop margin only (the one the record keeps), reusing the loop's robstab
            part = getattr(wcdiskmargin(Pl, K, side=side, loop_at_a_time=False, stability=rs), side).multiloop
            dn, dw = _nominal_alpha(Pl.nominal, K, side), (float(part.lower), float(part.upper))
            dv = {k: float(v) for k, v in sorted(part.worst.items())}
        out.append(LoopRobustness(
            key=key, name=names[key], lower=float(rs.lower), upper=float(rs.upper),
            critical_frequency=float(rs.critical_frequency), destabilizing=dest, verified=bool(rs.verified),
            exact_boundary=_boundary(pd, dest, key) if dest else nan,
            disk_nominal=dn, disk_worst=dw, disk_worst_values=dv,
            omega=tuple(float(x) for x in rs.omega), mu_upper=tuple(float(x) for x in rs.mu_upper),
            ray=_ray(pd, dest, key) if dest else ((), ())))
    disc = None if pd.dt is None else (f"zero-order hold at {1.0 / pd.dt:g} Hz: Padé [{PADE_ORDER}/{PADE_ORDER}] "
                                       "of the uncertain ZOH map, exact at the nominal")
    reps = {name: int(r) for name, r in P.lft_matrices[-1]}
    return PlantRobustness(plant=pd.name, side=side, box=tuple(pd.data.uncertainty), loops=tuple(out),
                           discretization=disc, repetitions=reps)


#: What a forked worker of :func:`study_robustness` analyses: (plants, loops, disk).
_WORK: tuple[tuple[PlantDesign, ...], tuple[str, ...], bool] | None = None


def _plant_job(i: int) -> PlantRobustness:
    """:func:`plant_robustness` of plant ``i`` of :data:`_WORK` (in a forked worker)."""
    assert _WORK is not None
    plants, loops, disk = _WORK
    return plant_robustness(plants[i], loops=loops, disk=disk)


def study_robustness(design: StudyDesign, *, loops: Sequence[str] = LOOP_KEYS,
                     disk: bool = True, workers: int = 1) -> tuple[PlantRobustness, ...]:
    """:func:`plant_robustness` of every plant of ``design`` that has an ``uncertainty:`` box.

    Parameters
    ----------
    design : StudyDesign
    loops, disk
        As :func:`plant_robustness`.
    workers : int
        Processes for the plants (default 1: in this process). With more, the plants are
        analysed in forked workers, at most one per plant; each runs the same computation, so the
        results are the same (with BLAS pinned to one thread, as the benchmarks and the CLI run).
        Where ``fork`` is not available the plants run in this process.
    """
    global _WORK
    if not isinstance(design, StudyDesign):
        raise InputError("design", f"expected a StudyDesign, got {type(design).__name__}")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InputError("workers", f"must be a positive integer, got {workers!r}")
    plants = tuple(pd for pd in design.plants if pd.data.uncertainty)
    n = min(workers, len(plants))
    if n <= 1 or "fork" not in multiprocessing.get_all_start_methods():
        return tuple(plant_robustness(pd, loops=loops, disk=disk) for pd in plants)
    _WORK = (plants, tuple(loops), bool(disk))
    try:
        ctx = multiprocessing.get_context("fork")
        with concurrent.futures.ProcessPoolExecutor(max_workers=n, mp_context=ctx) as pool:
            return tuple(pool.map(_plant_job, range(len(plants))))
    finally:
        _WORK = None
