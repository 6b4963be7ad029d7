"""The README's fresh-machine command, timed as a newcomer meets it.

    python benchmarks/bench_readme.py [--quick] [--keep] [--json PATH]

What it does, in a temporary directory:

1. ``git clone`` of this repository's HEAD (so it measures what is committed, and the clone's
   ``git status`` can judge the result);
2. a new venv (``python -m venv``) with empty caches: ``PIP_CACHE_DIR``, ``XDG_CACHE_HOME``
   (matplotlib's font cache, fontconfig), ``MPLCONFIGDIR`` and ``NUMBA_CACHE_DIR`` all point at
   empty directories, and the BLAS thread variables are unset ("whatever its BLAS threading");
3. the README's main command, exactly:
   ``python -m pip install . && lqgltr report studies/remus_platoon.yaml --out reports/remus_platoon``
   — install and report timed separately;
4. ``git status --porcelain`` in the clone: the committed report must come out byte for byte
   (exit status 1 when it does not, with the changed files listed);
5. the first ``lqgltr simulate studies/remus_platoon.yaml`` in a second new venv right after its
   install ("the first simulate after install", compile included), then a second one.

Goals: install + report <= 60 s on 2 cores (issue 14); the first simulate after install <= 3 s
(issue 23; issue 14 asked <= 15 s), warm <= 3 s (issue 14).
The baseline is the goal itself (there is no other way to install lqgltr); the load average is
printed with each number, because downloads and a busy machine both show up in the wall time.

``--quick`` uses the machine's pip cache instead of an empty one (no downloads: what the
install costs without the network) and skips step 5.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _repo import ROOT

STUDY = "studies/remus_platoon.yaml"
REPORT_OUT = "reports/remus_platoon"
GOAL_README_S = 60.0
#: Issue 23: the first ``lqgltr simulate`` after install [s] (issue 14 asked 15 s).
GOAL_FIRST_S = 3.0
GOAL_WARM_S = 3.0


def _load() -> str:
    return Path("/proc/loadavg").read_text().split()[0] if Path("/proc/loadavg").is_file() else "?"


def _timed(cmd: list[str], *, cwd: Path, env: dict[str, str]) -> float:
    t0 = time.perf_counter()
    res = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=3600, check=False)
    wall = time.perf_counter() - t0
    if res.returncode != 0:
        tail = (res.stderr or res.stdout).strip().splitlines()[-5:]
        raise SystemExit(f"bench_readme: {' '.join(cmd)} failed (exit {res.returncode}):\n  " + "\n  ".join(tail))
    return wall


def _fresh_env(tmp: Path, venv: Path, *, pip_cache: Path | None) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items()
           if k not in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "PYTHONPATH",
                        "VIRTUAL_ENV", "LQGLTR_FIGURE_WORKERS", "LQGLTR_KERNEL")}
    caches = tmp / "caches"
    for sub in ("xdg", "mpl", "numba"):
        (caches / sub).mkdir(parents=True, exist_ok=True)
    env.update(XDG_CACHE_HOME=str(caches / "xdg"), MPLCONFIGDIR=str(caches / "mpl"),
               NUMBA_CACHE_DIR=str(caches / "numba"), VIRTUAL_ENV=str(venv),
               PATH=f"{venv / 'bin'}{os.pathsep}{os.environ.get('PATH', '')}")
    if pip_cache is not None:
        env["PIP_CACHE_DIR"] = str(pip_cache)
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    return env


def _clone_and_venv(tmp: Path, name: str) -> tuple[Path, Path]:
    clone = tmp / f"{name}-clone"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
    venv = tmp / f"{name}-venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    return clone, venv


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="use the machine's pip cache; skip the first-simulate venv")
    ap.add_argument("--keep", action="store_true", help="keep the temporary directory (its path is printed)")
    ap.add_argument("--json", type=Path, default=None, help="also write the numbers as JSON here")
    args = ap.parse_args(argv)

    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                           capture_output=True, text=True, check=True).stdout.strip()
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                          check=True).stdout.strip()
    print(f"README command benchmark — commit {head}{' (working tree has uncommitted changes: not measured)' if dirty else ''}, "
          f"python {sys.version.split()[0]}, {os.cpu_count()} cores, load average {_load()}")
    tmp = Path(tempfile.mkdtemp(prefix="bench_readme-"))
    out: dict[str, object] = {"commit": head, "quick": args.quick}
    try:
        clone, venv = _clone_and_venv(tmp, "readme")
        pip_cache = None if args.quick else tmp / "pip-cache"
        env = _fresh_env(tmp, venv, pip_cache=pip_cache)
        py = str(venv / "bin" / "python")
        t_install = _timed([py, "-m", "pip", "install", "-q", "."], cwd=clone, env=env)
        load_i = _load()
        t_report = _timed([str(venv / "bin" / "lqgltr"), "report", STUDY, "--out", REPORT_OUT], cwd=clone, env=env)
        load_r = _load()
        changed = subprocess.run(["git", "status", "--porcelain"], cwd=clone, capture_output=True, text=True,
                                 check=True).stdout.rstrip()
        total = t_install + t_report
        cache = "machine's pip cache" if args.quick else "empty pip cache (downloads)"
        print(f"  pip install . ({cache}):  {t_install:6.1f} s wall (load {load_i})")
        print(f"  lqgltr report (fresh caches):    {t_report:6.1f} s wall (load {load_r})")
        print(f"goal (issue 14) README command, install + report: {total:.1f} s wall (goal <= {GOAL_README_S:.0f} s); "
              f"ratio goal / measured {GOAL_README_S / total:.2f}")
        print("committed report reproduced byte for byte: " + ("yes" if not changed else "NO, changed:\n    "
                                                                + changed.replace("\n", "\n    ")))
        out.update(install_s=t_install, report_s=t_report, total_s=total, reproduced=not changed)
        if not args.quick:
            clone2, venv2 = _clone_and_venv(tmp, "first")
            env2 = _fresh_env(tmp / "first", venv2, pip_cache=pip_cache)  # downloads already cached
            _timed([str(venv2 / "bin" / "python"), "-m", "pip", "install", "-q", "."], cwd=clone2, env=env2)
            sim = [str(venv2 / "bin" / "lqgltr"), "simulate", STUDY]
            t_first = _timed(sim, cwd=clone2, env=env2)
            load_f = _load()
            t_warm = _timed(sim, cwd=clone2, env=env2)
            print(f"goal (issue 23) first lqgltr simulate after install: {t_first:.1f} s wall "
                  f"(goal <= {GOAL_FIRST_S:.0f} s: ratio goal / wall {GOAL_FIRST_S / t_first:.2f}, load {load_f}); "
                  f"warm {t_warm:.1f} s (issue 14's goal <= {GOAL_WARM_S:.0f} s)")
            out.update(first_simulate_s=t_first, warm_simulate_s=t_warm)
        if args.json is not None:
            args.json.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")
    finally:
        if args.keep:
            print(f"kept {tmp}")
        else:
            shutil.rmtree(tmp, ignore_errors=True)
    return 0 if out.get("reproduced") else 1


if __name__ == "__main__":
    sys.exit(main())
