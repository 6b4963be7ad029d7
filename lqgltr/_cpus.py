"""How many cores the process may use, and how many kernel threads one batch gets.

One home for the count that the mission kernel's threads, the in-process campaign executor and
the report's figure workers all start from.
"""

from __future__ import annotations

import os

__all__ = ["THREADS_ENV", "thread_budget", "usable_cpus"]

#: Kernel threads per batch, set by a campaign for its workers (numba's own variable, which the
#: numba kernel also reads).
THREADS_ENV = "NUMBA_NUM_THREADS"


def usable_cpus() -> int:
    """Cores this process may run on: its CPU affinity where the OS has one, else ``os.cpu_count()``."""
    try:
        n = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        n = os.cpu_count() or 1
    return max(1, n)


def thread_budget() -> int:
    """Kernel threads of one batch: :data:`THREADS_ENV` when it is a positive integer, else
    :func:`usable_cpus` (numba's default for that variable)."""
    env = os.environ.get(THREADS_ENV, "").strip()
    return max(1, int(env)) if env.isdigit() else usable_cpus()
