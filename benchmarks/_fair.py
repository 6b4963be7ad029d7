"""Shared pieces of the benchmarks: the reference baselines, slycot on/off, CPU timing, machine state.

* :func:`shared_baselines` puts ``../shared/baselines`` (relative to the repository; the
  environment variable ``LQGLTR_BASELINES`` overrides it) on ``sys.path`` so that a benchmark
  *imports* the reference scripts there (``design_fair.py``); they are never copied.
* :func:`block_slycot` installs a meta-path finder that refuses ``import slycot``, so that
  python-control takes its SciPy paths; :func:`run_both_slycot_states` runs a benchmark's child
  mode twice, once with slycot importable (installed, or from ``--slycot-dir`` /
  ``LQGLTR_SLYCOT_DIR``) and once with it blocked.
* :func:`interleaved_cpu` times functions alternately with ``time.process_time`` (CPU time is
  what a shared machine does not inflate much; wall times need a quiet machine).
* :func:`machine_line` prints the load average and the CPU steal of the last second.
"""

from __future__ import annotations

import importlib.abc
import os
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from _repo import ROOT


def shared_baselines() -> Path:
    """Put the shared reference baselines on ``sys.path`` and return their folder.

    ``$LQGLTR_BASELINES`` if set, else ``<repo>/../shared/baselines``, else (in a git worktree)
    ``../shared/baselines`` next to the main checkout.

    Raises
    ------
    SystemExit
        When the folder (``<repo>/../shared/baselines`` or ``$LQGLTR_BASELINES``) has no
        ``design_fair.py``: the benchmark cannot be fair without it.
    """
    env = os.environ.get("LQGLTR_BASELINES")
    folder = Path(env) if env else ROOT.parent / "shared" / "baselines"
    if not env and not (folder / "design_fair.py").is_file():  # a git worktree: next to the main checkout
        common = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--path-format=absolute", "--git-common-dir"],
                                capture_output=True, text=True, check=False).stdout.strip()
        if common and (Path(common).parent.parent / "shared" / "baselines" / "design_fair.py").is_file():
            folder = Path(common).parent.parent / "shared" / "baselines"
    if not (folder / "design_fair.py").is_file():
        raise SystemExit(
            f"the reference baselines are missing: no design_fair.py in {folder} (expected "
            f"../shared/baselines next to the repository {ROOT}; set LQGLTR_BASELINES=DIR to point elsewhere)"
        )
    if str(folder) not in sys.path:
        sys.path.insert(0, str(folder))
    return folder


class _NoSlycot(importlib.abc.MetaPathFinder):
    def find_spec(self, name: str, path: Any = None, target: Any = None) -> None:
        """Refuse slycot; for every other module fall through (None: the next finder looks)."""
        if name == "slycot" or name.startswith("slycot."):
            raise ImportError("slycot blocked by the benchmark (the without-slycot run)")


def block_slycot() -> None:
    """Make ``import slycot`` fail in this process (call before python-control is imported)."""
    if "slycot" in sys.modules or "control" in sys.modules:
        raise RuntimeError("block_slycot must run before slycot or control is imported")
    sys.meta_path.insert(0, _NoSlycot())


def have_slycot() -> bool:
    try:
        import slycot  # noqa: F401
    except ImportError:
        return False
    return True


def _slycot_dir(argv: Sequence[str]) -> str | None:
    if "--slycot-dir" in argv:
        return argv[list(argv).index("--slycot-dir") + 1]
    return os.environ.get("LQGLTR_SLYCOT_DIR")


def run_both_slycot_states(script: str, child_args: Sequence[str], argv: Sequence[str]) -> int:
    """Run ``script --child-slycot {on,off} child_args`` in two fresh interpreters, print their
    output; the "on" run gets ``--slycot-dir`` / ``$LQGLTR_SLYCOT_DIR`` prepended to PYTHONPATH.
    Returns the worse exit status."""
    status = 0
    extra = _slycot_dir(argv)
    for state in ("on", "off"):
        env = dict(os.environ)
        if state == "on" and extra:
            env["PYTHONPATH"] = os.pathsep.join(p for p in (extra, env.get("PYTHONPATH", "")) if p)
        proc = subprocess.run([sys.executable, script, "--child-slycot", state, *child_args],
                              env=env, text=True, capture_output=True, check=False)
        sys.stdout.write(proc.stdout)
        sys.stderr.write(proc.stderr[-4000:])
        status = max(status, proc.returncode)
    return status


def child_slycot_state(argv: Sequence[str]) -> str | None:
    """``"on"``/``"off"`` in a child started by :func:`run_both_slycot_states` (blocking slycot
    for ``"off"``), else None."""
    if "--child-slycot" not in argv:
        return None
    state = argv[list(argv).index("--child-slycot") + 1]
    if state == "off":
        block_slycot()
    return state


def interleaved_cpu(fns: Sequence[Callable[[], Any]], repeat: int) -> tuple[list[float], list[Any]]:
    """Best CPU time (``time.process_time``) of each function over ``repeat`` rounds, alternating."""
    best = [float("inf")] * len(fns)
    outs: list[Any] = [None] * len(fns)
    for _ in range(repeat):
        for i, fn in enumerate(fns):
            t0 = time.process_time()
            outs[i] = fn()
            best[i] = min(best[i], time.process_time() - t0)
    return best, outs


def _cpu_ticks() -> tuple[int, int]:
    with open("/proc/stat", encoding="ascii") as fh:
        f = [int(x) for x in fh.readline().split()[1:]]
    return sum(f), f[7] if len(f) > 7 else 0


def machine_line() -> str:
    """``load a/b/c, steal s %`` (steal over 0.5 s, from /proc/stat; '?' where unavailable)."""
    try:
        la = "/".join(f"{x:.2f}" for x in os.getloadavg())
        t0, s0 = _cpu_ticks()
        time.sleep(0.5)
        t1, s1 = _cpu_ticks()
        steal = f"{100.0 * (s1 - s0) / max(t1 - t0, 1):.0f} %"
    except OSError:
        la, steal = "?", "?"
    return f"load {la}, steal {steal}, {os.cpu_count()} CPUs"
