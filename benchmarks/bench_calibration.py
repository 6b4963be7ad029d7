"""Fidelity study cost: claims, attribution and the calibration fit of the paper's study, with the
committed campaign sizes of ``calibration:`` in ``studies/remus_platoon.yaml``.

Goal (issue 10): the whole attribution + calibration runs in a few minutes at most on 2 cores,
ideally under 60 s with a warm numba cache, so that CI's drift gate can regenerate it.

    python benchmarks/bench_calibration.py [--quick] [--json PATH]

``--quick``: the pinned variant only, with 2 runs per case (fit, prediction, attribution)
instead of the committed 4, and its baseline of the same number of missions.

The design is computed once and not timed; one mission is run first so numba's cached kernels
are loaded. Timed, as ``lqgltr calibrate`` runs them:

* ``pinned``: claims + attribution + prediction with the study's pinned fit (what the report's
  drift gate regenerates);
* ``refit``: the same plus the grid fit (``lqgltr calibrate --refit``).

Baseline: the campaign's own Monte Carlo throughput — the same number of missions as ``refit``
simulated as plain Table 1 batches of the study (``run_batch``), so the ratio is the harness's
overhead over the simulator. Both fidelity runs must give identical claims (checked).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

from _repo import ROOT

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", type=Path, default=None, help="also write the numbers as JSON here")
    ap.add_argument("--quick", action="store_true", help="pinned fit only, 2 runs per case")
    args = ap.parse_args(argv)

    import numpy as np

    from lqgltr.config import load_study
    from lqgltr.fidelity.run import run_fidelity
    from lqgltr.mission import controllers_from_design, run_batch
    from lqgltr.study import design_study

    cfg = load_study(ROOT / "studies" / "remus_platoon.yaml")
    if cfg.calibration is None:
        print("the study has no calibration: section", file=sys.stderr)
        return 2
    if args.quick:
        cfg = cfg.model_copy(update={"calibration": cfg.calibration.model_copy(update={"runs": 2, "attribution_runs": 2})})
    design = design_study(cfg, margins=False)
    spec = cfg.mission
    ctl = controllers_from_design(design, leader=spec.leader_plant, follower=spec.follower_plant)
    run_batch(spec, ctl, "single", False, [np.random.SeedSequence(0)])  # load the numba cache

    rows = []
    results = {}
    variants = (("pinned", False),) if args.quick and cfg.calibration.fitted is not None else (("pinned", False), ("refit", True))
    for name, refit in variants:
        if name == "pinned" and cfg.calibration.fitted is None:
            continue
        t0, c0 = time.perf_counter(), time.process_time()
        res = run_fidelity(cfg, design, refit=refit)
        rows.append({"variant": name, "wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0,
                     "missions": res.simulated_runs})
        results[name] = res
    if "pinned" in results and "refit" in results and results["pinned"].calibration.fitted == results["refit"].calibration.fitted:
        a = {c["id"]: c["ours"] for c in results["pinned"].claims_json()}
        b = {c["id"]: c["ours"] for c in results["refit"].claims_json()}
        if a != b:
            print("pinned and refit runs disagree on the claims", file=sys.stderr)
            return 1

    n = rows[-1]["missions"]
    cases = [(sc, cur) for cur in (False, True) for sc in ("single", "multi", "multi_swap")]
    per_case = max(2, n // len(cases))
    spec_r = spec.model_copy(update={"acceptance_radius": 5.1}) if spec.acceptance_radius is None else spec
    t0 = time.perf_counter()
    for sc, cur in cases:
        run_batch(spec_r, ctl, sc, cur, list(np.random.SeedSequence(1).spawn(per_case)))
    base_wall = time.perf_counter() - t0
    rows.append({"variant": f"baseline: {per_case * len(cases)} Table 1 missions (run_batch)", "wall_s": base_wall,
                 "cpu_s": float("nan"), "missions": per_case * len(cases)})

    print(f"fidelity study of {cfg.name} ({platform.machine()}, Python {platform.python_version()}, "
          f"{os.cpu_count()} cores)")
    for r in rows:
        print(f"  {r['variant']:<48s} {r['wall_s']:7.1f} s wall  {r['cpu_s']:7.1f} s CPU  {r['missions']:5d} missions")
    last = rows[-2]
    print(f"  {last['variant']} / baseline (same number of missions): {last['wall_s'] / base_wall:.2f} ratio")
    if args.json is not None:
        args.json.write_text(json.dumps({"rows": rows}, indent=2) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
