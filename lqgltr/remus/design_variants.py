"""The paper-faithful continuous design beside the study's sampled one, and plain LQG under
physically derived noise: one computation, recorded, that the report's view only reads.

Okamoto et al. (2004) design in continuous time ("the measurements are continuous", sec. III);
the study designs every plant at its ``design_rate`` (10 Hz, docs/discrete.md). For each plant
designed at a rate, :func:`design_variants` computes

* the **continuous design**: the same plant section with ``design_rate`` (and ``recovery.rate``)
  unset — the same ``Q, R, W0, V``, dummy column, ρ sweep and ρ criterion, in the s-plane —
  through :func:`lqgltr.study.design_plant`; its chosen ρ, recovery error over the study's band,
  and the multiloop disk margins (Seiler, Packard & Gahinet 2020) at the plant input and output
  of its LQG/LTR loop, its plain LQG loop and its target, beside the same facts of the sampled
  design (read from that design's margins table);
* the singular values of Fig. 3 (target loop, LQG/LTR loop, plain LQG) of both designs, on
  their own grids (the sampled loop up to its Nyquist frequency ``pi / T``);
* **plain LQG with physically derived noise** (:func:`lqgltr.remus.noise_model.physical_noise`:
  ``W`` from the mission's random-walk current, ``V`` from the sensors), continuous and sampled
  as the study samples (``W T``, ``V / T``; :func:`lqgltr.study.redesign_ltr` at ρ = 0), with
  its disk margins and recovery error, beside the study's LQG/LTR and plain LQG with
  ``W0 = 1e-6 I``.

The loops are ``K P`` (broken at the plant input) and ``P K`` (at the output) with ``u = -K y``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from lqgltr.analysis.rho_margin import multiloop_alpha
from lqgltr.config import PlantSpec, StudyConfig
from lqgltr.design._common import band_errors
from lqgltr.errors import InputError
from lqgltr.remus.noise_model import PhysicalNoise, physical_noise
from lqgltr.study import PlantDesign, StudyDesign, design_plant, redesign_ltr

__all__ = ["DesignVariants", "DomainDesign", "NoiseRow", "RecoveryCurves", "continuous_spec", "design_variants"]

#: Loop kinds of the noise comparison, in table order.
NOISE_LOOPS = ("ltr", "lqg_w0", "lqg_physical")


@dataclass(frozen=True, eq=False)
class RecoveryCurves:
    """The loops of Fig. 3 on one grid: target loop, LQG/LTR loop, plain LQG
    (:class:`lqgltr.lti.SystemData`);
    :func:`lqgltr.analysis.plots.sigma_plot` draws their singular values."""

    omega: np.ndarray
    target: Any
    recovered: Any
    lqg: Any


@dataclass(frozen=True, eq=False)
class DomainDesign:
    """One plant's design in one domain (``continuous`` in s, or ``discrete`` at ``dt``)."""

    plant: str
    domain: str
    dt: float | None
    rho: float
    error: float
    band: tuple[float, float] | None
    alpha: dict[str, dict[str, float]]
    curves: RecoveryCurves

    def to_json_dict(self) -> dict[str, Any]:
        """Plain data (without the curves)."""
        return {"plant": self.plant, "domain": self.domain, "dt": self.dt, "rho": float(self.rho),
                "error_in_band": float(self.error), "band": None if self.band is None else list(self.band),
                "omega_max": float(self.curves.omega[-1]),
                "alpha": {k: {s: _num(v) for s, v in d.items()} for k, d in self.alpha.items()}}


@dataclass(frozen=True)
class NoiseRow:
    """One loop of the noise comparison: disk margins at the input and output, recovery error."""

    plant: str
    domain: str
    loop: str
    alpha_input: float
    alpha_output: float
    error: float

    def to_json_dict(self) -> dict[str, Any]:
        """Plain data."""
        return {"plant": self.plant, "domain": self.domain, "loop": self.loop, "alpha_input": _num(self.alpha_input),
                "alpha_output": _num(self.alpha_output), "error_in_band": _num(self.error)}


@dataclass(frozen=True, eq=False)
class DesignVariants:
    """:func:`design_variants` of a study: per plant its continuous and sampled designs, the
    physically derived noise and the noise comparison (rows per plant, domain and loop)."""

    continuous: tuple[DomainDesign, ...]
    discrete: tuple[DomainDesign, ...]
    noise: PhysicalNoise | None
    rows: tuple[NoiseRow, ...]

    def more_robust(self) -> list[dict[str, Any]]:
        """Per plant and domain, which loop has the larger multiloop disk margin at each side:
        LQG/LTR against plain LQG with ``W0`` and against plain LQG with the physical noise
        (``"ltr"``, ``"lqg"`` or ``"equal"`` within 1e-3)."""
        out = []
        for plant, domain in dict.fromkeys((r.plant, r.domain) for r in self.rows):
            by = {r.loop: r for r in self.rows if r.plant == plant and r.domain == domain}
            ltr = by["ltr"]
            entry: dict[str, Any] = {"plant": plant, "domain": domain}
            for key in ("lqg_w0", "lqg_physical"):
                other = by[key]
                entry[key] = {side: _winner(getattr(ltr, f"alpha_{side}"), getattr(other, f"alpha_{side}"))
                              for side in ("input", "output")}
            out.append(entry)
        return out

    def to_json_dict(self) -> dict[str, Any]:
        """The ``results.json`` record (docs/report.md, "Design variants")."""
        return {"continuous": [d.to_json_dict() for d in self.continuous],
                "discrete": [d.to_json_dict() for d in self.discrete],
                "physical_noise": None if self.noise is None else self.noise.to_json_dict(),
                "noise_comparison": [r.to_json_dict() for r in self.rows],
                "more_robust": self.more_robust()}


def _winner(ltr: float, lqg: float, tol: float = 1e-3) -> str:
    if not (math.isfinite(ltr) and math.isfinite(lqg)):
        return "undefined"
    if abs(ltr - lqg) <= tol:
        return "equal"
    return "ltr" if ltr > lqg else "lqg"


def _num(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def continuous_spec(spec: PlantSpec) -> PlantSpec:
    """The plant section with ``design_rate`` and ``recovery.rate`` unset: the same design in s."""
    if not isinstance(spec, PlantSpec):
        raise InputError("spec", f"expected a PlantSpec, got {type(spec).__name__}")
    data = spec.model_dump()
    data["design_rate"] = None
    if isinstance(data.get("recovery"), dict):
        data["recovery"]["rate"] = None
    return PlantSpec.model_validate(data)


def _alphas(plant: Any, K: Any) -> dict[str, float]:
    return {"input": multiloop_alpha(K * plant), "output": multiloop_alpha(plant * K)}


def _domain(pd: PlantDesign, *, from_table: bool) -> DomainDesign:
    """Facts and curves of one design; the disk margins from its margins table when it has one."""
    d, res, i = pd.data, pd.ltr, pd.choice.index
    mc = pd.margin_choice  # the disk-margin criterion already evaluated the chosen loop and the target
    alpha: dict[str, dict[str, float]] = {}
    for kind, K in (("ltr", pd.controller), ("lqg", pd.lqg.controllers[0])):
        got = {s: pd.multiloop_alpha(kind, s) for s in ("input", "output")} if from_table else {}
        if got and all(v is not None for v in got.values()):
            alpha[kind] = {s: v[0] for s, v in got.items()}  # type: ignore[index]
        elif kind == "ltr" and mc is not None and "input" in mc.alpha:
            alpha[kind] = {"input": float(mc.alpha["input"]), "output": multiloop_alpha(pd.plant * K)}
        else:
            alpha[kind] = _alphas(pd.plant, K)
    alpha["target"] = {"input": float(mc.target_alpha) if mc is not None else multiloop_alpha(res.target_loop)}
    omega = np.asarray(res.omega, dtype=float)
    # matrices (SystemData), not python-control systems: they pickle (the report computes this
    # in a forked process) and draw the same curves
    curves = RecoveryCurves(omega, res.target_system(), res.loop_system(i), pd.lqg.loop_system(0))
    return DomainDesign(plant=pd.name, domain="continuous" if pd.dt is None else "discrete", dt=pd.dt,
                        rho=float(pd.choice.rho), error=float(pd.choice.error), band=d.band, alpha=alpha, curves=curves)


def _noise_rows(pd: PlantDesign, dom: DomainDesign, noise: PhysicalNoise) -> list[NoiseRow]:
    band = pd.data.band
    lqg_err = float(band_errors(pd.lqg.error_curves, pd.lqg.omega, band)[0])
    phys = redesign_ltr(pd, W0=noise.W, V=noise.V, rho=[0.0])
    a = _alphas(pd.plant, phys.controllers[0])
    e = float(band_errors(phys.error_curves, phys.omega, band)[0])
    return [
        NoiseRow(pd.name, dom.domain, "ltr", dom.alpha["ltr"]["input"], dom.alpha["ltr"]["output"], dom.error),
        NoiseRow(pd.name, dom.domain, "lqg_w0", dom.alpha["lqg"]["input"], dom.alpha["lqg"]["output"], lqg_err),
        NoiseRow(pd.name, dom.domain, "lqg_physical", a["input"], a["output"], e),
    ]


def design_variants(cfg: StudyConfig, design: StudyDesign) -> DesignVariants:
    """The continuous design beside the sampled one, and plain LQG under physical noise (module
    docstring), for every input-side plant of ``cfg`` designed at a rate.

    Parameters
    ----------
    cfg : StudyConfig
        The study; its ``mission`` (when given) supplies the current of the physical noise.
    design : StudyDesign
        ``design_study(cfg)`` (with margins: the sampled designs' disk margins are read from it).

    Returns
    -------
    DesignVariants
        Empty tuples when no plant is designed at a rate; ``noise`` None without a mission or a
        current (then no noise rows).

    Raises
    ------
    InputError
        ``cfg`` / ``design`` of the wrong type, or a design that is not ``cfg``'s.
    """
    if not isinstance(cfg, StudyConfig):
        raise InputError("cfg", f"expected a StudyConfig, got {type(cfg).__name__}")
    if not isinstance(design, StudyDesign):
        raise InputError("design", f"expected a StudyDesign, got {type(design).__name__}")
    names = [p.name for p in cfg.plants]
    if list(design.plants.names()) != names:
        raise InputError("design", f"plants {list(design.plants.names())} are not the study's {names}")
    m = cfg.mission
    noise = None
    if m is not None and m.current_step_std > 0:
        noise = physical_noise(m.current_step_std, m.current_dt, m.speed, m.current_max)
    cont, disc, rows = [], [], []
    for i, spec in enumerate(cfg.plants):
        pd = design.plant(spec.name)
        if pd.dt is None or pd.data.side != "input":
            continue
        pc = design_plant(continuous_spec(spec), i, margins=False)
        dc, dd = _domain(pc, from_table=False), _domain(pd, from_table=True)
        cont.append(dc)
        disc.append(dd)
        if noise is not None and pd.data.A.shape[0] == noise.W.shape[0] and pd.data.C.shape[0] == noise.V.shape[0]:
            rows += _noise_rows(pc, dc, noise) + _noise_rows(pd, dd, noise)
    return DesignVariants(continuous=tuple(cont), discrete=tuple(disc), noise=noise if rows else None, rows=tuple(rows))
