"""Run every benchmark script in ``benchmarks/`` and collect their ratio lines in one table.

Run as ``python benchmarks/run_all.py [--quick] [--budget 120]`` from the repository root.

Each ``benchmarks/bench_*.py`` runs in its own process (one BLAS thread, as the scripts set it),
with ``--quick`` when given, one after the other (the machine's cores are the benchmarks', not
shared between them). From its output every line that states a ratio or a speed-up (``ratio``,
``speed-up``, ``×`` or a number followed by ``x``) or a wall time headline (``end to end``,
``warm``, ``cold``, ``goal (issue``) is collected; the table at the end lists them per script with the script's wall time
and exit status.

The exit status is 1 when a script fails (including a script without a ``--quick`` mode when
``--quick`` is asked: that is a defect of the script, not skipped silently) or when the whole run
exceeds ``--budget`` seconds (default 120, the issue-14 target for ``--quick``).
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import time
from pathlib import Path

from _repo import ROOT

HERE = Path(__file__).resolve().parent

#: Lines of a benchmark's output that carry its result.
RESULT_LINE = re.compile(r"ratio|speed-up|speedup|×|\b\d+(\.\d+)?x\b|end to end|warm|cold|goal \(issue", re.IGNORECASE)


def scripts() -> list[Path]:
    """The benchmark scripts, in name order (this runner excluded)."""
    return sorted(p for p in HERE.glob("bench_*.py") if p.is_file())


def run_one(script: Path, *, quick: bool, timeout: float) -> dict[str, object]:
    """Run one script; return its status, wall time and result lines."""
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), env.get("PYTHONPATH", "")) if p)
    cmd = [sys.executable, str(script)] + (["--quick"] if quick else [])
    t0 = time.perf_counter()
    try:
        r = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=max(timeout, 1.0),
                           check=False)
        status = "ok" if r.returncode == 0 else f"exit {r.returncode}"
        out, err = r.stdout, r.stderr
    except subprocess.TimeoutExpired as exc:
        status = f"timeout after {timeout:.0f} s"
        out = exc.stdout.decode() if isinstance(exc.stdout, bytes) else (exc.stdout or "")
        err = ""
    wall = time.perf_counter() - t0
    if status != "ok" and "unrecognized arguments: --quick" in err:
        status = "no --quick mode"
    lines = [ln.strip() for ln in out.splitlines() if RESULT_LINE.search(ln)]
    if status != "ok" and err.strip():
        lines.append("stderr: " + err.strip().splitlines()[-1])
    return {"script": script.name, "status": status, "wall_s": wall, "lines": lines}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="run every script in its quick mode")
    ap.add_argument("--budget", type=float, default=120.0, help="total wall-time budget [s] (default 120)")
    args = ap.parse_args(argv)
    if not args.budget > 0:
        ap.error("--budget: must be positive")
    found = scripts()
    if not found:
        print("no benchmarks/bench_*.py found", file=sys.stderr)
        return 1
    t0 = time.perf_counter()
    results = []
    for s in found:
        left = args.budget - (time.perf_counter() - t0)
        if left <= 0:
            results.append({"script": s.name, "status": "not run (budget spent)", "wall_s": 0.0, "lines": []})
            continue
        print(f"running {s.name}{' --quick' if args.quick else ''} ...", file=sys.stderr, flush=True)
        results.append(run_one(s, quick=args.quick, timeout=left))
    total = time.perf_counter() - t0
    print(f"{'script':<22s} {'status':<24s} {'wall [s]':>8s}  result")
    for r in results:
        lines = r["lines"] or ["(no ratio line)"]
        print(f"{r['script']:<22s} {r['status']:<24s} {r['wall_s']:8.1f}  {lines[0]}")
        for ln in lines[1:]:
            print(f"{'':<22s} {'':<24s} {'':>8s}  {ln}")
    over = total > args.budget
    print(f"total {total:.1f} s (budget {args.budget:.0f} s{', EXCEEDED' if over else ''})")
    return 1 if over or any(r["status"] != "ok" for r in results) else 0


if __name__ == "__main__":
    raise SystemExit(main())
