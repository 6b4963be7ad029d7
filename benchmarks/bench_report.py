"""Benchmark: wall time of ``lqgltr report`` on the paper's study, warm, and where it goes.

Run as ``python benchmarks/bench_report.py [--quick] [--study studies/remus_platoon.yaml]``.

* **warm end to end** (skipped with ``--quick``) — the command a user types, ``lqgltr report
  STUDY --out DIR``, in a fresh process with the numba cache warm, the campaign of the committed
  report copied beside it (so the report shows its intervals and sweeps, as the committed one
  does). Target (issue 14): **<= 8 s**. Includes the imports.
* **imports** — a fresh process importing what ``lqgltr report`` imports (config, study, mission,
  report, WeasyPrint).
* **split, in one process** — :func:`lqgltr.study.design_study`, the twelve missions
  (:func:`lqgltr.mission.run_table1_both`: six on the study plant, six on the other), the sections'
  background numerics (:func:`lqgltr.report.sections.background_parts`: the robustness analysis of
  each plant with its worst-case mission, the margin-vs-ρ data of each plant, the design variants;
  ``lqgltr report`` computes each part in a forked process of its own right after the design,
  beside the missions and the rest of the context), the rest of the report context, and the figure
  step (:class:`lqgltr.report.figure_step.FigureStep`: every figure drawn and serialized to SVG and
  PNG in worker processes, while this process lays the PDF out with WeasyPrint, as ``lqgltr
  report`` does), the HTML; wall and CPU time of each (CPU of this process and its finished
  children, the figure workers; the CPU time is what to compare on a shared machine). The
  baseline measured in the same run, interleaved: the figures drawn first, then the PDF (the order
  before issue 14's change); and the PDF and the figure step alone. From the split: the report's
  critical path (design, then the longest of the background parts and the missions with the rest
  of the context, then the overlapped figures and PDF, then the HTML) and the wall it bounds on
  this machine's cores (the larger of the critical path and the CPU sum divided by the cores);
* ``--baseline TREE`` (without ``--quick``): the end-to-end run of another source tree (e.g. an
  export of main) interleaved with this one's, ``--repeat`` times each, process-tree CPU and wall;
* the size and path count of every SVG figure (what WeasyPrint has to draw).

The headline line is ``ratio target / warm end to end`` (>= 1 meets the 8 s target). Times are
wall-clock on whatever the machine is doing; compare runs made at one time on one machine.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import _repo  # noqa: F401 - first: this checkout's lqgltr on sys.path (benchmarks/_repo.py)

ROOT = Path(__file__).resolve().parents[1]
#: Issue 14: ``lqgltr report`` of the paper's study, warm.
TARGET_S = 8.0

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def _cpu() -> float:
    """CPU time of this process and of its finished children (the figure step's worker processes)."""
    ch = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + ch.ru_utime + ch.ru_stime


def _cpu_timed(fn):
    c0 = _cpu()
    wall, out = _timed(fn)
    return wall, _cpu() - c0, out


def _env(root: Path = ROOT) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(root), env.get("PYTHONPATH", "")) if p)
    return env


def _end_to_end(study: Path, tmp: Path, root: Path = ROOT) -> tuple[float, float]:
    """One ``lqgltr report`` of ``study`` with the code of ``root`` (fresh process): wall and
    process-tree CPU. The output directory has the same path for every tree (it is printed in
    the report)."""
    out = tmp / "e2e"
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir()
    camp = ROOT / "reports" / study.stem / "campaign"
    if camp.is_dir():
        shutil.copytree(camp, out / "campaign")
    fid = ROOT / "reports" / study.stem / "fidelity"
    if fid.is_dir():
        shutil.copytree(fid, out / "fidelity")
    cmd = [sys.executable, "-m", "lqgltr.cli", "report", str(study), "--out", str(out)]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, cwd=root, env=_env(root), check=True, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def _imports() -> float:
    code = ("import lqgltr.cli, lqgltr.config, lqgltr.study, lqgltr.mission, lqgltr.report.build, "
            "lqgltr.report.mission_view, weasyprint, matplotlib.figure")
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=_env(), check=True)
    return time.perf_counter() - t0


def _figures_and_pdf(B, ctx, specs, stage: Path, *, overlap: bool) -> tuple[float, float, float, dict]:
    """The figure step and the PDF as ``lqgltr report`` runs them (``overlap``: the PDF laid out in
    this process while the workers draw) or one after the other (all figures drawn, then the PDF:
    the order before issue 14's change). Returns wall, CPU (with the workers), CPU of this
    process alone, and the drawn figures."""
    from lqgltr.report import pdf as P
    from lqgltr.report import render as R
    from lqgltr.report.figure_step import FigureStep

    w0, c0, p0 = time.perf_counter(), _cpu(), time.process_time()
    with FigureStep(specs, png=True, beside=overlap) as step:
        linked = R.render_html(B._linked(ctx, specs))
        if overlap and step.in_workers:
            P.write_pdf(linked, stage / "report.pdf", base_url=stage, pending=step.pending())
            figs = step.result()
        else:
            figs = step.result(share=False)  # the workers alone, as before
            P.write_pdf(linked, stage / "report.pdf", base_url=stage, images=step.png_images())
    return time.perf_counter() - w0, _cpu() - c0, time.process_time() - p0, figs


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--study", type=Path, default=ROOT / "studies" / "remus_platoon.yaml")
    ap.add_argument("--quick", action="store_true", help="only the in-process split (no fresh-process runs)")
    ap.add_argument("--baseline", type=Path, default=None,
                    help="another source tree whose end-to-end run is interleaved with this one's")
    ap.add_argument("--repeat", type=int, default=1, help="end-to-end runs of each tree (with --baseline)")
    args = ap.parse_args(argv)
    if not args.study.is_file():
        ap.error(f"--study: {args.study} is not a file")
    if args.baseline is not None and (args.quick or not (args.baseline / "lqgltr").is_dir()):
        ap.error("--baseline: needs a source tree with an lqgltr/ package, and no --quick")
    if args.repeat < 1:
        ap.error(f"--repeat: expected a positive integer, got {args.repeat}")

    from lqgltr._blas import pinned_blas
    from lqgltr.config import load_study
    from lqgltr.mission import controllers_from_design, run_table1_both
    from lqgltr.report import build as B
    from lqgltr.report import inputs as I
    from lqgltr.report import pdf as P
    from lqgltr.report import render as R
    from lqgltr.report.config import ReportSpec
    from lqgltr.report.sections import background_parts
    from lqgltr.study import design_study

    rows: list[tuple[str, float, float]] = []
    with tempfile.TemporaryDirectory() as tmpd:
        tmp = Path(tmpd)
        e2e = None if args.quick else _end_to_end(args.study, tmp)
        pairs: list[tuple[tuple[float, float], tuple[float, float]]] = []
        for _ in range(args.repeat if args.baseline is not None else 0):
            pairs.append((_end_to_end(args.study, tmp, args.baseline), _end_to_end(args.study, tmp)))
        t_imp = None if args.quick else _imports()
        report_dir = ROOT / "reports" / args.study.stem
        with pinned_blas():
            cfg = load_study(args.study)
            t_design, c_design, design = _cpu_timed(lambda: design_study(cfg))
            spec = cfg.mission
            ctl = controllers_from_design(design, leader=spec.leader_plant, follower=spec.follower_plant)
            t_sim, c_sim, both = _cpu_timed(lambda: run_table1_both(spec, ctl, cfg.seed))
            # the background numerics, each part here in turn (lqgltr report forks one process per part)
            done: dict[str, list] = {}
            parts_timed: list[tuple[str, float, float]] = []
            for key, parts in background_parts(None, cfg, design).items():
                done[key] = []
                for i, part in enumerate(parts):
                    w, c, value = _cpu_timed(part)
                    done[key].append(value)
                    parts_timed.append((f"{key} [{i}]", w, c))
            camp = I.load_campaign(None, cfg, report_dir / "campaign")
            fid = I.load_fidelity(None, report_dir)  # as the end-to-end run: the committed fidelity/ beside it
            rspec = cfg.report or ReportSpec()
            ready = {key: (lambda v=v: v) for key, v in done.items()}
            t_ctx, c_ctx, (ctx, _, specs) = _cpu_timed(lambda: B._context(
                cfg, design, both.study, camp, rspec=rspec, template_dir=None, config_path=args.study,
                counterpart=both.counterpart, fidelity=fid, background=ready))
            stage = tmp / "stage"
            stage.mkdir()
            # the baseline of this run: figures first, then the PDF (as before issue 14's change),
            # interleaved with the overlapped order that lqgltr report runs
            runs: dict[bool, list[tuple[float, float, float]]] = {False: [], True: []}
            for _ in range(1 if args.quick else 2):
                for overlap in (False, True):
                    w, c, c_main, figs = _figures_and_pdf(B, ctx, specs, stage, overlap=overlap)
                    runs[overlap].append((w, c, c_main))
            ctx["figures"] = figs
            t_html, c_html, _ = _cpu_timed(lambda: R.render_html(ctx))
            t_pdf_alone, c_pdf_alone, _ = _cpu_timed(lambda: P.write_pdf(
                R.render_html(B._linked(ctx, specs)), stage / "alone.pdf", base_url=stage,
                images={P.figure_url(k): f["_png"] for k, f in figs.items()}))
            svgs = {fid: f["_svg_file"] for fid, f in figs.items()}
    med = {k: sorted(v)[len(v) // 2] for k, v in runs.items()}
    (w_ser, c_ser, _), (w_ovl, c_ovl, c_ovl_main) = med[False], med[True]
    c_fig = c_ser - c_pdf_alone
    rows += [("design_study", t_design, c_design), ("twelve missions (run_table1_both)", t_sim, c_sim)]
    rows += [(f"background: {name} (*)", w, c) for name, w, c in parts_timed]
    rows += [("context: the rest (tables, text)", t_ctx, c_ctx),
             ("figures + PDF, overlapped", w_ovl, c_ovl),
             ("HTML", t_html, c_html)]
    split = sum(t for _, t, _ in rows)
    split_cpu = sum(c for _, _, c in rows)
    longest = max((c for _, _, c in parts_timed), default=0.0)
    path = c_design + max(longest, c_sim + c_ctx) + max(c_ovl_main, c_ovl - c_ovl_main) + c_html
    cores = os.cpu_count() or 1
    print(f"lqgltr report benchmark — {args.study.name}, python {platform.python_version()}, {platform.machine()}, "
          f"{cores} cores, load average {os.getloadavg()[0]:.1f}")
    print(f"  {'':<36s} {'wall':>9s} {'CPU':>9s}  {'CPU share':>9s}")
    for name, t, c in rows:
        print(f"  {name:<36s} {t:7.2f} s {c:7.2f} s  {100 * c / split_cpu:7.1f} %")
    print(f"  {'sum of the split (in one process)':<36s} {split:7.2f} s {split_cpu:7.2f} s")
    print(f"    of the overlapped step: PDF (WeasyPrint, this process) {c_ovl_main:.2f} s CPU, "
          f"figures (workers) {c_ovl - c_ovl_main:.2f} s CPU")
    print(f"    alone: PDF {t_pdf_alone:.2f} s wall {c_pdf_alone:.2f} s CPU; figure step (SVG + PNG) {c_fig:.2f} s CPU")
    print(f"  baseline in this run, figures then PDF: {w_ser:.2f} s wall {c_ser:.2f} s CPU; "
          f"ratio baseline / overlapped: {w_ser / w_ovl:.2f} wall, {c_ser / c_ovl:.2f} CPU")
    print(f"  critical path of lqgltr report (CPU times of the split, no imports): {path:.2f} s; the wall it bounds on "
          f"{cores} cores: >= {max(path, split_cpu / cores):.2f} s")
    if t_imp is not None:
        print(f"  {'imports (fresh process)':<36s} {t_imp:7.2f} s")
    print("  (*) here in this process, one part after the other; lqgltr report computes each part in a forked "
          "process of its own beside the missions and the rest of the context")
    total_kb = sum(len(s.encode()) for s in svgs.values()) / 1024
    paths = sum(len(re.findall(r"<path\b", s)) for s in svgs.values())
    print(f"  SVG figures: {len(svgs)}, {total_kb:.0f} KiB, {paths} <path> elements; largest: "
          + ", ".join(f"{k} {len(v.encode()) / 1024:.0f} KiB" for k, v in
                      sorted(svgs.items(), key=lambda kv: -len(kv[1]))[:3]))
    for i, ((bw, bc), (nw, nc)) in enumerate(pairs):
        print(f"interleaved end to end {i + 1}: baseline {args.baseline} {bw:.2f} s wall {bc:.2f} s CPU; this tree "
              f"{nw:.2f} s wall {nc:.2f} s CPU; CPU ratio baseline / this {bc / nc:.2f}")
    if e2e is not None:
        wall, cpu = e2e
        print(f"warm end to end (lqgltr report, fresh process): {wall:.2f} s wall, {cpu:.2f} s CPU; "
              f"ratio target / warm end to end: {TARGET_S / wall:.2f} wall, {TARGET_S / cpu:.2f} CPU "
              f"(target {TARGET_S:g} s)")
    else:
        print(f"ratio target / split (quick, no imports): {TARGET_S / split:.2f} wall, {TARGET_S / split_cpu:.2f} CPU "
              f"(target {TARGET_S:g} s warm end to end)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
