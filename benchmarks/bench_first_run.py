"""First run after install: ``lqgltr simulate studies/remus_platoon.yaml`` cold vs warm.

    python benchmarks/bench_first_run.py [--quick] [--study PATH] [--json PATH] [--profile-compile]

Cold = a fresh interpreter whose numba cache is an empty temporary directory
(``NUMBA_CACHE_DIR``), so every compiled kernel is compiled, as on a fresh install; warm = the
same command again with that cache filled. Both run the real console command in a subprocess
(imports, design, the 12 Table 1 missions on both plants, writing the results) and report wall
and CPU time (user + system of the child). Goal (issue 23): the first ``simulate`` after install
<= 3 s (the cold run; wall on a quiet 2-core machine, so the CPU time and the load average are
printed beside it, and the ratio goal / time of both: >= 1 meets it); issue 14's were cold <= 15 s
wall, warm <= 3 s. The compile share is cold CPU minus warm CPU; the numba kernel's own compile is shown
by ``--profile-compile`` (numba's compile events, per compiled function).

The command uses the compiled mission kernel when it is built (``pip install .``; see
lqgltr/mission/native.py), else the numba kernel. Without ``--quick`` the same cold and warm pair
is also run with ``LQGLTR_KERNEL=numba`` (the numba kernel, as before the compiled one), one
after the other, and the cold ratio is printed. The load average is printed with the numbers.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _repo import ROOT

#: Issue 23: the first ``lqgltr simulate`` after install, in seconds.
GOAL_FIRST_S = 3.0


def _run(cmd: list[str], env: dict) -> tuple[float, float, int]:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    res = subprocess.run(cmd, env=env, cwd=ROOT, capture_output=True, text=True, timeout=1800, check=False)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if res.returncode != 0:
        sys.stderr.write(res.stderr)
    return wall, cpu, res.returncode


def _profile_compile(env: dict) -> list[tuple[str, float]]:
    code = (
        "import time\nfrom numba.core import event\n"
        "with event.install_recorder('numba:compile') as rec:\n"
        "    from lqgltr.mission import MissionSpec, turning_radius\n"
        "    from lqgltr.mission.reference import reference_controllers\n"
        "    turning_radius(MissionSpec(), reference_controllers())\n"
        "starts = {}\n"
        "for ts, ev in rec.buffer:\n"
        "    d = ev.data.get('dispatcher')\n"
        "    if d is None or d.py_func.__module__.split('.')[0] != 'lqgltr':\n"
        "        continue\n"
        "    k = d.py_func.__qualname__\n"
        "    if ev.is_start: starts[k] = ts\n"
        "    else: print(f'{k}\\t{ts - starts[k]:.2f}')\n"
    )
    res = subprocess.run([sys.executable, "-c", code], env=env, cwd=ROOT, capture_output=True, text=True, timeout=1800,
                         check=False)
    rows = []
    for line in res.stdout.splitlines():
        name, sec = line.split("\t")
        rows.append((name, float(sec)))
    return rows


def _pair(cmd: list[str], env: dict, tmp: Path, tag: str) -> tuple[tuple, tuple, int]:
    """Cold (empty numba cache) then warm run of ``cmd``; also the number of cache files compiled."""
    env = {**env, "NUMBA_CACHE_DIR": str(tmp / f"numba-{tag}")}
    cold = _run(cmd + [str(tmp / f"cold-{tag}")], env)
    warm = _run(cmd + [str(tmp / f"warm-{tag}")], env)
    return cold, warm, len(list((tmp / f"numba-{tag}").rglob("*.nbc")))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="only the installed kernel (no numba-kernel comparison)")
    ap.add_argument("--study", type=Path, default=ROOT / "studies" / "remus_platoon.yaml")
    ap.add_argument("--json", type=Path, default=None, help="also write the numbers as JSON here")
    ap.add_argument("--profile-compile", action="store_true", help="list the compile time of each kernel function")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="bench_first_run-") as tmpd:
        tmp = Path(tmpd)
        env = {**os.environ, "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
               "MKL_NUM_THREADS": "1"}
        env.pop("LQGLTR_KERNEL", None)
        cmd = [sys.executable, "-m", "lqgltr.cli", "simulate", str(args.study), "--out"]
        load0 = os.getloadavg()[0]
        kind = subprocess.run([sys.executable, "-c", "from lqgltr.mission import native; print(native.available())"],
                              env=env, cwd=ROOT, capture_output=True, text=True, check=False).stdout.strip() == "True"
        cold, warm, n_cache = _pair(cmd, env, tmp, "installed")
        numba_pair = None if args.quick or not kind else _pair(cmd, {**env, "LQGLTR_KERNEL": "numba"}, tmp, "numba")
        prof = []
        if args.profile_compile:
            prof = _profile_compile({**env, "NUMBA_CACHE_DIR": str(tmp / "numba-profile"), "LQGLTR_KERNEL": "numba"})
        load1 = os.getloadavg()[0]
    runs = [cold, warm] + (list(numba_pair[:2]) if numba_pair else [])
    if any(r[2] for r in runs):
        print("the command failed", file=sys.stderr)
        return 1
    print(f"lqgltr simulate {args.study.name} ({os.cpu_count()} CPUs, Python {sys.version.split()[0]}, "
          f"load average {load0:.1f} -> {load1:.1f})")
    label = "compiled kernel (built by pip install)" if kind else "numba kernel (compiled kernel not built)"
    print(f"  {label}:")
    print(f"  cold (empty numba cache): {cold[0]:6.1f} s wall, {cold[1]:6.1f} s CPU; {n_cache} compiled cache files")
    print(f"  warm (cache filled):      {warm[0]:6.1f} s wall, {warm[1]:6.1f} s CPU")
    print(f"  cold / warm: {cold[0] / warm[0]:.1f}x wall; compile = cold CPU - warm CPU = {cold[1] - warm[1]:.1f} s")
    if numba_pair:
        nc, nw, nfiles = numba_pair
        print(f"  numba kernel (LQGLTR_KERNEL=numba): cold {nc[0]:6.1f} s wall, {nc[1]:6.1f} s CPU ({nfiles} cache files); "
              f"warm {nw[0]:6.1f} s wall, {nw[1]:6.1f} s CPU")
        print(f"  cold ratio compiled / numba kernel: {cold[0] / nc[0]:.2f} wall, {cold[1] / nc[1]:.2f} CPU")
    print(f"goal (issue 23): the first simulate after install <= {GOAL_FIRST_S:g} s: cold {cold[0]:.2f} s wall "
          f"(ratio goal / wall {GOAL_FIRST_S / cold[0]:.2f}), {cold[1]:.2f} s CPU (goal / CPU "
          f"{GOAL_FIRST_S / cold[1]:.2f}); "
          f"{'met' if cold[0] <= GOAL_FIRST_S else 'NOT met'} on the wall, which counts only on a quiet machine "
          f"(load average {load0:.1f} -> {load1:.1f})")
    print("  issue 14's goals: cold <= 15 s wall, warm <= 3 s wall")
    for name, sec in prof:
        print(f"    compile {name:24s} {sec:6.2f} s wall (including its callees)")
    if args.json is not None:
        args.json.write_text(json.dumps({"cold_wall_s": cold[0], "cold_cpu_s": cold[1], "warm_wall_s": warm[0],
                                         "warm_cpu_s": warm[1], "cache_files": n_cache, "compiled_kernel": kind,
                                         "numba_kernel": None if not numba_pair else
                                         {"cold_wall_s": numba_pair[0][0], "cold_cpu_s": numba_pair[0][1],
                                          "warm_wall_s": numba_pair[1][0], "warm_cpu_s": numba_pair[1][1]},
                                         "load_average": [load0, load1], "compile_profile": prof}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
