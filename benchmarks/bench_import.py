"""Benchmark: import time of the light layers, as a ratio to ``import control``; and the run path.

Run as ``python benchmarks/bench_import.py [--repeat N]`` from the repository root. Each of

* ``import control`` (the baseline: python-control, which itself imports scipy.signal and
  scipy.stats),
* ``import lqgltr``,
* ``import lqgltr.config``,
* ``lqgltr design --help`` (``lqgltr.cli.main(["design", "--help"])``, output discarded),
* reading the paper's study (``lqgltr.config.load_study("studies/remus_platoon.yaml")``: its REMUS
  models are built from arrays, issue 23),
* importing the layers ``lqgltr simulate`` runs (``lqgltr.cli``, ``lqgltr.study``, ``lqgltr.mission.run``),
* designing the paper's study as ``simulate`` does (``design_study(cfg, margins=False)``: the
  disk-margin choice of rho at 10 Hz included),
* the whole ``lqgltr simulate studies/remus_platoon.yaml`` (twelve missions, ``results.json`` and
  ``trajectories.npz`` written to a temporary directory),

runs in a fresh interpreter (``python -c``), ``repeat`` times in turn (interleaved, so a busy
machine affects all alike); the time is the wall time of the whole interpreter, start-up
included, and its CPU time (user + system of the child, ``resource.getrusage``: the figure to
compare on a shared machine); the report gives the median of each and the wall ratio to the
baseline (< 1: faster than importing python-control). An empty ``python -c pass`` is measured
too, so the start-up share is visible. The script also lists, from the same interpreters, which
heavy modules were loaded: none of the runtime (numba, dask, distributed, the mission kernel,
WeasyPrint), and none of python-control, scipy.signal, scipy.stats, scipy.optimize and matplotlib
on the paths that do not need them (issue 23).

Warm means with bytecode caches: a ``PYTHONDONTWRITEBYTECODE=1`` environment compiles every
lqgltr module in every interpreter (about 0.15 s CPU more per run here).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
HEAVY = ("numba", "dask", "distributed", "lqgltr.mission.kernel", "weasyprint", "scipy.stats", "control",
         "scipy.signal", "scipy.optimize", "matplotlib")
OUT = Path(tempfile.mkdtemp(prefix="bench_import_"))

CASES = {
    "python -c pass": "pass",
    "import control": "import control",
    "import lqgltr": "import lqgltr",
    "import lqgltr.config": "import lqgltr.config",
    "lqgltr design --help": (
        "import contextlib, io\nfrom lqgltr.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n    main(['design', '--help'])"
    ),
    "load_study(remus_platoon)": "import lqgltr.config\nlqgltr.config.load_study('studies/remus_platoon.yaml')",
    "import the simulate layers": "import lqgltr.cli, lqgltr.study, lqgltr.mission.run",
    "design_study(margins=False)": (
        "import lqgltr.config, lqgltr.study\n"
        "lqgltr.study.design_study(lqgltr.config.load_study('studies/remus_platoon.yaml'), margins=False)"
    ),
    "lqgltr simulate": (
        "import contextlib, io\nfrom lqgltr.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        f"    assert main(['simulate', 'studies/remus_platoon.yaml', '--out', {str(OUT / 'simulate')!r}]) == 0"
    ),
}
_TAIL = "\nimport sys, json\nprint(json.dumps([m for m in {heavy!r} if m in sys.modules]))"


def _children_cpu() -> float:
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def run_once(code: str) -> tuple[float, float, list[str]]:
    """Wall and CPU time of one fresh interpreter running ``code``, and the heavy modules it loaded."""
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    c0, t0 = _children_cpu(), time.perf_counter()
    r = subprocess.run([sys.executable, "-c", code + _TAIL.format(heavy=HEAVY)], env=env, cwd=ROOT,
                       capture_output=True, text=True, check=True, timeout=600)
    dt, cpu = time.perf_counter() - t0, _children_cpu() - c0
    return dt, cpu, json.loads(r.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=5, help="fresh interpreters per case (default 5)")
    ap.add_argument("--quick", action="store_true", help="--repeat 2")
    args = ap.parse_args()
    if args.quick:
        args.repeat = 2
    times: dict[str, list[float]] = {k: [] for k in CASES}
    cpus: dict[str, list[float]] = {k: [] for k in CASES}
    loaded: dict[str, list[str]] = {}
    for _ in range(args.repeat):
        for name, code in CASES.items():
            dt, cpu, mods = run_once(code)
            times[name].append(dt)
            cpus[name].append(cpu)
            loaded[name] = mods
    base = statistics.median(times["import control"])
    print(f"# import times, median of {args.repeat} fresh interpreters (Python {platform.python_version()}, "
          f"{platform.machine()})")
    print(f"{'case':<28} {'median [s]':>10} {'min [s]':>8} {'cpu [s]':>8} {'/ control':>9}  heavy modules loaded")
    for name in CASES:
        med = statistics.median(times[name])
        mods = ", ".join(loaded[name]) or "-"
        print(f"{name:<28} {med:>10.3f} {min(times[name]):>8.3f} {statistics.median(cpus[name]):>8.3f} "
              f"{med / base:>9.2f}  {mods}")
    light = ", ".join(f"{n} {statistics.median(times[n]) / base:.2f}" for n in CASES
                      if n.startswith(("import lqgltr", "lqgltr design", "load_study", "import the")))
    print(f"ratio to import control (median): {light}")


if __name__ == "__main__":
    main()
