"""The design record: one JSON-ready serialization of a plant design (pure: no files).

:func:`design_record` turns a :class:`lqgltr.study.PlantDesign` into a mapping of plain Python
values (``dict``, ``list``, ``str``, ``int``, ``float``, ``bool``, ``None``) with one set of keys.
``design.json`` (``lqgltr design``), the report's ``results.json`` and the campaign's summary all
write this record, so a key means the same thing in every file. The keys are documented in
``docs/record.md`` and checked against the JSON Schemas ``docs/schema/design.schema.json`` and
``docs/schema/results.schema.json``.

Conventions of the values:

* a matrix is a list of rows; a complex number ``{"re": x, "im": y}``;
* entries of a matrix whose magnitude is at most :data:`ROUNDOFF` times the matrix's largest
  entry are written as ``0`` (they are round-off, e.g. ``1.263e-16`` on one machine and
  ``3.591e-16`` on another); the real and imaginary parts of a list of poles or zeros likewise,
  relative to the largest modulus of the list;
* NaN (a quantity that does not exist, e.g. the phase margin of a loop that never crosses 0 dB)
  is ``null``; infinities are the strings ``"inf"`` and ``"-inf"`` (JSON has no literal).

Which Riccati equation sets the target and which is recovered depends on the side (Doyle &
Stein 1981; Maciejowski 1989, sec. 5.4): at the plant input the target is the LQR loop
``F (sI - A)^{-1} B`` and the Kalman filter is recovered with ``W = W0 + rho B B^T``; at the plant
output the target is the Kalman-filter loop ``C (sI - A)^{-1} L`` and the regulator is recovered
with ``Q = Q0 + rho C^T C``. The record names both explicitly (``target`` and ``recovered``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from inspect import getattr_static
from typing import Any

import numpy as np

from lqgltr.errors import InputError

__all__ = [
    "ERROR_DEFINITIONS",
    "GM_INF",
    "GM_ZERO",
    "RECORD_VERSION",
    "ROUNDOFF",
    "clean_matrix",
    "clean_values",
    "design_record",
    "rho_choice_record",
    "sanitize_margins",
    "side_semantics",
    "signal_list",
]

#: Version of the record's keys (bumped when a key changes meaning or is removed). 2: ``domain``,
#: ``dt``, ``sampled``, ``weights_used``, ``rho_choice``, ``recovery.definitions``,
#: ``chosen.error_whole_grid``; ``squaring_up.rhp_zeros`` became ``unstable_zeros`` and
#: ``minimum_phase`` follows the domain (``|z| < 1`` for a discrete design).
RECORD_VERSION = 2

#: What the two recovery-error figures of the record are (``recovery.definitions``).
ERROR_DEFINITIONS = {
    "error": "max over the whole frequency grid of the largest singular value of the relative recovery "
             "error (L_T - L_rho)(I + L_T)^-1, per rho",
    "error_in_band": "the same maximum over recovery.band only (the whole grid when band is null); "
                     "chosen.error and the report's recovery tables use it",
}

#: Entries below this fraction of their matrix's (vector's) largest magnitude are written as 0.
ROUNDOFF = 1e-12

#: Gain-margin factors below GM_ZERO are written as 0 and above GM_INF as infinite: the loop
#: tolerates any gain reduction (increase) in practice, and the digits of such values are
#: round-off (they differ between BLAS builds), not design information.
GM_ZERO = 1e-6
GM_INF = 1e6

_GM_KEYS = {"gm_lower": "gm_lower_frequency", "gm_upper": "gm_upper_frequency",
            "disk_gm_lower": None, "disk_gm_upper": None}


def _num(x: float) -> float | str | None:
    """A finite float as is, NaN as None, infinities as ``"inf"`` / ``"-inf"``; -0.0 as 0.0."""
    x = float(x)
    if math.isnan(x):
        return None
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return 0.0 if x == 0.0 else x


def clean_matrix(M: Any) -> list[list[float | str | None]] | None:
    """A real matrix as rows, with entries below :data:`ROUNDOFF` x its largest entry set to 0.

    ``None`` stays ``None``. A vector is written as one column.

    Raises
    ------
    ValueError
        If ``M`` is complex or has more than two dimensions.
    """
    if M is None:
        return None
    a = np.asarray(M)
    if np.iscomplexobj(a):
        raise InputError("M", "expected a real matrix, got complex entries")
    a = np.atleast_1d(a.astype(float))
    if a.ndim == 1:
        a = a.reshape(-1, 1)
    if a.ndim != 2:
        raise InputError("M", f"expected a matrix, got {a.ndim} dimensions")
    finite = np.isfinite(a)
    scale = float(np.max(np.abs(a[finite]))) if finite.any() else 0.0
    out = a.copy()
    out[finite & (np.abs(out) <= ROUNDOFF * scale)] = 0.0
    return [[_num(v) for v in row] for row in out]


def clean_values(v: Any) -> list[Any]:
    """A vector (poles, zeros, a sweep) as a list; complex entries as ``{"re", "im"}``.

    Real vectors are written as they are (a ρ sweep spans many decades; nothing in it is
    round-off). For complex vectors, real and imaginary parts at most :data:`ROUNDOFF` times the
    largest modulus of the vector are set to 0, and a vector whose imaginary parts all vanish
    is still written as complex entries (a list of poles keeps one form).
    """
    a = np.atleast_1d(np.asarray(v))
    if a.ndim != 1:
        raise InputError("v", f"expected a vector, got shape {a.shape}")
    if not np.iscomplexobj(a):
        return [_num(x) for x in a.astype(float)]
    finite = np.isfinite(a)
    scale = float(np.max(np.abs(a[finite]))) if finite.any() else 0.0
    re, im = a.real.copy(), a.imag.copy()
    re[np.abs(re) <= ROUNDOFF * scale] = 0.0
    im[np.abs(im) <= ROUNDOFF * scale] = 0.0
    return [{"re": _num(r), "im": _num(i)} for r, i in zip(re, im)]


def _poles(v: Any) -> list[Any]:
    return clean_values(np.asarray(v, dtype=complex))


def sanitize_margins(data: Mapping[str, Any]) -> dict[str, Any]:
    """``MarginsTable.to_dict()`` with round-off gain margins made exact.

    Gain margins below :data:`GM_ZERO` become 0 and above :data:`GM_INF` ``"inf"`` (and their
    meaningless crossover frequencies ``None``); NaN becomes ``None``.

    Raises
    ------
    ValueError
        If ``data`` is not a mapping with ``rows``.
    """
    if not isinstance(data, Mapping) or "rows" not in data:
        raise InputError("data", f"expected MarginsTable.to_dict() with 'rows', got {type(data).__name__}")
    rows = []
    for r in data["rows"]:
        r = {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in dict(r).items()}
        for k, fk in _GM_KEYS.items():
            v = r.get(k)
            if v is None:
                continue
            v = float(v)
            if 0.0 < v < GM_ZERO:
                r[k] = 0.0
            elif math.isfinite(v) and v > GM_INF:
                r[k] = "inf"
            else:
                continue
            if fk is not None:
                r[fk] = None
        rows.append(r)
    return {**dict(data), "rows": rows}


def side_semantics(side: str, dt: float | None = None) -> dict[str, str]:
    """What the target and the recovered half of an LQG/LTR design are on ``side``.

    ``dt`` (the sample period of a discrete design) writes the expressions in z with the sampled
    matrices: ``F(zI−A_d)⁻¹B̄_d``, ``eig(A_d − B_dF)`` (Maciejowski 1985 for discrete LTR).

    Input side (Doyle & Stein 1981): the target is the LQR loop, the Kalman filter is recovered;
    output side (the dual): the target is the Kalman-filter loop, the regulator is recovered.

    Returns
    -------
    dict
        ``target`` (``"lqr"``/``"kalman"``), ``target_gain`` (``"F"``/``"L"``), ``target_poles``
        (``"regulator"``/``"estimator"``), ``recovered`` (``"kalman"``/``"lqr"``),
        ``recovered_gain`` (``"L"``/``"K"``), ``recovered_poles``, ``broken_at``
        (``"plant input"``/``"plant output"``), ``loop`` (``"K(s)P(s)"``/``"P(s)K(s)"``),
        ``target_loop`` (``"F(sI−A)⁻¹B"``/``"C(sI−A)⁻¹L"``), ``riccati`` (the recovered weight),
        ``dummy`` (``"columns"``/``"rows"``).

    Raises
    ------
    ValueError
        If ``side`` is neither ``"input"`` nor ``"output"``.
    """
    if side not in ("input", "output"):
        raise InputError("side", f"expected 'input' or 'output', got {side!r}")
    z, d = ("s", "") if dt is None else ("z", "_d")
    A, B = f"A{d}", f"B{d}"
    common = {"domain": "continuous" if dt is None else "discrete", "var": z,
              "regulator_eig": f"eig({A} − {B}F)", "estimator_eig": f"eig({A} − LC{d})",
              "regulator_eig_k": f"eig({A} − {B}K)"}
    if side == "input":
        return {**common, "target": "lqr", "target_gain": "F", "target_poles": "regulator", "recovered": "kalman",
                "recovered_gain": "L", "recovered_poles": "estimator", "broken_at": "plant input",
                "loop": f"K({z})P({z})", "target_loop": f"F({z}I−{A})⁻¹B̄{d}",
                "riccati": "W = W₀ + ρ B̄B̄ᵀ" if dt is None else "W = W₀T + ρ B̄_dB̄_dᵀ (and V/T)",
                "dummy": "columns"}
    return {**common, "target": "kalman", "target_gain": "L", "target_poles": "estimator", "recovered": "lqr",
            "recovered_gain": "K", "recovered_poles": "regulator", "broken_at": "plant output",
            "loop": f"P({z})K({z})", "target_loop": f"C̄{d}({z}I−{A})⁻¹L",
            "riccati": "Q = Q₀ + ρ C̄ᵀC̄" if dt is None else "Q = Q₀ + ρ C̄_dᵀC̄_d",
            "dummy": "rows"}


def signal_list(names: Sequence[str], units: Sequence[str | None] | None = None) -> list[dict[str, Any]]:
    """Signals as ``[{"name": ..., "unit": ... or None}, ...]``."""
    units = list(units) if units is not None else [None] * len(names)
    if len(units) != len(names):
        raise InputError("units", f"expected {len(names)} entries, got {len(units)}")
    return [{"name": str(n), "unit": None if u is None else str(u)} for n, u in zip(names, units)]


_MISSING = object()


def _plant_system(pd: Any) -> Any:
    """The design plant of ``pd``: its matrices (``pd.system``, no python-control system built)
    when it has them, else ``pd.plant``."""
    sysd = getattr_static(pd, "system", None)
    return pd.system if sysd is not None else pd.plant


def _signals(pd: Any) -> dict[str, list[dict[str, Any]]]:
    sys = _plant_system(pd)
    units = getattr(pd.data, "units", None) or (None, None, None)
    return {
        "states": signal_list(sys.state_labels, units[0]),
        "inputs": signal_list(sys.input_labels, units[1]),
        "outputs": signal_list(sys.output_labels, units[2]),
    }


def _guarantees(g: Any) -> dict[str, Any] | None:
    if g is None:
        return None
    return {"ok": bool(g.ok), "violations": [str(v) for v in g.violations], "diagonal_R": bool(g.diagonal_R)}


def _weights(w: Mapping[str, Any] | None) -> dict[str, Any] | None:
    if w is None:
        return None
    return {k: clean_matrix(w.get(k)) for k in ("Q", "R", "N", "W0", "V", "G")}


def _with_kinds(margins: dict[str, Any], pd: Any) -> dict[str, Any]:
    """Each margins row with the ``kind`` of its loop (``target``, ``lqg``, ``ltr``), from the
    design's own mapping (:attr:`lqgltr.study.PlantDesign.margin_loops`), so readers of the record
    never parse a loop label."""
    kinds = {label: kind for kind, label in getattr(pd, "margin_loops", {}).items()}
    return {**margins, "rows": [{**r, "kind": kinds.get(r.get("loop"))} for r in margins["rows"]]}


def rho_choice_record(pd: Any) -> dict[str, Any]:
    """How ρ was chosen: the criterion actually applied and what it evaluated.

    ``criterion`` is ``"error"`` (the smallest ρ whose in-band recovery error is at most ``tol``,
    :func:`lqgltr.choose_rho`) or ``"disk_margin"`` (the smallest ρ whose loop reaches
    ``fraction`` of the target's multiloop disk margin, evaluated at ``rate`` Hz or as designed,
    :func:`lqgltr.choose_rho_margin`); ``evaluated`` lists every ρ scanned with its margins.
    """
    d, mc = pd.data, getattr(pd, "margin_choice", None)
    criterion = str(getattr(d, "criterion", "error"))
    out: dict[str, Any] = {
        "criterion": criterion,
        "tol": _num(d.tol) if criterion == "error" else None,
        "band": None if d.band is None else [_num(d.band[0]), _num(d.band[1])],
        "fraction": None, "rate": None, "target_alpha": None, "baseline_alpha": None, "evaluated": None,
        "index": int(pd.choice.index),
    }
    if mc is not None:
        out.update({
            "fraction": _num(mc.fraction),
            "rate": None if mc.dt is None else _num(1.0 / mc.dt),
            "target_alpha": _num(mc.target_alpha),
            "baseline_alpha": {k: _num(v) for k, v in sorted(mc.baseline_alpha.items())} or None,
            "evaluated": [{"rho": _num(r), "alpha": {k: _num(v) for k, v in sorted(a.items())}}
                          for r, a in mc.evaluated],
        })
    return out


def design_record(pd: Any) -> dict[str, Any]:
    """The record of one plant design (see the module docstring and ``docs/record.md``).

    Parameters
    ----------
    pd : lqgltr.study.PlantDesign
        A plant design from :func:`lqgltr.study.design_plant` / :func:`lqgltr.study.design_study`.

    Returns
    -------
    dict
        JSON-ready (plain Python values only), one set of keys for every side and plant.

    Raises
    ------
    ValueError
        If ``pd`` is not a plant design.
    """
    for attr in ("data", "plant", "target", "ltr", "lqg", "choice", "zeros", "controller", "margins"):
        if getattr_static(pd, attr, _MISSING) is _MISSING:  # not read: reading builds a python-control system
            raise InputError("pd", f"expected a PlantDesign (missing {attr!r}), got {type(pd).__name__}")
    d, res, i = pd.data, pd.ltr, pd.choice.index
    sem = side_semantics(d.side)
    n, m, p = d.A.shape[0], d.B.shape[1], d.C.shape[0]
    if d.side == "input":
        tgain, rgain = pd.target.K, res.filter_gains[i]
    else:
        tgain, rgain = pd.target.L, res.state_gains[i]
    zeros = np.asarray(pd.zeros.zeros, dtype=complex)
    dt = getattr(pd, "dt", None)
    K = pd.controller_system if getattr_static(pd, "controller_system", None) is not None else pd.controller
    i_err = np.asarray(res.recovery_error, dtype=float)
    margins = pd.margins.to_dict() if hasattr(pd.margins, "to_dict") else pd.margins
    return {
        "name": str(pd.name),
        "description": str(getattr(d, "description", "") or ""),
        "source": str(d.source),
        "side": d.side,
        "domain": "continuous" if dt is None else "discrete",
        "dt": None if dt is None else float(dt),
        "dimensions": {"states": int(n), "inputs": int(m), "outputs": int(p)},
        "signals": _signals(pd),
        "plant": {k: clean_matrix(getattr(d, k)) for k in ("A", "B", "C", "D", "E")},
        # the ZOH plant the discrete design was made on (null for a continuous design)
        "sampled": None if dt is None else {k: clean_matrix(getattr(_plant_system(pd), k)) for k in ("A", "B", "C", "D")},
        "weights": {k: clean_matrix(getattr(d, k)) for k in ("Q", "R", "N", "W0", "V", "G")},
        "weights_used": _weights(getattr(pd, "weights_used", None)),
        "target": {
            "kind": sem["target"],
            "gain_name": sem["target_gain"],
            "gain": clean_matrix(tgain),
            "poles_kind": sem["target_poles"],
            "poles": _poles(pd.target.poles),
        },
        "recovered": {
            "kind": sem["recovered"],
            "gain_name": sem["recovered_gain"],
            "gain": clean_matrix(rgain),
            "poles_kind": sem["recovered_poles"],
            "poles": _poles(pd.recovered_poles),
        },
        "squaring_up": {
            "dummy_kind": sem["dummy"],
            "dummy": clean_matrix(res.dummy_columns),
            "zeros": _poles(zeros),
            "unstable_zeros": _poles(np.asarray(pd.zeros.unstable(), dtype=complex)),
            "normal_rank": int(pd.zeros.normal_rank),
            "degenerate": bool(pd.zeros.degenerate),
            "minimum_phase": bool(pd.zeros.minimum_phase),
        },
        "recovery": {
            "rho": clean_values(np.asarray(res.rho, dtype=float)),
            "error": clean_values(i_err),
            "error_in_band": clean_values(np.asarray(pd.band_errors, dtype=float)),
            "lqg_error": _num(float(np.asarray(pd.lqg.recovery_error)[0])),
            "tol": _num(d.tol),
            "band": None if d.band is None else [_num(d.band[0]), _num(d.band[1])],
            "omega_range": [_num(res.omega[0]), _num(res.omega[-1])],
            "definitions": dict(ERROR_DEFINITIONS),
        },
        "rho_choice": rho_choice_record(pd),
        "chosen": {"rho": _num(pd.choice.rho), "index": int(i), "error": _num(pd.choice.error),
                   "error_whole_grid": _num(float(i_err[i]))},
        "controller": {**{k: clean_matrix(getattr(K, k)) for k in ("A", "B", "C", "D")},
                       **({} if dt is None else {"dt": float(dt)})},
        "closed_loop_poles": _poles(pd.closed_loop_poles),
        "margins": None if margins is None else _with_kinds(sanitize_margins(margins), pd),  # None: margins=False
        "lqr_guarantees": _guarantees(pd.guarantees),
        "warnings": [str(w) for w in pd.warnings],
    }
