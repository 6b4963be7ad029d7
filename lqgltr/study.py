"""Run the design layer for every plant of a study: :func:`design_study`.

For each plant of a :class:`~lqgltr.config.StudyConfig` this computes, without touching files,

1. the target loop: the LQR gain ``F`` (``side="input"``, Doyle & Stein 1981, sec. V) or the
   Kalman gain (``side="output"``, the dual) from the configured weights;
2. loop transfer recovery over the ρ sweep (:func:`lqgltr.ltr`; Doyle & Stein 1979, eq. (6):
   ``W = W0 + ρ B̄ B̄ᵀ``, with the squared-up ``B̄`` when the plant has more outputs than inputs,
   as in Okamoto et al. 2004, sec. III);
3. the smallest ρ meeting the recovery tolerance over the band (:func:`lqgltr.choose_rho`);
4. the transmission zeros of the squared-up plant (LTR needs them in the open left half plane);
5. the closed-loop poles of plant + compensator at the chosen ρ;
6. the margins table of the target loop, plain LQG (ρ = 0) and LQG/LTR at the chosen ρ, and the
   check of the LQR loop against its guaranteed margins (Safonov & Athans 1977: gain margin
   ⊇ [1/2, ∞), phase margin ≥ 60° per channel with diagonal R). A violation is a bug in the
   design layer and raises :class:`RuntimeError`.

Refusals of the design layer (e.g. an unstabilizable plant, a non-minimum-phase squared-up
plant) are :class:`~lqgltr.errors.InputError` naming the *argument* at fault; they are re-raised as
:class:`~lqgltr.errors.ConfigError` naming the config field that was passed as that argument
(on the output side ``ltr``'s ``W0``/``V``/``F`` are the plant's ``Q``/``R``/``W0``). Messages are
never parsed.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np

from lqgltr import __version__
from lqgltr.analysis import check_lqr_guarantees, margins_table
from lqgltr.analysis.diskmargin import reuse_mu_searches
from lqgltr.analysis.rho_margin import multiloop_alpha
from lqgltr.analysis.table import state_feedback_data
from lqgltr.config import ConfigError, PlantSpec, ResolvedPlant, StudyConfig
from lqgltr.design._common import band_errors
from lqgltr.design.discrete import discretize_data
from lqgltr.design.ltr import choose_rho, ltr, ltr_with_lqg
from lqgltr.design.recovery import RhoChoice, choose_rho_margin
from lqgltr.design.riccati import kalman, lqr
from lqgltr.design.squareup import square_up
from lqgltr.errors import InputError
from lqgltr.lti import SystemData
from lqgltr.record import RECORD_VERSION, design_record
from lqgltr.study_checks import check_design_rate
from lqgltr.study_fields import EXPLICIT_PLANT_ARGS as _EXPLICIT_PLANT_ARGS
from lqgltr.study_fields import as_config_error as _as_config_error  # noqa: F401 (re-exported for the tests)
from lqgltr.study_fields import config_fields as _fields
from lqgltr.study_fields import plant_arguments as _plant_arguments
from lqgltr.study_types import LQRGuarantees, PlantDesigns, closed_loop_poles

if TYPE_CHECKING:  # annotations only: a design builds python-control systems when they are read
    import control

__all__ = [
    "LQG_LOOP",
    "TARGET_LOOP",
    "LQRGuarantees",
    "PlantDesign",
    "PlantDesigns",
    "StudyDesign",
    "closed_loop_poles",
    "design_plant",
    "design_study",
    "ltr_loop_name",
    "plant_system",
    "redesign_at_rate",
    "redesign_ltr",
    "riccati_weights",
]


#: Loop names of the margins table.
TARGET_LOOP = "LQR target"
LQG_LOOP = "LQG (ρ = 0)"


def ltr_loop_name(rho: float) -> str:
    """Margins-table name of the LQG/LTR loop at ``rho``."""
    return f"LQG/LTR (ρ = {rho:.3g})"


@dataclass(frozen=True, eq=False)
class PlantDesign:
    """The LQG/LTR design of one plant.

    Attributes
    ----------
    name : str
        Plant name from the config.
    data : ResolvedPlant
        The plant and weights as matrices.
    system : lqgltr.lti.SystemData
        The design plant (control inputs only) as matrices with its sample time and signal
        names: what the design was computed on (:attr:`plant` is it as a python-control system).
    target : LQRResult or KalmanResult
        The target-loop design (LQR for ``side="input"``, Kalman filter for ``"output"``).
    ltr : LTRResult
        Loop transfer recovery over the ρ sweep.
    lqg : LTRResult
        The same design at ρ = 0 (plain LQG, no recovery).
    choice : RhoChoice
        The chosen ρ, its index in the sweep and its recovery error.
    zeros : ZerosResult
        Transmission zeros of the squared-up plant.
    closed_loop_poles : ndarray
        Poles of plant + :attr:`controller`.
    margins : object
        Margins table (target / LQG / LQG-LTR), from :func:`lqgltr.analysis.margins_table`.
    guarantees : object
        Result of the LQR guaranteed-margin check (None for ``side="output"``).
    band_errors : ndarray
        Recovery error per rho over the configured band (the quantity ``choice`` uses).
    warnings : tuple of str
        Warnings raised while designing (e.g. non-minimum-phase zeros limit the recovery).
    margin_choice : RhoMarginChoice or None
        With ``recovery.criterion: disk_margin``: the disk margins behind the choice of rho.
    dt : float or None
        Sample time of a discrete design (``design_rate``): ``plant``, the loops and
        ``controller`` are then discrete (``controller.dt == dt``), the compensator to run as
        is at that rate. None for a continuous design.
    ltr_inputs : tuple of ndarray or None
        ``(F, W0, V)`` exactly as passed to :func:`lqgltr.ltr` (a discrete design's noise
        intensities are the sampled covariances ``W0 T`` and ``V / T``): a redesign at another
        ρ with the same target and noises reuses them.
    weights_used : mapping of str to ndarray or None
        ``Q``, ``R``, ``N``, ``W0``, ``V``, ``G`` as they entered the Riccati equations
        (:func:`riccati_weights`): as given for a continuous design, ``W0 T`` and ``V / T`` for
        a discrete one.
    """

    name: str
    data: ResolvedPlant
    system: SystemData
    target: Any
    ltr: Any
    lqg: Any
    choice: Any
    zeros: Any
    closed_loop_poles: np.ndarray
    margins: Any
    guarantees: Any
    band_errors: np.ndarray
    warnings: tuple[str, ...] = ()
    margin_choice: Any = None
    dt: float | None = None
    ltr_inputs: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
    weights_used: Mapping[str, np.ndarray | None] | None = None

    @cached_property
    def plant(self) -> control.StateSpace:
        """The design plant (:attr:`system`) as a :class:`control.StateSpace`, built when first
        read: named after the plant when continuous (``data.sys``), the ZOH plant of a discrete
        design with ``dt`` set."""
        return self.data.sys if self.dt is None else self.system.ss()

    @property
    def controller(self) -> control.StateSpace:
        """Compensator at the chosen ρ, ``u = -K(s) y`` (``ltr.controllers[choice.index]``, built
        when first read; :attr:`controller_system` gives its matrices)."""
        return self.ltr.controllers[self.choice.index]

    @cached_property
    def controller_system(self) -> SystemData:
        """:attr:`controller` as a :class:`lqgltr.lti.SystemData` (its matrices, sample time and
        signal names) without building the python-control system: what the mission runs."""
        return self.ltr.controller_system(self.choice.index)

    @property
    def recovered_poles(self) -> np.ndarray:
        """Poles of the recovered half at the chosen rho: the Kalman filter ``eig(A - L C)``
        (input side) or the regulator ``eig(A - B K)`` (output side)."""
        d, i = self.data, self.choice.index
        A, B, C = (np.asarray(X, dtype=float) for X in (self.system.A, self.system.B, self.system.C))
        if d.side == "input":
            M = A - self.ltr.filter_gains[i] @ C
        else:
            M = A - B @ self.ltr.state_gains[i]
        ev = np.linalg.eigvals(M)
        return ev[np.lexsort((ev.imag, ev.real))]

    @property
    def margin_loops(self) -> dict[str, str]:
        """The loops of the margins table by kind: ``"target"`` (input side only: the LQR loop),
        ``"lqg"`` (plain LQG, ρ = 0) and ``"ltr"`` (the chosen ρ) -> their row label. Views look
        loops up by kind, never by a formatted label."""
        out = {"target": TARGET_LOOP} if self.data.side == "input" else {}
        return {**out, "lqg": LQG_LOOP, "ltr": ltr_loop_name(self.choice.rho)}

    def multiloop_alpha(self, kind: str, side: str) -> tuple[float, bool] | None:
        """Multiloop disk margin α and nominal stability of loop ``kind`` broken at ``side``
        (``"input"``/``"output"``), from the margins table; None when it does not hold it."""
        if self.margins is None or kind not in self.margin_loops:
            return None
        rows = self.margins.select(loop=self.margin_loops[kind], side=side, channel="all")
        return (float(rows[0].disk_alpha), bool(rows[0].stable)) if rows else None

    def to_json_dict(self) -> dict[str, Any]:
        """The design record of this plant (:func:`lqgltr.record.design_record`)."""
        return design_record(self)


@dataclass(frozen=True, eq=False)
class StudyDesign:
    """Designs of every plant of a study: ``plants`` in config order, also indexable by name."""

    name: str
    seed: int
    plants: PlantDesigns

    def __post_init__(self) -> None:
        object.__setattr__(self, "plants", PlantDesigns(self.plants))

    def plant(self, name: str) -> PlantDesign:
        """The design of the plant called ``name``."""
        if name not in self.plants:
            raise InputError("plant", f"no plant named {name!r} (have {', '.join(self.plants.names())})")
        return self.plants[name]

    @property
    def operating_point(self) -> Any:
        """Operating point shared by the plants that have one (REMUS: 1.5 m/s, 8.718 N), or None."""
        for p in self.plants:
            if p.data.operating_point is not None:
                return p.data.operating_point
        return None

    def to_json_dict(self) -> dict[str, Any]:
        """Plain-data content of ``design.json`` (keys in ``docs/record.md``, schema
        ``docs/schema/design.schema.json``)."""
        return {
            "study": self.name,
            "seed": self.seed,
            "lqgltr_version": __version__,
            "record_version": RECORD_VERSION,
            "plants": [design_record(p) for p in self.plants],
        }


def design_plant(spec: PlantSpec, index: int = 0, *, margins: bool = True) -> PlantDesign:
    """Design one plant (see the module docstring); refusals become :class:`ConfigError`.

    Warnings of the design layer (e.g. a non-minimum-phase plant that LTR cannot fully
    recover) are not printed; they are kept, de-duplicated, in ``PlantDesign.warnings``.
    """
    with warnings.catch_warnings(record=True) as caught, reuse_mu_searches():
        # reuse_mu_searches: the rho choice and the margins table evaluate the target and the
        # chosen loop both; their mu searches are done once (analysis/diskmargin.py)
        warnings.simplefilter("always")
        pd = _design(spec.resolve(), f"plants[{index}]", _plant_arguments(spec), margins=margins)
    msgs = tuple(dict.fromkeys(" ".join(str(w.message).split()) for w in caught))
    return dataclasses.replace(pd, warnings=msgs)


def _band_errors(res: Any, band: tuple[float, float] | None) -> np.ndarray:
    """Recovery error per rho restricted to ``band`` (the whole grid when None)."""
    return band_errors(res.error_curves, res.omega, band, grid="the design grid")


def riccati_weights(d: Any, dt: float | None) -> dict[str, np.ndarray | None]:
    """The weights of a plant as they enter the Riccati equations of its design.

    The quadratic weights ``Q``, ``R``, ``N`` are used as given (the sampled cost
    ``sum_k x'Qx + u'Ru`` approximates ``(1/T) int x'Qx + u'Ru``); for a discrete design
    (``dt = T``) the noise intensities become the covariances of the sampled noises, ``W0 T`` and
    ``V / T`` (Franklin, Powell & Workman 1998, sec. 9.4.4). ``G`` is unchanged.

    Parameters
    ----------
    d : ResolvedPlant or PlantSpec-like
        Has ``Q``, ``R``, ``N``, ``W0``, ``V``, ``G`` (matrices; ``N``, ``G`` may be None).
    dt : float or None
        Sample period of the design [s]; None for a continuous design.
    """
    if dt is not None and not (np.isfinite(dt) and dt > 0):
        raise InputError("dt", f"must be a positive finite sample period or None, got {dt!r}")
    W0, V = np.asarray(d.W0, dtype=float), np.asarray(d.V, dtype=float)
    if dt is not None:
        W0, V = W0 * dt, V / dt
    return {"Q": np.asarray(d.Q, dtype=float), "R": np.asarray(d.R, dtype=float), "N": d.N, "W0": W0, "V": V,
            "G": d.G}


def redesign_ltr(pd: PlantDesign, *, Q: Any = None, R: Any = None, W0: Any = None, V: Any = None,
                 rho: Any = None) -> Any:
    """The LTR design of an input-side plant design with some weights replaced, at its ρ.

    The same route as the study's design (:func:`design_study`): the LQR target from ``Q``, ``R``
    on the design plant (the ZOH plant for a discrete design), then :func:`lqgltr.ltr` with the
    noise intensities as they enter the Riccati equation (:func:`riccati_weights`) and the
    design's squaring-up. Used by the fidelity study's weight overrides.

    Parameters
    ----------
    pd : PlantDesign
        An input-side design.
    Q, R, W0, V : array_like, optional
        Replacements of the configured weights (as given in the study file; None: the plant's).
    rho : float or sequence of float, optional
        The ρ values (default: the design's chosen ρ).

    Returns
    -------
    LTRResult
        ``controllers[k]`` is the compensator at ``rho[k]``.

    Raises
    ------
    InputError
        ``pd`` not an input-side :class:`PlantDesign`, or bad weights (named as :func:`lqgltr.ltr`
        and :func:`lqgltr.lqr` name them).
    """
    if not isinstance(pd, PlantDesign):
        raise InputError("pd", f"expected a PlantDesign, got {type(pd).__name__}")
    d = pd.data
    if d.side != "input":
        raise InputError("pd", f"weight redesign needs an input-side plant, got side={d.side!r}")
    given = dataclasses.replace(d, **{k: np.asarray(v, dtype=float) for k, v in
                                      (("Q", Q), ("R", R), ("W0", W0), ("V", V)) if v is not None})
    w = riccati_weights(given, pd.dt)
    F = lqr(pd.system, w["Q"], w["R"], w["N"]).K
    rhos = [pd.choice.rho] if rho is None else np.atleast_1d(np.asarray(rho, dtype=float)).tolist()
    return ltr(pd.system, F, w["W0"], w["V"], rhos, side="input", G=w["G"], square_up=pd.ltr.dummy_columns)


def plant_system(d: ResolvedPlant) -> SystemData:
    """The design plant of a resolved plant as a :class:`lqgltr.lti.SystemData`: continuous, with
    the signal names of :attr:`ResolvedPlant.sys <lqgltr.config.ResolvedPlant.sys>` (the same
    plant, without python-control)."""
    states, inputs, outputs = d.labels if d.labels is not None else (None, None, None)
    return SystemData(d.A, d.B, d.C, d.D, None, None if inputs is None else tuple(inputs),
                      None if outputs is None else tuple(outputs), None if states is None else tuple(states))


def _design(d: ResolvedPlant, prefix: str = "plant", plant_fields: Mapping[str, str] | None = None,
            margins: bool = True) -> PlantDesign:
    """The design of one resolved plant; ``prefix`` and ``plant_fields`` say which config field
    supplied each argument of the design calls (see :func:`_as_config_error`). ``margins=False``
    skips the margins tables; ``d.design_rate`` selects the discrete route (docs/discrete.md)."""
    pf = dict(plant_fields if plant_fields is not None else _EXPLICIT_PLANT_ARGS)
    sq_fields = {"square_up": "square_up", "zeros": "square_up.zeros", "candidates": "square_up",
                 "seed": "square_up", "radius": "square_up"}
    plant = plant_system(d)  # matrices: python-control is not needed to design (docs/performance.md)
    dt = None if d.design_rate is None else 1.0 / d.design_rate
    if dt is not None:
        check_design_rate(d.A, d.design_rate, f"{prefix}.design_rate")  # a representable ZOH plant (study_checks)
        # discrete route: the ZOH plant at the implementation rate (weights: riccati_weights)
        with _fields(prefix, {"dt": "design_rate", "K": "design_rate"}):  # e^(A dt) overflowing: the rate
            plant = discretize_data(plant, dt)
    used = riccati_weights(d, dt)
    W0s, Vs = used["W0"], used["V"]
    if d.side == "input":
        with _fields(prefix, {**pf, "Q": "Q", "R": "R", "N": "N", "F": "Q"}):
            target = lqr(plant, d.Q, d.R, d.N)
        F, W0, V = target.K, W0s, Vs
        # ltr's arguments: F from Q (the target loop), W0 and V as given, the filter ARE's W
        ltr_fields = {**pf, **sq_fields, "F": "Q", "W0": "W0", "W": "W0", "V": "V", "G": "G", "rho": "rho"}
    else:
        with _fields(prefix, {**pf, "W0": "W0", "W": "W0", "V": "V", "G": "G"}):
            target = kalman(plant, W0s, Vs, np.eye(d.A.shape[0]) if d.G is None else d.G)
        F, W0, V = target.L, d.Q, d.R
        # the dual: ltr's W0 is the plant's Q0, its V the control weight R, F the filter gain
        ltr_fields = {**pf, **sq_fields, "F": "W0", "W0": "Q", "W": "Q", "V": "R", "Q": "Q", "R": "R",
                      "rho": "rho"}
    sq = d.square_up
    with _fields(prefix, ltr_fields):
        if isinstance(sq, np.ndarray) and np.iscomplexobj(sq):  # square_up: {zeros: [...]}
            sq = square_up(np.asarray(plant.A), np.asarray(plant.B), np.asarray(plant.C), zeros=sq,
                           side=d.side, dt=dt)
        # the sweep and the plain-LQG design (rho = 0) from one validation and one batched sweep
        res, lqg = ltr_with_lqg(plant, F, W0, V, d.rho, side=d.side, G=d.G if d.side == "input" else None,
                                square_up=sq)
    margin_choice = None
    with _fields(prefix, {"tol": "recovery.tol", "band": "recovery.band", "fraction": "recovery.fraction",
                          "dt": "recovery.rate"}):
        band_errors = _band_errors(res, d.band)
        if d.criterion == "disk_margin":
            rate = d.recovery.rate if d.recovery.rate is not None else d.design_rate
            margin_choice = choose_rho_margin(
                res, d.fraction, multiloop_alpha,  # disk_margins(L).multiloop.alpha, without the loop-at-a-time peaks
                dt=None if rate is None else 1.0 / rate, sides=(d.side,), as_data=True)
            i = margin_choice.index
            choice = RhoChoice(rho=margin_choice.rho, index=i, error=float(band_errors[i]))
        else:
            choice = choose_rho(res, d.tol, d.band)
    zeros = res.zeros  # of the squared plant (the plant when unsquared), computed by the sweep
    controller = res.controller_system(choice.index)
    Pm = tuple(np.asarray(X, dtype=float) for X in (plant.A, plant.B, plant.C, plant.D))
    cl = closed_loop_poles(*Pm, controller)
    unstable = np.abs(cl) >= 1 if dt is not None else cl.real >= 0
    if np.any(unstable):
        worst = cl[np.argmax(np.abs(cl) if dt is not None else cl.real)]
        raise ConfigError(f"{prefix}.rho",
                          f"the compensator at rho={choice.rho:.4g} does not stabilize the plant (pole {worst:.4g})")
    loops: dict[str, Any] = {}
    if d.side == "input":
        loops[TARGET_LOOP] = None  # the state-feedback target F (sI - A)^{-1} B, or F (zI - A)^{-1} B
    loops[LQG_LOOP] = lqg.controller_system(0)
    loops[ltr_loop_name(choice.rho)] = controller
    table = margins_table(plant, loops, F=F if d.side == "input" else None) if margins else None
    guarantees = None
    if margins and d.side == "input" and d.N is None and dt is None:  # with the margins tables
        violations = check_lqr_guarantees(state_feedback_data(plant, F), d.R)
        if violations:
            raise RuntimeError(
                f"{d.name}: the LQR target loop violates its guaranteed margins ({'; '.join(violations)}); "
                "this is a bug in the design layer"
            )
        guarantees = LQRGuarantees(ok=True, violations=(), diagonal_R=bool(np.allclose(d.R, np.diag(np.diag(d.R)))))
    return PlantDesign(
        name=d.name, data=d, system=plant, target=target, ltr=res, lqg=lqg, choice=choice,
        zeros=zeros, closed_loop_poles=cl, margins=table,
        guarantees=guarantees, band_errors=band_errors, margin_choice=margin_choice, dt=dt,
        ltr_inputs=(np.asarray(F, dtype=float), np.asarray(W0, dtype=float), np.asarray(V, dtype=float)),
        weights_used=used,
    )


def design_study(cfg: StudyConfig, *, margins: bool = True) -> StudyDesign:
    """Design every plant of ``cfg`` (pure: no files, no printing).

    Parameters
    ----------
    cfg : StudyConfig
        A validated study (see :func:`lqgltr.config.load_study`).
    margins : bool
        Compute the margins tables (default). ``False`` skips them (``PlantDesign.margins`` is
        None): ``lqgltr simulate`` needs only the compensators.

    Returns
    -------
    StudyDesign
        ``plants`` holds one :class:`PlantDesign` per plant, in config order (also indexable by
        plant name).

    Raises
    ------
    ConfigError
        When the design layer refuses a plant; the message names ``plants[i].<field>``.
    """
    if not isinstance(cfg, StudyConfig):
        raise TypeError(f"cfg: expected a StudyConfig, got {type(cfg).__name__}")
    designs = PlantDesigns(design_plant(p, i, margins=margins) for i, p in enumerate(cfg.plants))
    return StudyDesign(name=cfg.name, seed=cfg.seed, plants=designs)


def redesign_at_rate(cfg: StudyConfig, design: StudyDesign, rate: float, *, margins: bool = False) -> StudyDesign:
    """The study's design with every discrete plant redesigned at ``rate`` Hz.

    A plant designed in discrete time (``design_rate``) is designed *at the rate it runs*
    (docs/discrete.md), so running it at another rate means designing it again at that rate:
    the plant's config with ``design_rate: rate``, through :func:`design_plant` (the same
    weights, sweep and criterion of ρ, evaluated on the ZOH plant at ``rate``). Resampling the
    compensator designed at another rate is not done. Continuous plants are kept as designed (the
    mission samples them with a zero-order hold at its controller rate). Used by the fidelity
    study's controller-rate overrides and the campaign's ``robustness.controller_rate`` sweep.

    Parameters
    ----------
    cfg : StudyConfig
        The study ``design`` was made from.
    design : StudyDesign
        ``design_study(cfg)``.
    rate : float
        Hz, > 0.
    margins : bool
        Compute the margins tables of the redesigned plants (default False).

    Returns
    -------
    StudyDesign
        ``design`` itself when no plant needs a redesign (no discrete plant, or every discrete
        plant is already designed at ``rate``).

    Raises
    ------
    InputError
        ``rate`` not a positive finite number.
    ConfigError
        The design at ``rate`` is refused (e.g. no ρ meets ``recovery.fraction`` at that rate),
        naming ``plants[i].<field>``.
    """
    if not isinstance(cfg, StudyConfig):
        raise InputError("cfg", f"expected a StudyConfig, got {type(cfg).__name__}")
    if not isinstance(design, StudyDesign):
        raise InputError("design", f"expected a StudyDesign, got {type(design).__name__}")
    if isinstance(rate, bool) or not isinstance(rate, (int, float, np.floating)) or not (np.isfinite(rate) and rate > 0):
        raise InputError("rate", f"must be a positive finite number of Hz, got {rate!r}")
    out, changed = [], False
    for i, pd in enumerate(design.plants):
        if pd.dt is None or np.isclose(1.0 / pd.dt, float(rate), rtol=1e-12, atol=0.0):
            out.append(pd)
            continue
        data = cfg.plant(pd.name).model_dump()
        data["design_rate"] = float(rate)
        out.append(design_plant(PlantSpec.model_validate(data), i, margins=margins))
        changed = True
    if not changed:
        return design
    return StudyDesign(name=design.name, seed=design.seed, plants=PlantDesigns(out))
