"""Warm ``lqgltr simulate`` / ``design`` / ``report`` of the paper's study: wall and CPU time (issue 23's goals).

    python benchmarks/bench_commands.py [--quick] [--repeat K] [--baseline DIR] [--commands simulate,design,report]

Each command runs as ``python -m lqgltr.cli CMD studies/remus_platoon.yaml --out TMP`` in a fresh
interpreter; for ``report``, ``TMP`` first gets the committed report's ``campaign/`` and
``fidelity/`` (as ``reports/remus_platoon`` has them, so the report is the paper's, with its
intervals, sweeps and the fidelity section), (warm: one untimed run first fills the caches), ``--repeat`` times (median). It prints
for each command the wall time, the CPU time of the whole process tree
(``getrusage(RUSAGE_CHILDREN)``: figure workers included), the 1-minute load average over its
runs and the ratio of the goal to each time (``goal / time``: >= 1 meets it), then one summary
table of the three; the load and the CPU steal are printed before and after. On a shared or
stolen machine only the CPU column means something; the goal is a wall time on a quiet machine. ``--baseline DIR`` runs the same commands of another source tree (e.g. a
``git archive`` of main with its compiled kernel copied in) alternately with this one.
``--quick``: ``simulate`` and ``design``, one timed run each.

Goals (issue 23, warm, on a quiet 2-core machine): simulate <= 1.5 s, design <= 2 s, report <= 8 s.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import _fair
from _repo import ROOT

#: Issue 23's goals, warm, wall seconds on a quiet 2-core machine.
GOALS = {"simulate": 1.5, "design": 2.0, "report": 8.0}


def run(tree: Path, command: str) -> tuple[float, float]:
    """(wall, process-tree CPU) of one command of the source tree ``tree``."""
    env = {**os.environ, "PYTHONPATH": str(tree)}
    with tempfile.TemporaryDirectory(prefix="bench_commands-") as tmp:
        out = Path(tmp) / "out"
        if command == "report":  # the paper's report: its campaign and fidelity study beside it
            for part in ("campaign", "fidelity"):
                src = tree / "reports" / "remus_platoon" / part
                if src.is_dir():
                    shutil.copytree(src, out / part)
        cmd = [sys.executable, "-m", "lqgltr.cli", command, str(tree / "studies" / "remus_platoon.yaml"),
               "--out", str(out)]
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        res = subprocess.run(cmd, env=env, cwd=str(tree), capture_output=True, text=True, check=False)
        wall = time.perf_counter() - t0
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if res.returncode != 0:
        raise SystemExit(f"{command} in {tree} failed:\n{res.stderr[-2000:]}")
    return wall, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="simulate and design, one timed run each")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--baseline", type=Path, default=None, help="another lqgltr source tree, run alternately")
    ap.add_argument("--commands", default=None, help="comma-separated subset of simulate,design,report")
    args = ap.parse_args()
    commands = args.commands.split(",") if args.commands else (["simulate", "design"] if args.quick else list(GOALS))
    repeat = 1 if args.quick else args.repeat
    trees = [("this tree", ROOT)] + ([("baseline", args.baseline.resolve())] if args.baseline else [])
    print(f"bench_commands: {_fair.machine_line()}")
    rows = []
    for command in commands:
        for _, tree in trees:
            run(tree, command)  # warm the caches (numba, matplotlib, fontconfig)
        got: dict[str, list[tuple[float, float]]] = {label: [] for label, _ in trees}
        loads = []
        for _ in range(repeat):
            for label, tree in trees:
                got[label].append(run(tree, command))
                loads.append(os.getloadavg()[0])
        goal = GOALS[command]
        for label, rs in got.items():
            wall = statistics.median(r[0] for r in rs)
            cpu = statistics.median(r[1] for r in rs)
            load = f"{min(loads):.1f}-{max(loads):.1f}"
            rows.append((command, label, wall, cpu, load))
            print(f"warm `lqgltr {command}` ({label}): {wall:.2f} s wall, {cpu:.2f} s CPU (process tree), load {load}, "
                  f"median of {repeat}; goal (issue 23) {goal:.1f} s: ratio goal / wall {goal / wall:.2f}, "
                  f"goal / CPU {goal / cpu:.2f} (>= 1 meets it)")
    print(f"{'command':<10} {'tree':<10} {'goal [s]':>8} {'wall [s]':>8} {'goal/wall':>9} {'CPU [s]':>8} "
          f"{'goal/CPU':>8}  load")
    for command, label, wall, cpu, load in rows:
        goal = GOALS[command]
        print(f"{command:<10} {label:<10} {goal:8.1f} {wall:8.2f} {goal / wall:9.2f} {cpu:8.2f} {goal / cpu:8.2f}  {load}")
    print(f"  after: {_fair.machine_line()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
