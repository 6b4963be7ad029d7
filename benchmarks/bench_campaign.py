"""Campaign throughput: missions per second, one process vs 2 local workers vs a 2-worker Dask
LocalCluster, on the paper's study (``studies/remus_platoon.yaml``).

Goals: Table 1 x 100 seeds = 600 missions in about a minute on 2 cores (issue 6); in <= 3 s
warm in a single process (issue 14). The single process runs the chunks on one thread per CPU
(``NUMBA_NUM_THREADS``), each batch's kernel on its thread (the kernel releases the GIL).

    python benchmarks/bench_campaign.py [--runs N] [--chunk-size C] [--no-dask] [--single-process] [--json PATH]
    python benchmarks/bench_campaign.py --quick     # = --runs 10 --single-process
    python benchmarks/bench_campaign.py --single-process --baseline DIR [--repeat K]
    python benchmarks/bench_campaign.py --default [--runs N] [--repeat K]   # the sweep's default path

``--default`` checks that ``lqgltr sweep``'s default (``campaign.workers`` unset:
:func:`lqgltr.campaign.execute.default_workers`, threads in this process on fewer than 4 cores) is
the fastest local path: it runs the campaign with the default, with 2 local processes and with 1
process (``workers: 1``), each in a fresh interpreter, alternately, and prints wall time and the
CPU time of the whole process tree (``getrusage(RUSAGE_CHILDREN)``: the workers and the
forkserver included, the interpreter's imports too — the same for every variant).

Every row gives wall **and CPU** time (all threads of this process: what a quiet machine waits
for, divided by the cores kept busy) and the load average. ``--baseline DIR`` times the
1-process campaign of the source tree ``DIR`` (e.g. ``git worktree add /tmp/base 970a478`` and
``python setup.py build_ext --inplace`` there) against this tree's, in fresh processes run
alternately (A B A B ..., ``--repeat`` pairs), checks that both give the same per-run numbers
(a digest of every Table 1 array), and prints the medians and the ratios baseline / this tree.

The design is computed once and not timed. Each variant runs the six Table 1 cases with ``N``
runs each into a fresh temporary directory (no resume), and its wall time includes starting its
workers (process pool or LocalCluster) — what a user waits for. The first in-process batch is run
before timing so the kernel is loaded (numba's cache, when the compiled kernel is not built). The three variants must give identical
per-run numbers (checked).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _repo import ROOT


def _load() -> str:
    """The 1-minute load average (``/proc/loadavg``), or "?"."""
    try:
        return Path("/proc/loadavg").read_text().split()[0]
    except OSError:
        return "?"


def _digest(table1: dict) -> str:
    """sha256 over every Table 1 array (bytes, dtype, shape), cases and metrics in sorted order."""
    h = hashlib.sha256()
    for k in sorted(table1, key=str):
        for m in sorted(table1[k]):
            a = np.ascontiguousarray(table1[k][m])
            h.update(f"{k}|{m}|{a.dtype}|{a.shape}".encode())
            h.update(a.tobytes())
    return h.hexdigest()


def _child(tree: Path, runs: int, chunk: int, seed: int) -> dict:
    """One 1-process campaign of the lqgltr in ``tree``, in a fresh process (``--child``)."""
    env = {**os.environ, "PYTHONPATH": str(tree), "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
           "MKL_NUM_THREADS": "1"}
    cmd = [sys.executable, str(Path(__file__).resolve()), "--child", "--runs", str(runs), "--chunk-size", str(chunk),
           "--seed", str(seed)]
    res = subprocess.run(cmd, env=env, cwd=str(tree), capture_output=True, text=True, check=False)
    if res.returncode != 0:
        raise SystemExit(f"baseline run in {tree} failed:\n{res.stderr[-2000:]}")
    return json.loads(res.stdout.strip().splitlines()[-1])


def _compare(args: argparse.Namespace) -> int:
    """``--baseline``: alternate fresh-process campaigns of the baseline tree and this one."""
    base = args.baseline.resolve()
    if not (base / "lqgltr" / "__init__.py").is_file():
        raise SystemExit(f"--baseline: {base} is not an lqgltr source tree")
    got: dict[str, list[dict]] = {"baseline": [], "this tree": []}
    for _ in range(args.repeat):
        for label, tree in (("baseline", base), ("this tree", ROOT)):
            r = _child(tree, args.runs, args.chunk_size, args.seed)
            got[label].append(r)
            print(f"  {label:10s} wall {r['wall_s']:6.2f} s  CPU {r['cpu_s']:6.2f} s  load {r['load_before']} -> "
                  f"{r['load_after']}  ({tree})", flush=True)
    digests = {r["digest"] for rs in got.values() for r in rs}
    if len(digests) != 1:
        raise SystemExit("the baseline and this tree give different per-run numbers")
    n = args.runs * 6
    med = {k: (statistics.median(r["wall_s"] for r in v), statistics.median(r["cpu_s"] for r in v)) for k, v in got.items()}
    print(f"Campaign, Table 1 x {args.runs} runs = {n} missions, 1 process, chunk {args.chunk_size}, "
          f"{os.cpu_count()} CPUs, median of {args.repeat} alternating pairs; identical per-run numbers")
    print(f"{'tree':12s} {'wall [s]':>9s} {'CPU [s]':>9s} {'CPU/wall':>9s}")
    for k, (w, c) in med.items():
        print(f"{k:12s} {w:9.2f} {c:9.2f} {c / w:9.2f}")
    (wb, cb), (wt, ct) = med["baseline"], med["this tree"]
    print(f"ratio baseline / this tree: {wb / wt:.2f}x wall, {cb / ct:.2f}x CPU")
    print(f"600 missions in 1 process: {600 / n * wt:.1f} s wall, {600 / n * ct:.1f} s CPU (goal <= 3 s warm, issue 14)")
    return 0


def _tree_run(variant: str, runs: int, chunk: int, seed: int) -> dict:
    """One campaign variant in a fresh interpreter; wall and whole-tree CPU seen from here."""
    import resource

    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    cmd = [sys.executable, str(Path(__file__).resolve()), "--child-variant", variant, "--runs", str(runs),
           "--chunk-size", str(chunk), "--seed", str(seed)]
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    res = subprocess.run(cmd, env=env, cwd=str(ROOT), capture_output=True, text=True, check=False)
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if res.returncode != 0:
        raise SystemExit(f"variant {variant} failed:\n{res.stderr[-2000:]}")
    out = json.loads(res.stdout.strip().splitlines()[-1])
    out["tree_cpu_s"] = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return out


def _default_path(args: argparse.Namespace) -> int:
    """``--default``: the default workers against 2 processes and 1 process, fresh interpreters."""
    from lqgltr.campaign.execute import default_workers

    variants = ("default", "2 processes", "1 process")
    got: dict[str, list[dict]] = {v: [] for v in variants}
    for _ in range(args.repeat):
        for v in variants:
            got[v].append(_tree_run(v, args.runs, args.chunk_size, args.seed))
    if len({r["digest"] for rs in got.values() for r in rs}) != 1:
        raise SystemExit("the variants give different per-run numbers")
    n = args.runs * 6
    print(f"Campaign default path: Table 1 x {args.runs} runs = {n} missions, chunk {args.chunk_size}, "
          f"{os.cpu_count()} CPUs (default_workers() = {default_workers()}), median of {args.repeat} rounds, "
          f"load {_load()}; identical per-run numbers")
    print(f"{'variant':14s} {'campaign wall [s]':>18s} {'process-tree CPU [s]':>21s}")
    med = {}
    for v, rs in got.items():
        med[v] = (statistics.median(r["wall_s"] for r in rs), statistics.median(r["tree_cpu_s"] for r in rs))
        print(f"{v:14s} {med[v][0]:18.2f} {med[v][1]:21.2f}")
    print(f"ratio 2 processes / default: {med['2 processes'][0] / med['default'][0]:.2f}x wall, "
          f"{med['2 processes'][1] / med['default'][1]:.2f}x CPU (> 1: the default is faster)")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=100, help="Monte Carlo runs per Table 1 case (default 100)")
    ap.add_argument("--chunk-size", type=int, default=25, help="runs per task (default 25)")
    ap.add_argument("--seed", type=int, default=2004)
    ap.add_argument("--no-dask", action="store_true", help="skip the LocalCluster variant")
    ap.add_argument("--single-process", action="store_true", help="only the 1-process variant (the issue-14 goal)")
    ap.add_argument("--json", type=Path, default=None, help="also write the numbers as JSON here")
    ap.add_argument("--quick", action="store_true", help="--runs 10 --single-process")
    ap.add_argument("--baseline", type=Path, default=None,
                    help="source tree to compare with (1-process campaign, alternating fresh processes)")
    ap.add_argument("--repeat", type=int, default=3, help="with --baseline: alternating pairs (default 3)")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--child-variant", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--default", action="store_true",
                    help="the sweep's default workers vs 2 processes vs 1 process, whole-tree CPU")
    args = ap.parse_args(argv)
    if args.default:
        return _default_path(args)
    if args.quick:
        args.runs, args.single_process = 10, True
    if args.runs < 2:
        ap.error("--runs: must be >= 2")
    if args.repeat < 1:
        ap.error("--repeat: must be >= 1")
    if args.baseline is not None:
        return _compare(args)

    from lqgltr.campaign import CampaignSpec, monte_carlo
    from lqgltr.config import load_study
    from lqgltr.mission import controllers_from_design, run_batch
    from lqgltr.study import design_study

    cfg = load_study(ROOT / "studies" / "remus_platoon.yaml")
    design = design_study(cfg, margins=False)
    spec = cfg.mission
    ctl = controllers_from_design(design, leader=spec.leader_plant, follower=spec.follower_plant)
    run_batch(spec, ctl, "single", False, [np.random.SeedSequence(0)])  # load the numba cache

    camp = CampaignSpec(runs=args.runs, seed=args.seed, chunk_size=args.chunk_size, workers=2)
    n_missions = args.runs * len(camp.cases)
    if args.child_variant is not None:  # one campaign of a ``--default`` variant, JSON on the last line
        workers = {"default": None, "2 processes": 2, "1 process": 1}[args.child_variant]
        with tempfile.TemporaryDirectory(prefix="bench_campaign-") as tmp:
            t0 = time.perf_counter()
            res = monte_carlo(spec, ctl, camp.model_copy(update={"workers": workers}), out_dir=Path(tmp) / "c",
                              progress=False)
            wall = time.perf_counter() - t0
        # stop and reap the forkserver, which reaped the workers: their CPU time then reaches
        # this process's RUSAGE_CHILDREN, and ours the parent's (an orphaned server's would not)
        import multiprocessing.forkserver as mpf

        stop = getattr(getattr(mpf, "_forkserver", None), "_stop", None)
        if stop is not None:
            stop()
        print(json.dumps({"wall_s": wall, "digest": _digest(res.table1)}))
        return 0
    if args.child:  # one timed 1-process campaign, as JSON on the last line (``--baseline``)
        with tempfile.TemporaryDirectory(prefix="bench_campaign-") as tmp:
            load0, c0, t0 = _load(), time.process_time(), time.perf_counter()
            res = monte_carlo(spec, ctl, camp, out_dir=Path(tmp) / "c", progress=False, workers=1)
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        print(json.dumps({"wall_s": wall, "cpu_s": cpu, "load_before": load0, "load_after": _load(),
                          "digest": _digest(res.table1)}))
        return 0
    variants = [("1 process", {"workers": 1})]
    if not args.single_process:
        variants.append(("2 local processes", {"workers": 2}))
    if not args.no_dask and not args.single_process:
        variants.append(("Dask LocalCluster, 2 workers", {"workers": 2, "scheduler": "local"}))
    rows = []
    ref = None
    for name, kw in variants:
        with tempfile.TemporaryDirectory(prefix="bench_campaign-") as tmp:
            load0, c0, t0 = _load(), time.process_time(), time.perf_counter()
            res = monte_carlo(spec, ctl, camp, out_dir=Path(tmp) / "c", progress=False, timeout=3600, **kw)
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        if ref is None:
            ref = res
        else:
            for k in ref.table1:
                for m, arr in ref.table1[k].items():
                    np.testing.assert_array_equal(arr, res.table1[k][m], err_msg=f"{name}: {k} {m}")
        rows.append({"variant": name, "wall_s": wall, "cpu_s": cpu, "missions": n_missions,
                     "missions_per_s": n_missions / wall, "load": f"{load0} -> {_load()}"})
    base = rows[0]["missions_per_s"]
    for r in rows:
        r["speedup_vs_1_process"] = r["missions_per_s"] / base

    print(f"Campaign throughput: Table 1 x {args.runs} runs = {n_missions} missions, chunk {args.chunk_size}, "
          f"{os.cpu_count()} CPUs, Python {platform.python_version()}")
    print("(CPU: the threads of this process; the worker processes of the other variants are not counted)")
    print(f"{'variant':32s} {'wall [s]':>9s} {'CPU [s]':>8s} {'missions/s':>11s} {'speed-up':>9s}  load")
    for r in rows:
        print(f"{r['variant']:32s} {r['wall_s']:9.1f} {r['cpu_s']:8.1f} {r['missions_per_s']:11.2f} "
              f"{r['speedup_vs_1_process']:8.2f}x  {r['load']}")
    best = min(rows, key=lambda r: r["wall_s"])
    per600 = 600 / best["missions_per_s"]
    print(f"fastest: {best['variant']}; Table 1 x 100 seeds (600 missions) would take {per600:.1f} s "
          f"(goals: about 60 s on 2 cores; <= 3 s warm in 1 process: {600 / rows[0]['missions_per_s']:.1f} s)")
    if args.json is not None:
        args.json.write_text(json.dumps({"runs": args.runs, "chunk_size": args.chunk_size, "cpus": os.cpu_count(),
                                         "rows": rows}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
