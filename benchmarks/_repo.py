"""Make every benchmark import *this checkout's* ``lqgltr``, with no install and no PYTHONPATH.

A script run as ``python benchmarks/bench_X.py`` has ``benchmarks/`` as ``sys.path[0]``, not the
repository root, so ``import lqgltr`` finds only an installed copy (or none: an editable install
of another checkout, or none at all, gives ``ModuleNotFoundError: No module named 'lqgltr'``).
Each ``benchmarks/bench_*.py`` and ``run_all.py`` therefore starts with ``from _repo import
ROOT`` (``benchmarks/`` is on ``sys.path`` for a script in it), before any import of
``lqgltr``: importing this module puts the repository root first on ``sys.path``, so the
benchmark measures the source tree it belongs to. Child processes a benchmark starts get the
tree they measure through their own ``PYTHONPATH`` (``bench_commands.py --baseline DIR``
measures another tree that way) or import this module themselves.

Run directly (``python benchmarks/_repo.py``) it prints where ``lqgltr`` is imported from
(``tests/test_benchmarks.py`` checks that it is this checkout, from any working directory).
"""

from __future__ import annotations

import sys
from pathlib import Path

#: The repository root (the folder holding ``lqgltr/`` and ``benchmarks/``).
ROOT = Path(__file__).resolve().parents[1]

if str(ROOT) not in sys.path[:1]:
    sys.path.insert(0, str(ROOT))


if __name__ == "__main__":
    import lqgltr

    print(Path(lqgltr.__file__).resolve().parent)
