"""Time of ``robstab`` on the REMUS leader's closed loop against random sampling, in one run.

    python benchmarks/bench_robust.py            # robstab, then ray sampling until it reaches the same bound
    python benchmarks/bench_robust.py --budget 30  # cap the sampling at 30 s
    python benchmarks/bench_robust.py --section  # the report section's analysis, both REMUS plants
    python benchmarks/bench_robust.py --section --reference  # ... and the reference path (minutes)

The loop: the leader of ``studies/remus_platoon.yaml`` under its LQG/LTR compensator at the chosen
rho, designed at 10 Hz (10 states), over the study's box of 6 Prestero coefficients
(``lqgltr.robust_study``: the uncertain ZOH plant, one or two repetitions per coefficient). Goal
(issue 21, "Speed and scale"): ``robstab`` <= 5 s on this 2-core machine.

The two methods, both named in the output:

* **robstab** (:func:`lqgltr.robstab`): mixed-mu bounds over frequency; its ``upper`` is the margin
  of a verified destabilizing point;
* **ray sampling**: random directions ``d`` in the normalized box (``|d|_inf = 1``, uniform on the
  cube's surface, seed 0), each bisected to the scale where the exact closed loop (eigenvalues of the
  evaluated LFT) first loses stability; the running minimum is a sampled margin, an upper bound like
  robstab's witness. It runs until it comes within 1 % of robstab's ``upper`` (the same bound) or the
  budget is spent.

Printed: both wall times, their ratio, the evaluations sampling needed, and the bounds reached.

``--section`` times instead what the report section "Robustness to parameter uncertainty" costs
on ``studies/remus_platoon.yaml``: :func:`lqgltr.robust_study.study_robustness` (robstab and the
multiloop worst-case disk margin of the target, plain LQG and LQG/LTR loops of the leader and the
follower, the exact checks and the rays), CPU and wall, with the AB13MD calls counted. With
``--reference`` it also runs the reference path on the same loops (``screening=False``, the
loop-at-a-time margins too, robstab of the disk-margin system again) and checks that both give
the same bounds. Measured 22 Dec 2026 (2 cores, shared): fast path 8.3 to 9.9 s CPU, 61 AB13MD
calls; reference path 67.8 s CPU, 1046 calls, same bounds (docs/robust.md, "The speed path").
BLAS threads are pinned to one (``OMP_NUM_THREADS=1`` unless set).

Before/after against another tree (issue 23: the robust margin ``lqgltr design`` prints, and the
report section's analysis), each measurement in a fresh process, the two trees interleaved::

    python benchmarks/bench_robust.py --design --against /tmp/base --repeat 3    # design's margin
    python benchmarks/bench_robust.py --section --against /tmp/base --repeat 3   # the section
    python benchmarks/bench_robust.py --design --profile                         # what remains
    python benchmarks/bench_robust.py --quick                                    # design's margin, once

``--against DIR`` runs the same measurement with ``PYTHONPATH=DIR`` (a checkout of the code before,
e.g. ``git archive 276715e | tar -x -C /tmp/base``), alternating with this tree; printed: the CPU
of :func:`lqgltr.robust_study.study_robustness` per run (min and median per tree, and their ratio;
CPU, not wall, since the machine is shared) and whether the two records (``PlantRobustness.to_dict``
of every plant, as ``design.json`` and ``results.json`` hold them) are the same bytes. ``--profile``
prints the cProfile summary of one run, grouped by where the time goes. Measured 22 Dec 2026
(2 cores shared by seven agents), against 276715e: design's margin 1.91 -> 1.41 s CPU (17 -> 13
AB13MD calls), the section 6.29 -> 4.96 s (62 -> 50), the records the same bytes
(docs/robust.md, "The same numbers for less CPU").
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse
import time
from pathlib import Path

import _repo  # noqa: F401 - first: this checkout's lqgltr on sys.path (benchmarks/_repo.py)
import numpy as np

from lqgltr.analysis.robust import robstab
from lqgltr.config import load_study
from lqgltr.robust_study import closed_loops
from lqgltr.study import design_plant
from lqgltr.uncertain.systems import USS

STUDY = Path(__file__).resolve().parent.parent / "studies" / "remus_platoon.yaml"
#: Bisection steps per ray (scale resolved to 2^-24 of the search interval).
BISECT = 24
#: Largest scale searched along a ray (normalized units).
SCALE_MAX = 16.0


def _unstable(cl: USS, names: list[str], elems: dict, d: np.ndarray, s: float) -> bool:
    vals = {k: elems[k].value(float(s * x)) for k, x in zip(names, d)}
    A = np.asarray(cl.usubs(vals).A)
    ev = np.linalg.eigvals(A)
    return bool(np.max(np.abs(ev)) >= 1.0) if cl.dt else bool(np.max(ev.real) >= 0.0)


def ray_sampling(cl: USS, target: float, budget: float, seed: int = 0) -> tuple[float, int, int, float, float]:
    """Random rays bisected to the stability boundary until the smallest scale is within 1 % of
    ``target``; returns (sampled margin, rays, evaluations, seconds, seconds to within 5 %)."""
    rng = np.random.default_rng(seed)
    elems = cl.uncertainties
    names = sorted(elems)
    best, rays, evals, t0, t5 = np.inf, 0, 0, time.perf_counter(), np.inf
    while best > 1.01 * target and time.perf_counter() - t0 < budget:
        d = rng.uniform(-1.0, 1.0, len(names))
        d[rng.integers(len(names))] = rng.choice([-1.0, 1.0])  # on the cube's surface: |d|_inf = 1
        rays += 1
        hi = min(best, SCALE_MAX)
        evals += 1
        if not _unstable(cl, names, elems, d, hi):
            continue  # stable along this ray up to the best scale so far: it cannot improve the bound
        lo = 0.0
        for _ in range(BISECT):
            mid = 0.5 * (lo + hi)
            evals += 1
            if _unstable(cl, names, elems, d, mid):
                hi = mid
            else:
                lo = mid
        best = hi
        if best <= 1.05 * target and not np.isfinite(t5):
            t5 = time.perf_counter() - t0
    return float(best), rays, evals, time.perf_counter() - t0, float(t5)


def _counting() -> list[int]:
    """Count AB13MD calls (wraps :func:`lqgltr.analysis.robust_mu._ab13md`)."""
    import lqgltr.analysis.robust_mu as rm

    calls = [0]
    inner = rm._ab13md

    def counted(M, s):
        calls[0] += 1
        return inner(M, s)

    rm._ab13md = counted
    return calls


def section(reference: bool) -> int:
    """The report section's analysis on both plants; with ``reference``, the reference path too."""
    from lqgltr.analysis.robust_disk import wcdiskmargin
    from lqgltr.robust_study import study_robustness
    from lqgltr.study import design_study

    cfg = load_study(STUDY)
    design = design_study(cfg, margins=False)
    calls = _counting()
    t0, c0 = time.perf_counter(), time.process_time()
    rob = study_robustness(design)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    print(f"section analysis (fast path), {len(rob)} plants x {len(rob[0].loops)} loops: {cpu:.2f} s CPU, "
          f"{wall:.2f} s wall, {calls[0]} AB13MD calls")
    for r in rob:
        for lp in r.loops:
            print(f"  {r.plant:9s} {lp.key:7s} margin [{lp.lower:.6g}, {lp.upper:.6g}] at {lp.critical_frequency:.4g} rad/s"
                  f"  worst disk alpha [{lp.disk_worst[0]:.6g}, {lp.disk_worst[1]:.6g}]")
    if not reference:
        return 0
    calls[0] = 0
    t0, c0 = time.perf_counter(), time.process_time()
    same = True
    for r in rob:
        pd = design.plant(r.plant)
        for lp, (key, (cl, Pl, K)) in zip(r.loops, closed_loops(pd).items()):
            rs = robstab(cl, screening=False)
            wc = getattr(wcdiskmargin(Pl, K, side=r.side, screening=False), r.side).multiloop
            same &= abs(rs.lower - lp.lower) <= 1e-8 * lp.lower and abs(wc.lower - lp.disk_worst[0]) <= 2e-6
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    print(f"reference path: {cpu:.2f} s CPU, {wall:.2f} s wall, {calls[0]} AB13MD calls; same bounds: {same}")
    return 0 if same else 1


#: The two analyses timed before/after: what ``lqgltr design`` prints, and the report's section.
KINDS = {"design": {"loops": ("ltr",), "disk": False}, "section": {}}


def measure(kind: str, out: Path | None = None) -> tuple[float, int]:
    """CPU seconds and AB13MD calls of :func:`lqgltr.robust_study.study_robustness` of the paper's
    study as ``lqgltr design`` (``kind="design"``) or the report (``"section"``) runs it, in this
    process (the first call after the design, as the commands make it); the record of every plant
    (JSON, floats as ``repr``) is written to ``out``."""
    import json

    from lqgltr.robust_study import study_robustness
    from lqgltr.study import design_study

    design = design_study(load_study(STUDY))
    calls = _counting()
    c0 = time.process_time()
    rob = study_robustness(design, **KINDS[kind])
    cpu = time.process_time() - c0
    if out is not None:
        out.write_text(json.dumps([r.to_dict() for r in rob], indent=1))
    return cpu, calls[0]


def _child(kind: str, tree: Path, out: Path) -> tuple[float, int]:
    """:func:`measure` in a fresh process with ``PYTHONPATH=tree``."""
    import subprocess
    import sys

    env = {**os.environ, "PYTHONPATH": str(tree)}
    res = subprocess.run([sys.executable, __file__, "--measure", kind, "--json-out", str(out)], env=env,
                         cwd=STUDY.parent.parent, capture_output=True, text=True, check=True)
    cpu, calls = res.stdout.split()[-2:]
    return float(cpu), int(calls)


def against(kind: str, base: Path, repeat: int) -> int:
    """:func:`measure` of this tree and of ``base``, interleaved, ``repeat`` times each."""
    import statistics
    import tempfile

    here = Path(__file__).resolve().parent.parent
    runs: dict[str, list[float]] = {"base": [], "this": []}
    calls: dict[str, int] = {}
    with tempfile.TemporaryDirectory() as tmp:
        outs = {"base": Path(tmp) / "base.json", "this": Path(tmp) / "this.json"}
        for i in range(repeat):
            for name, tree in (("base", base), ("this", here)):
                cpu, calls[name] = _child(kind, tree, outs[name])
                runs[name].append(cpu)
                print(f"  run {i + 1} {name:4s} {cpu:6.3f} s CPU, {calls[name]} AB13MD calls")
        same = outs["base"].read_bytes() == outs["this"].read_bytes()
    lo = {k: min(v) for k, v in runs.items()}
    med = {k: statistics.median(v) for k, v in runs.items()}
    print(f"{kind}: base {lo['base']:.3f} s CPU (median {med['base']:.3f}), this tree {lo['this']:.3f} s "
          f"(median {med['this']:.3f}): {lo['base'] / lo['this']:.2f}x less CPU; AB13MD calls "
          f"{calls['base']} -> {calls['this']}; records {'the same bytes' if same else 'DIFFER'}")
    return 0 if same else 1


#: Where the time of a profile goes: (label, function names of the group's entry points).
GROUPS = (("AB13MD (slycot)", ("ab13md",)),
          ("eigenvalue sweep (worst_direction)", ("worst_direction",)),
          ("worst-case disk search (_search)", ("_search",)),
          ("worst-case disk bisection (_alpha_bound)", ("_alpha_bound",)),
          ("uncertain plant and loops (LFT arithmetic)", ("_design_plant", "closed_loops")),
          ("complex-mu bounds (cheap_upper)", ("cheap_upper",)),
          ("exact checks and rays", ("_boundary", "_ray")))


def profile(kind: str) -> int:
    """cProfile of one :func:`measure`, grouped by :data:`GROUPS` (cumulative; groups may nest)."""
    import cProfile
    import pstats

    pr = cProfile.Profile()
    pr.enable()
    measure(kind)
    pr.disable()
    st = pstats.Stats(pr)
    total = max(ct for (_, _, fn), (_, _, _, ct, _) in st.stats.items() if fn == "study_robustness")
    print(f"profile of {kind} (under cProfile: {total:.2f} s in study_robustness)")
    for label, names in GROUPS:
        ct = sum(v[3] for (_, _, fn), v in st.stats.items() if fn in names)
        print(f"  {label:45s} {ct:6.2f} s  {100 * ct / total:5.1f} %")
    st.sort_stats("tottime").print_stats(12)
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=float, default=120.0, help="seconds of sampling at most (default 120)")
    ap.add_argument("--section", action="store_true", help="time the report section's analysis (both plants)")
    ap.add_argument("--reference", action="store_true", help="with --section: also the reference path")
    ap.add_argument("--design", action="store_true", help="time the robust margin lqgltr design prints")
    ap.add_argument("--against", type=Path, help="with --design/--section: interleave with this tree (PYTHONPATH)")
    ap.add_argument("--repeat", type=int, default=3, help="with --against: runs per tree (default 3)")
    ap.add_argument("--profile", action="store_true", help="with --design/--section: where the time goes")
    ap.add_argument("--quick", action="store_true", help="the robust margin of lqgltr design, once")
    ap.add_argument("--measure", choices=sorted(KINDS), help=argparse.SUPPRESS)
    ap.add_argument("--json-out", type=Path, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.measure:
        cpu, calls = measure(args.measure, args.json_out)
        print(f"{cpu:.6f} {calls}")
        return 0
    kind = "section" if args.section else "design" if (args.design or args.quick) else None
    if kind and args.against:
        return against(kind, args.against.resolve(), max(1, args.repeat))
    if kind and args.profile:
        return profile(kind)
    if args.quick or args.design:
        cpu, calls = measure("design")
        print(f"robust margin of lqgltr design (both plants, LQG/LTR loop): {cpu:.2f} s CPU, {calls} AB13MD calls")
        return 0
    if args.section:
        return section(args.reference)
    cfg = load_study(STUDY)
    pd = design_plant(cfg.plant("leader"), 0, margins=False)
    cl = closed_loops(pd)["ltr"][0]
    reps = ", ".join(f"{k} {r}x" for k, r in cl.lft[1])
    print(f"loop: leader LQG/LTR at rho = {pd.choice.rho:.4g}, {cl.nstates} states, dt = {cl.dt} s; "
          f"{len(cl.uncertainties)} coefficients ({reps})")
    t0, c0 = time.perf_counter(), time.process_time()
    rs = robstab(cl)
    t_rob, c_rob = time.perf_counter() - t0, time.process_time() - c0
    print(f"robstab:      {t_rob:7.2f} s ({c_rob:.2f} s CPU)   margin in [{rs.lower:.4f}, {rs.upper:.4f}] at {rs.critical_frequency:.4g} rad/s, "
          f"verified {rs.verified}   (goal <= 5 s: {'met' if t_rob <= 5.0 else 'MISSED'})")
    c0 = time.process_time()
    best, rays, evals, t_smp, t5 = ray_sampling(cl, float(rs.upper), args.budget)
    c_smp = time.process_time() - c0
    reached = best <= 1.01 * float(rs.upper)
    print(f"ray sampling: {t_smp:7.2f} s ({c_smp:.2f} s CPU)   sampled margin {best:.4f} after {rays} rays, {evals} evaluations "
          f"({'reached' if reached else 'did NOT reach'} robstab's {rs.upper:.4f} within 1 %; within 5 % after "
          f"{t5:.2f} s)")
    print(f"ratio sampling / robstab: {t_smp / t_rob:.1f} wall, {c_smp / c_rob:.1f} CPU"
          f"{'' if reached else ' (a lower bound: the budget was spent)'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
