"""Fidelity results (``fidelity.json`` of ``lqgltr calibrate``) → the report's verdict section.

Pure: plain data in, template context out. :func:`fidelity_section` gives

* the *verdict* table, first in the report: what reproduces, what does not (each with the tested
  reason from the attribution), what was fitted, what was assumed, and the design's robustness —
  the recovered loop's multiloop disk margins beside the target's and plain LQG's, in plain words
  when loop transfer recovery made the loop less robust;
* the claims table (paper, ours with 95 % interval, status, verdict);
* the attribution table (every tested cause of every claim the study does not reproduce);
* the calibration table (parameters before / after, the held-out measurement).

Definitions: ``docs/reproduction.md``; the harness: :mod:`lqgltr.fidelity`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from lqgltr.report.context import ReportFigure, _h, fmt
from lqgltr.report.figures_mission import fig_verdict

__all__ = ["fidelity_section", "power_sentence", "robustness_rows", "sensitivity_table", "verdict_rows"]

_STATUS = {"fitted": "fitted", "predicted": "predicted", "assumed": "assumed"}


def _val(x: Any, unit: str = "") -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    return f"{fmt(x, 3)} {unit}".strip()


def _ci(v: Mapping[str, Any], unit: str = "") -> str:
    m, (lo, hi) = v.get("mean", v.get("ours")), v.get("ci", [None, None])
    if m is None:
        return "—"
    if lo is None or hi is None or lo == hi:
        return _val(m, unit)
    return f"{fmt(m, 3)} [{fmt(lo, 3)}, {fmt(hi, 3)}] {unit}".strip()


def _paper(c: Mapping[str, Any]) -> str:
    return _val(c["paper"], c["unit"]) if c.get("paper") is not None else "holds (text)"


def _physical(variants: Mapping[str, Any] | None, plant: str, domain: str, side: str) -> str | None:
    """The recorded comparison with plain LQG under physically derived noise, in words (None
    without it): which loop the ``design_variants`` record says is the more robust at ``side``."""
    if not variants:
        return None
    rows = [r for r in variants.get("noise_comparison", ())
            if r["plant"] == plant and r["domain"] == domain and r["loop"] == "lqg_physical"]
    wins = [w for w in variants.get("more_robust", ()) if w["plant"] == plant and w["domain"] == domain]
    if not rows or not wins:
        return None
    a, w = rows[0][f"alpha_{side}"], wins[0]["lqg_physical"][side]
    verdict = {"ltr": "LTR is MORE robust", "lqg": "LTR is less robust", "equal": "they are equal"}.get(w, "—")
    return (f"with the study's arbitrary W₀ = 1e-6 I; against plain LQG with W and V derived from the current and the "
            f"sensors (α {fmt(a, 3)}) {verdict} (section “The continuous design and physically derived noise”)")


def robustness_rows(design: Any, variants: Mapping[str, Any] | None = None) -> list[dict[str, Any]]:
    """Multiloop disk margin α (skew 0) of target, plain LQG and LQG/LTR where each plant is
    recovered and at its other side, with a plain-words verdict (Seiler, Packard & Gahinet 2020).

    A plant designed in discrete time (``design_rate``) has its margins table on the sampled
    loops (ZOH plant, the compensator as it runs, the discrete LQR target): the words then say
    at which rate, and ``rate_hz`` holds it (None for a continuous design). With ``variants``
    (the ``design_variants`` record of :mod:`lqgltr.remus.design_variants`) the words add the
    comparison with plain LQG under physically derived noise, read from that record."""
    out = []
    for pd in getattr(design, "plants", ()):
        dt = getattr(pd, "dt", None)
        rate = None if dt is None else 1.0 / float(dt)
        alpha: dict[tuple[str, str], float] = {}
        for kind in ("target", "lqg", "ltr"):  # loops by kind, never by their printed label
            for s in ("input", "output"):
                got = pd.multiloop_alpha(kind, s)
                if got is not None and math.isfinite(got[0]):
                    alpha[(kind, s)] = got[0]
        side = pd.ltr.side
        for s in (side, "output" if side == "input" else "input"):
            t, q, l = alpha.get(("target", s)), alpha.get(("lqg", s)), alpha.get(("ltr", s))
            if l is None or q is None:
                continue
            words = [] if rate is None else [f"loops sampled at {fmt(rate, 3)} Hz, as run"]
            if l < q:
                words.append(f"LTR is LESS robust than plain LQG here (α {fmt(l, 3)} < {fmt(q, 3)})")
            else:
                words.append(f"LTR is at least as robust as plain LQG (α {fmt(l, 3)} ≥ {fmt(q, 3)})")
            if t is not None:
                words.append(f"{'short of' if l < t else 'meets'} the target's α {fmt(t, 3)}")
            phys = _physical(variants, pd.name, "continuous" if rate is None else "discrete", s)
            if phys is not None:
                words.append(phys)
            out.append({"plant": pd.name, "side": s, "recovered": s == side, "target": t, "lqg": q, "ltr": l,
                        "less_robust": l < q, "rate_hz": rate, "text": "; ".join(words)})
    return out


def _pi(c: Mapping[str, Any], unit: str = "") -> str:
    lo, hi = (c.get("prediction_interval") or [None, None])[:2]
    if lo is None or hi is None:
        return "—"
    if lo == hi:
        return f"{fmt(lo, 3)} {unit} (identical runs)".strip()
    return f"[{fmt(lo, 3)}, {fmt(hi, 3)}] {unit}".strip()


def power_sentence(claims: Sequence[Mapping[str, Any]]) -> str:
    """The runs and the statistical power of the claims, in words: runs per case and the smallest
    shift of a claim's mean the runs resolve (80 % power, 5 % level; :func:`lqgltr.fidelity.claims.resolvable_effect`),
    as a fraction of the paper's value over the quantitative claims with spread."""
    if not claims:
        return ""
    n = min(int(c["n"]) for c in claims)
    rel = sorted(abs(c["resolvable"] / c["paper"]) for c in claims
                 if c.get("paper") and c.get("resolvable") is not None and c["resolvable"] > 0)
    words = f"{n} runs per case"
    if rel:
        med = rel[len(rel) // 2]
        words += (f"; they resolve a shift of a claim's mean of {fmt(100 * rel[0], 2)} % to {fmt(100 * rel[-1], 2)} % "
                  f"of the paper's value (median {fmt(100 * med, 2)} %; 80 % power at the 5 % level) on the "
                  f"{len(rel)} quantitative claims whose runs differ, and any shift on the others (identical runs)")
    return words


def verdict_rows(claims: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """One row per claim for the verdict figure: paper, ours, prediction interval, verdict,
    status (the one source: ``fidelity.json``'s claims; quantitative claims only)."""
    out = []
    for c in claims:
        if c.get("paper") is None or c.get("ours") is None:
            continue
        lo, hi = c.get("prediction_interval") or [None, None]
        out.append({"name": c["claim"], "unit": c["unit"], "paper": float(c["paper"]), "ours": float(c["ours"]),
                    "pi": (lo, hi), "verdict": c["verdict"], "status": c["status"]})
    return out


def sensitivity_table(sens: Mapping[str, Any], by_id: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
    """Table V5: the claims at each value of each hand-chosen setting (``fidelity.json``
    ``sensitivity``, :mod:`lqgltr.fidelity.sensitivity`); the study's value in bold words."""
    ids: list[str] = []
    for st in sens["settings"]:
        for cid in st["claims"]:
            if cid not in ids:
                ids.append(cid)
    rows = []
    for st in sens["settings"]:
        for k, v in enumerate(st["values"]):
            mark = " (study)" if v == st["study_value"] else ""
            cells = [st["label"], f"{fmt(v, 4)}{mark}"]
            for cid in ids:
                c = st["claims"].get(cid)
                unit = by_id[cid]["unit"] if cid in by_id else ""
                cells.append("—" if c is None else f"{_val(c['mean'][k], unit)} ({c['verdict'][k]})")
            rows.append({"cells": cells})
    paper = ["paper", ""] + [_paper(by_id[cid]) if cid in by_id else "—" for cid in ids]
    return {"id": "tab-sensitivity", "number": "V5",
            "title": "Sensitivity of the search times and savings to the hand-chosen field geometry",
            "cls": "textual", "header": [_h("setting", "value", *[by_id[c]["claim"] if c in by_id else c for c in ids])],
            "rows": [{"cells": paper}] + rows,
            "note": f"One setting at a time, the others at the study's values, on the same {sens['runs']} seeds; "
                    "verdicts as in Table V2. The paper gives neither the field's size nor the lanes' overrun."}


def fidelity_section(data: Mapping[str, Any], design: Any, *, stale: bool = False,
                     variants: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Template context and ``results.json`` entries of the verdict section.

    Every verdict and cause the report prints comes from ``data`` (``fidelity.json``): the claims'
    ``verdict`` and ``attribution`` (the rule for "explained by",
    :func:`lqgltr.fidelity.attribution.explains`), so no two tables can disagree.

    Parameters
    ----------
    data : mapping
        Content of ``fidelity.json`` (:meth:`lqgltr.fidelity.run.FidelityResult.to_json_dict`).
    design : StudyDesign
        For the margins of the robustness row.
    stale : bool
        The file was computed for another model (its digest differs from the study's): the section
        then only says so and contributes nothing to ``results.json``.
    variants : mapping, optional
        The ``design_variants`` record (:func:`robustness_rows`).

    Returns
    -------
    dict
        ``verdict`` (table), ``figures`` (the one-figure verdict, a
        :class:`lqgltr.report.context.ReportFigure`), ``tables`` (claims, attribution, joint test,
        calibration), ``text`` and ``results`` (``claims``, ``calibration``, ``attribution``).
    """
    if stale:
        return {"stale": True, "verdict": None, "figures": [], "tables": [], "results": {},
                "text": "fidelity.json was computed for another version of this study: rerun "
                        "`lqgltr calibrate` (the verdict is left out rather than shown for the wrong model)."}
    claims: Sequence[Mapping[str, Any]] = data["claims"]
    att = {r["id"]: r for r in data["attribution"]["claims"]}
    causes = {c["id"]: c for c in data["attribution"]["causes"]}
    cal = data["calibration"]
    good = [c for c in claims if c["verdict"] == "reproduces"]
    bad = [c for c in claims if c["verdict"] != "reproduces"]

    def names(cs: Sequence[Mapping[str, Any]]) -> str:
        return "; ".join(c["claim"] for c in cs) or "none"

    rob = robustness_rows(design, variants)
    power = power_sentence(claims)
    vrows = [
        {"cells": ["Runs and power", f"{power} (seed {cal['seed']}: the runs of the committed campaign). The paper "
                   "reports one realization; it is judged against the 95 % prediction interval of one of our runs."]},
        {"cells": [f"Reproduces ({len(good)} of {len(claims)})",
                   "predicted: " + names([c for c in good if c["status"] == "predicted"])
                   + ("; fitted or assumed: " + names([c for c in good if c["status"] != "predicted"])
                      if any(c["status"] != "predicted" for c in good) else "")
                   + " (values in Table V2)"]},
    ]
    for c in bad:
        vrows.append({"cells": [f"Does not reproduce: {c['claim']}",
                                f"paper {_paper(c)}, ours {_ci(c, c['unit'])}, one run {_pi(c, c['unit'])} "
                                f"({c['verdict']}, {c['status']}). Tested causes: {c['attribution']}"],
                      "cls": "bad"})
    fitted = [c for c in claims if c["status"] == "fitted"]
    # declared in calibration.fit (the grid's claims) but moved by no parameter: predicted
    unmoved = [c for c in claims if c["id"] in cal.get("grid_claims", ()) and c["status"] != "fitted"]
    params = cal.get("parameters", [])
    if params:
        vrows.append({"cells": ["Fitted", f"{', '.join(p['name'] + ' = ' + fmt(p['fitted'], 4) for p in params)} "
                                f"to: {names(fitted)}"
                                + (f". Also in the fit but moved by no parameter (so predicted): {names(unmoved)}"
                                   if unmoved else "")]})
    for c in claims:
        if c["status"] == "assumed":
            vrows.append({"cells": ["Assumed", f"{c['claim']}: {c.get('assumed_because', '')}"]})
    for r in rob:
        vrows.append({"cells": [f"Robustness, {r['plant']} at the plant {r['side']}"
                                + (" (recovered)" if r["recovered"] else ""), r["text"]],
                      "cls": "bad" if r["less_robust"] else None})
    held = cal.get("heldout")
    if held:
        d = held["mean_log_distance"]
        mv = held.get("movable", {})
        md = mv.get("mean_log_distance", {})
        vrows.append({"cells": ["Calibrated vs today's model", (
            f"over the {held.get('quantitative', held['claims'])} held-out quantitative claims (of {held['claims']} "
            f"held-out claims): mean |ln(ours/paper)| {fmt(d['baseline'], 3)} before, {fmt(d['fitted'], 3)} after "
            f"calibration; over the {mv.get('quantitative', '—')} of them some parameter moves: "
            f"{fmt(md.get('baseline'), 3)} before, {fmt(md.get('fitted'), 3)} after; reproduced "
            f"{held['reproduced']['baseline']} → {held['reproduced']['fitted']}. The calibrated model is "
            f"{'closer' if held['closer'] else 'NOT closer'} to the paper and {'is' if cal.get('adopted') else 'is not'} "
            "the study's model.")]})
    verdict = {"id": "tab-verdict", "number": "V1", "title": "Verdict: what reproduces, what does not, what was fitted",
               "cls": "textual", "header": [_h("", "")], "rows": vrows,
               "note": "Reproduces: the paper's value lies in the 95 % prediction interval of one of our runs, widened "
                       "by 20 % of the paper's value (qualitative claims: the interval of the mean difference lies on "
                       "the paper's side of zero). Explained by X: the claim reproduces under X AND X's paired effect "
                       "interval excludes zero; otherwise not explained. Fitted: a fitted parameter moves the claim by "
                       "more than its interval. Method: docs/reproduction.md."}

    crow = [{"cells": [f"{c['claim']} — {c['source']}", _paper(c), _ci(c, c['unit']), _pi(c, c["unit"]),
                       _val(c.get("resolvable"), c["unit"]), _STATUS[c["status"]], c["verdict"], c["attribution"]]}
            for c in claims]
    ctable = {"id": "tab-fidelity-claims", "number": "V2",
              "title": "Every claim of the paper: ours with the 95 % interval of the mean and of one run",
              "cls": "textual",
              "header": [_h("claim", "paper", "ours (mean, 95 % CI)", "one run (95 % PI)", "resolves", "status",
                            "verdict", "attribution")],
              "rows": crow,
              "note": f"{power} (seed {cal['seed']}). PI: Student-t prediction interval of one run, mean ± "
                      "t·s·√(1 + 1/n) (Hahn & Meeker 1991). Resolves: the smallest shift of the mean detected with 80 % "
                      "power. Calm runs without sensor noise differ only in their mine fields: zero-width intervals "
                      "are exact, not a lack of runs."}
    arow = []
    for c in bad:
        a = att[c["id"]]
        for e in a["causes"]:
            cause = causes[e["cause"]]
            arow.append({"cells": [c["claim"], _paper(c), _ci(a["baseline"], c["unit"]),
                                   f"{cause['label']} ({cause['group']})", _pi(e["value"], c["unit"]),
                                   _ci({"mean": e["effect"], "ci": e["effect_ci"]}, c["unit"]), e["value"]["verdict"],
                                   "yes" if e.get("explains") else "no"]})
    atable = {"id": "tab-attribution", "number": "V3", "title": "Attribution: every tested cause of each claim not reproduced",
              "cls": "textual", "header": [_h("claim", "paper", "ours", "tested cause", "one run with the cause (PI)",
                                              "effect (paired)", "verdict with the cause", "explains")],
              "rows": arow,
              "note": f"Each cause alone and, for the factorial groups "
                      f"({'; '.join(' × '.join(g) for g in data['attribution'].get('factorials', [])) or 'none'}), every "
                      f"combination, on the same {data['attribution']['runs']} seeds as ours (paired effect, 95 % "
                      "Student-t interval). Explains: reproduces with the cause and the effect's interval excludes "
                      "zero. Causes come from what the paper's text leaves open (lqgltr/remus/claims.py)."}
    irow, iprint = [], []
    for c in claims:
        nonzero = []
        for i in att[c["id"]].get("interactions", []):
            lo, hi = i["ci"]
            if lo is not None and hi is not None and (lo > 0 or hi < 0) and i["interaction"]:
                nonzero.append(i)
                irow.append({"cells": [c["claim"], " × ".join(causes[x]["label"] for x in i["causes"]),
                                       _ci({"mean": i["interaction"], "ci": i["ci"]}, c["unit"])]})
        if nonzero:
            big = max(nonzero, key=lambda i: abs(i["interaction"]))  # the first of equal ones
            iprint.append({"cells": [c["claim"], str(len(nonzero)),
                                     " × ".join(causes[x]["label"] for x in big["causes"]),
                                     _ci({"mean": big["interaction"], "ci": big["ci"]}, c["unit"])]})
    tables = [ctable, atable]
    inote = ("Interaction = effect(A + B) − effect(A) − effect(B) per run, 95 % Student-t interval; "
             "only those whose interval excludes zero are listed.")
    itable = {"id": "tab-interactions", "number": "V3b", "title": "Joint test: interactions that are not zero",
              "cls": "textual", "header": [_h("claim", "causes", "interaction (paired)")],
              "rows": irow or [{"cells": ["none", "every pairwise interaction's interval contains zero", "—"]}],
              "note": inote}
    if irow:
        # the PDF's form (``pdf``, printed when the context has ``pdf_print``): one row per claim
        itable["pdf"] = {
            "id": "tab-interactions", "number": "V3b", "cls": "textual",
            "title": "Joint test: interactions that are not zero, the largest of each claim",
            "header": [_h("claim", "not zero", "largest: causes", "its interaction (paired)")], "rows": iprint,
            "note": f"Printed one row per claim: the {len(irow)} interactions whose interval excludes zero, one "
                    f"row each, are in report.html and results.json (attribution). {inote}"}
    tables.append(itable)
    if params:
        br = cal.get("bracketed", {})
        prow = [{"cells": [p["name"], fmt(p["baseline"], 4), fmt(p["fitted"], 4),
                           "yes" if br.get(p["name"]) else "no (at the grid's edge)"]} for p in params]
        obj = cal["objective"]
        tables.append({"id": "tab-calibration", "number": "V4", "title": "Calibration: fitted parameters",
                       "cls": "compact", "header": [_h("parameter", "before", "fitted", "inside its grid")],
                       "rows": prow,
                       "note": (f"Fitted {'(pinned in the study) ' if cal['pinned'] else ''}on a designed grid of "
                                f"{len(cal.get('grid', []))} points (every point in results.json) to "
                                f"{', '.join(cal['fit'])}: objective Σ ln²(ours/paper) {fmt(obj['baseline'], 3)} before, "
                                f"{fmt(obj['fitted'], 3)} after"
                                + ("" if cal.get("pin_is_optimum", True) else "; the pinned point is NOT the grid's "
                                   "optimum") + ". Every other claim is predicted out of sample.")})
    sens = data.get("sensitivity")
    if sens and sens.get("settings"):
        tables.append(sensitivity_table(sens, {c["id"]: c for c in claims}))
    results = {"claims": list(claims), "calibration": dict(cal), "attribution": dict(data["attribution"])}
    if sens:
        results["sensitivity"] = dict(sens)
    text = ("Each claim of the paper measured on our model, with the 95 % prediction interval of one run, marked "
            "fitted, predicted or assumed; every disagreement tested against the causes the paper's text leaves "
            "open, alone and jointly.")
    rows = verdict_rows(claims)
    figures = [ReportFigure("verdict", "V", "Verdict: the paper against ours, every quantitative claim",
                            "Paper's value (x) against our mean (y), log axes, with the 95 % prediction interval of one "
                            "run; colour: verdict; marker: fitted (square), predicted (circle), assumed (diamond); "
                            "dashed: ±20 % and the factor-2 band", fig_verdict, (rows,))] if rows else []
    return {"stale": False, "verdict": verdict, "figures": figures, "tables": tables, "results": results,
            "text": text, "power": power}
