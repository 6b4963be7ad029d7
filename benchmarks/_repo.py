"""Make every benchmark import *this checkout's* ``lqgltr``, with no install and no PYTHONPATH.

A script run as ``python benchmarks/bench_X.py`` has ``benchmarks/`` as ``sys.path[0]``, not the
repository root, so ``import lqgltr`` finds only an installed copy (or none: an editable install
of another checkout, or none at all, gives ``ModuleNotFoundError: No module named 'lqgltr'``).
Each ``benchmarks/bench_*.py`` and ``run_all.py`` therefore starts with ``from _repo import
ROOT`` (``benchmarks/`` is on ``sys.path`` for a script in it), before any import of
``lqgltr``: importing this module puts the repository root first on ``sys.path``, so the
benchmark measures the source tree it belongs to.

The one exception is a ``PYTHONPATH`` that already names a source tree with ``lqgltr`` in it:
that is how a benchmark measures *another* tree (``bench_campaign.py --baseline DIR`` and
``bench_robust.py --against DIR`` run their own script as a child with ``PYTHONPATH=DIR``), so
it is left first.

Run directly (``python benchmarks/_repo.py``) it prints where ``lqgltr`` is imported from
(``tests/test_benchmarks.py`` checks that it is this checkout, from any working directory).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

#: The repository root (the folder holding ``lqgltr/`` and ``benchmarks/``).
ROOT = Path(__file__).resolve().parents[1]


def tree_on_pythonpath() -> Path | None:
    """The first ``PYTHONPATH`` entry holding an ``lqgltr`` package, or None."""
    for entry in os.environ.get("PYTHONPATH", "").split(os.pathsep):
        if entry and (Path(entry) / "lqgltr" / "__init__.py").is_file():
            return Path(entry).resolve()
    return None


if tree_on_pythonpath() is None and str(ROOT) not in sys.path[:1]:
    sys.path.insert(0, str(ROOT))


if __name__ == "__main__":
    import lqgltr

    print(Path(lqgltr.__file__).resolve().parent)
