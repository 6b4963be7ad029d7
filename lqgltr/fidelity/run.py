"""The whole fidelity study of a study config: claims, attribution and calibration.

:func:`run_fidelity` reads the ``calibration:`` section, loads its claim set, and

1. measures every claim on the study as written (``runs`` seeds from ``seed``);
2. tests every candidate cause of every claim (:func:`lqgltr.fidelity.attribution.attribute`,
   ``attribution_runs`` seeds);
3. fits the free parameters (unless pinned) and predicts the held-out claims under the model
   before and after calibration (:func:`lqgltr.fidelity.calibration.calibrate`);
4. measures the claims' sensitivity to the hand-chosen settings the claim set declares
   (``SENSITIVITY``, :func:`lqgltr.fidelity.sensitivity.sensitivity_study`).

Same config and seed give identical numbers (every batch draws from ``SeedSequence(seed)``).
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from lqgltr.errors import ConfigError
from lqgltr.fidelity.attribution import AttributionResult, attribute, factorial_causes
from lqgltr.fidelity.calibration import CalibrationResult, calibrate, check_claim_ids
from lqgltr.fidelity.claims import (
    Cause,
    Claim,
    ClaimValue,
    claim_cases,
    evaluate,
    load_claim_set,
    load_factorials,
)
from lqgltr.fidelity.config import CalibrationSpec, study_digest
from lqgltr.fidelity.model import ModelRunner, seed_list
from lqgltr.fidelity.sensitivity import SensitivityResult, sensitivity_study

__all__ = ["FidelityResult", "check_study", "run_fidelity"]


@dataclass(frozen=True)
class FidelityResult:
    """Claims of the study's model, with status and verdicts; attribution; calibration."""

    spec: CalibrationSpec
    claims: tuple[Claim, ...]
    causes: tuple[Cause, ...]
    values: dict[str, ClaimValue]
    attribution: AttributionResult
    calibration: CalibrationResult | None
    simulated_runs: int
    digest: str = ""
    sensitivity: SensitivityResult | None = None

    def to_json_dict(self) -> dict[str, Any]:
        """Content of ``fidelity.json`` (``lqgltr calibrate``), read by the report."""
        return {"study_digest": self.digest, "claims": self.claims_json(), "calibration": self.calibration_json(),
                "attribution": self.attribution.to_json_dict(), "simulated_runs": self.simulated_runs,
                "sensitivity": None if self.sensitivity is None else self.sensitivity.to_json_dict()}

    def status(self, claim_id: str) -> str:
        """``fitted`` / ``assumed`` / ``predicted`` (``predicted`` when nothing was fitted)."""
        if self.calibration is not None:
            return self.calibration.status[claim_id]
        return "assumed" if claim_id in self.spec.assumed else "predicted"

    def claims_json(self) -> list[dict[str, Any]]:
        """``results.json`` ``claims``: paper value, ours with 95 % interval, status, verdict."""

        def f(x: float) -> float | None:
            return float(x) if math.isfinite(x) else None

        out = []
        for c in self.claims:
            v = self.values[c.id]
            out.append({
                "id": c.id, "claim": c.text, "quote": c.quote, "source": c.source, "unit": c.unit, "kind": c.kind,
                "paper": c.paper, "ours": f(v.mean), "ci": [f(v.ci_low), f(v.ci_high)], "n": v.n,
                "std": f(v.std), "prediction_interval": [f(v.pi_low), f(v.pi_high)], "resolvable": f(v.resolvable),
                "status": self.status(c.id), "verdict": v.verdict,
                "attribution": self.attribution.row(c.id).verdict,
                **({"assumed_because": self.spec.assumed[c.id]} if c.id in self.spec.assumed else {}),
            })
        return out

    def calibration_json(self) -> dict[str, Any]:
        """``results.json`` ``calibration``: fitted parameters with values, the fit and the held-out test."""
        out: dict[str, Any] = {"claims": self.spec.claims, "seed": self.spec.seed, "runs": self.spec.runs,
                               "attribution_runs": self.spec.attribution_runs}
        if self.calibration is not None:
            out.update(self.calibration.to_json_dict())
        return out


def check_study(cfg: Any) -> tuple[CalibrationSpec, tuple[Claim, ...], tuple[Cause, ...]]:
    """The ``calibration:`` section and its claim set (with its factorials checked), before any
    work (ConfigError)."""
    cal = getattr(cfg, "calibration", None)
    if cal is None:
        raise ConfigError("calibration", "the study has no calibration: section")
    if getattr(cfg, "mission", None) is None:
        raise ConfigError("calibration", "needs a mission: section (the claims are measured on missions)")
    try:
        claims, causes = load_claim_set(cal.claims)
        factorial_causes(causes, load_factorials(cal.claims))
    except ValueError as exc:
        raise ConfigError("calibration.claims", str(getattr(exc, "reason", exc))) from None
    check_claim_ids(cal, claims)
    return cal, claims, causes


def run_fidelity(cfg: Any, design: Any, *, refit: bool = False,
                 batch_fn: Callable[..., Any] | None = None) -> FidelityResult:
    """Claims, attribution and calibration of a study (module docstring).

    Parameters
    ----------
    cfg : StudyConfig
        With ``calibration:`` and ``mission:`` sections.
    design : StudyDesign
        ``lqgltr.study.design_study(cfg)``.
    refit : bool
        Fit the parameters even when ``calibration.fitted`` pins them.
    batch_fn : callable, optional
        Batched simulator (default :func:`lqgltr.mission.run_batch`).
    """
    cal, claims, causes = check_study(cfg)
    runner = ModelRunner(cfg, design, seed_list(cal.seed, cal.runs), batch_fn=batch_fn)
    values = evaluate(claims, runner.run({}, claim_cases(claims)))
    arunner = runner if cal.attribution_runs == cal.runs else ModelRunner(
        cfg, design, seed_list(cal.seed, cal.attribution_runs), batch_fn=batch_fn)
    attribution = attribute(claims, causes, arunner, factorials=load_factorials(cal.claims))
    calibration = calibrate(cal, claims, runner, refit=refit, sweep_runner=arunner) if cal.parameters else None
    settings = getattr(importlib.import_module(cal.claims), "SENSITIVITY", ())
    sens = sensitivity_study(claims, settings, arunner) if settings else None
    runs = runner.simulated_runs + (arunner.simulated_runs if arunner is not runner else 0)
    return FidelityResult(cal, claims, causes, values, attribution, calibration, runs, study_digest(cfg), sens)
