"""Benchmark: ``ltr(square_up="auto")`` on tall random plants up to n = 200 (issue 23 goal row).

Run as ``python benchmarks/bench_squareup.py [--quick]``. For n = 20, 50, 100, 200 states, a
random stable plant with 2 inputs and 3 outputs (generic: ``rank(CB) = 2``, so ``n - 3`` free
zeros, above :data:`lqgltr.design.squareup.PLACEMENT_MAX_FREE`: the Riccati injection) is
designed with an LQR target and an LTR sweep over 5 ``rho``; the script prints the CPU time
(``time.process_time``, the honest figure on a shared machine) and the wall time of
``square_up`` alone and of the whole ``ltr`` call, the number of squared-plant zeros and
whether they are all in the open left half plane.

Goal (issue 23): ``ltr(square_up="auto")`` at n = 200 works, in <= 10 s; an error message fits
on one short line. Both halves are measured: the n = 200 row gives the time, and two refusals at
n = 200 give the messages (a plant whose 100 unobservable modes are unstable, which ``ltr``
refuses as undetectable and ``square_up`` as 100 RHP zeros that every squared plant keeps):
each is printed with its length, and "short" means one line of at most :data:`MESSAGE_MAX`
characters (the message of issue 23 listed about 400 complex numbers). The last line prints the
goal verdict. Without ``--quick`` a further row times the zero-placement path at n = 200 (a
plant with ``rank(CB) = 1 < m``, where the Riccati injection does not apply). BLAS runs
single-threaded (set before numpy is imported), as in the other benchmarks.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from collections.abc import Callable
from functools import partial
from typing import Any

from _repo import ROOT  # noqa: F401 - first: this checkout's lqgltr on sys.path

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """The command line (parsed before the heavy imports, so ``--help`` is instant)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="n = 20 and 200 only, no zero-placement row")
    ap.add_argument("--seed", type=int, default=200)
    return ap.parse_args(argv)


ARGS = parse_args() if __name__ == "__main__" else None

import numpy as np
import scipy.linalg as sla

from lqgltr.design.ltr import ltr
from lqgltr.design.riccati import lqr
from lqgltr.design.squareup import square_up
from lqgltr.design.zeros import transmission_zeros

SIZES = (20, 50, 100, 200)
GOAL_N, GOAL_S = 200, 10.0
#: Longest refusal that counts as "one short line" (characters, no newline).
MESSAGE_MAX = 200


def random_tall(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Random stable plant, 2 inputs, 3 outputs (seeded)."""
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n)) / np.sqrt(n) * 3.0
    A -= (np.max(np.linalg.eigvals(A).real) + 0.5) * np.eye(n)
    return A, rng.standard_normal((n, 2)), rng.standard_normal((3, n))


def timed(fn: Callable[[], Any]) -> tuple[Any, float, float]:
    """``(fn(), CPU seconds, wall seconds)``."""
    c0, w0 = time.process_time(), time.perf_counter()
    out = fn()
    return out, time.process_time() - c0, time.perf_counter() - w0


def unobservable_unstable(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A 3-output, 2-input plant whose last ``n // 2`` modes (0.1 ... 1.0 rad/s, unstable) the
    outputs do not see: undetectable for ``ltr``, ``n // 2`` fixed RHP zeros for ``square_up``."""
    rng = np.random.default_rng(seed)
    h = n - n // 2
    A1 = rng.standard_normal((h, h)) / np.sqrt(h) * 3.0
    A1 -= (np.max(np.linalg.eigvals(A1).real) + 0.5) * np.eye(h)
    A = np.zeros((n, n))
    A[:h, :h] = A1
    A[h:, h:] = np.diag(np.linspace(0.1, 1.0, n - h))
    A[h:, :h] = 0.1 * rng.standard_normal((n - h, h))
    C = rng.standard_normal((3, n))
    C[:, h:] = 0.0
    return A, rng.standard_normal((n, 2)), C


def refusal(fn: Callable[[], Any]) -> str:
    """The message of the ``ValueError`` that ``fn`` raises ("" when it raises none)."""
    try:
        fn()
    except ValueError as exc:
        return str(exc)
    return ""


def messages(n: int, seed: int) -> bool:
    """Print the refusals of ``ltr(auto)`` and ``square_up`` at ``n`` states; True when each is
    one line of at most :data:`MESSAGE_MAX` characters."""
    A, B, C = unobservable_unstable(n, seed)
    F = np.zeros((2, n))  # ltr refuses the plant before it uses the target gain
    short = True
    for label, fn in (("ltr(square_up='auto')", partial(ltr, (A, B, C), F, 1.0, np.eye(3), np.logspace(0, 8, 5))),
                      ("square_up", partial(square_up, A, B, C))):
        msg = refusal(fn)
        ok = bool(msg) and "\n" not in msg and len(msg) <= MESSAGE_MAX
        short = short and ok
        print(f"  refusal of {label} at n = {n} ({len(msg)} characters, one line: {ok}): {msg or '(none raised)'}")
    return short


def placement_row(n: int, seed: int) -> None:
    """``ltr(auto)`` at ``n`` on a plant with ``rank(CB) = 1 < m`` (the zero-placement path)."""
    A, B, C = random_tall(n, seed)
    null = sla.null_space(C)
    B[:, 1] = null @ np.random.default_rng(seed).standard_normal(null.shape[1])  # C b2 = 0
    F = lqr(A, B, np.eye(n), np.eye(2)).K
    c0, w0 = time.process_time(), time.perf_counter()
    try:
        res = ltr((A, B, C), F, 1.0, np.eye(3), np.logspace(0, 8, 5))
        outcome = f"recovery error {res.recovery_error[0]:.3g} -> {res.recovery_error[-1]:.3g}"
    except ValueError as exc:  # placing ~n zeros through one polynomial is ill-conditioned
        outcome = f"refused ({len(str(exc))} characters): {exc}"
    c, w = time.process_time() - c0, time.perf_counter() - w0
    print(f"  zero-placement path (rank(CB) = 1 < m, no Riccati injection), n = {n}: ltr CPU {c:.2f} s, "
          f"wall {w:.2f} s; {outcome}")


def main(args: argparse.Namespace) -> int:
    sizes = (20, GOAL_N) if args.quick else SIZES
    print(f"python {platform.python_version()}, numpy {np.__version__}; plants 3 outputs x 2 inputs, "
          f"5 rho, single-threaded BLAS")
    print(f"{'n':>4}  {'square_up cpu [s]':>17}  {'ltr cpu [s]':>11}  {'ltr wall [s]':>12}  zeros  all LHP")
    goal = None
    for n in sizes:
        A, B, C = random_tall(n, args.seed + n)
        F = lqr(A, B, np.eye(n), np.eye(2)).K
        Bd, c_sq, _ = timed(partial(square_up, A, B, C))
        res, c_ltr, w_ltr = timed(partial(ltr, (A, B, C), F, 1.0, np.eye(3), np.logspace(0, 8, 5)))
        z = transmission_zeros((A, np.hstack([B, Bd]), C))
        ok = bool(z.minimum_phase)
        print(f"{n:>4}  {c_sq:>17.2f}  {c_ltr:>11.2f}  {w_ltr:>12.2f}  {z.zeros.size:>5}  {ok}")
        if n == GOAL_N:
            goal = (c_ltr, w_ltr, ok and res.recovery_error[-1] < res.recovery_error[0])
    short = messages(GOAL_N, args.seed)
    if not args.quick:
        placement_row(GOAL_N, args.seed)
    c, w, ok = goal if goal is not None else (float("nan"), float("nan"), False)
    verdict = "met" if ok and c <= GOAL_S and short else "NOT met"
    print(f"goal (issue 23): ltr(square_up='auto') at n = {GOAL_N} works in <= {GOAL_S:g} s and its refusals fit on "
          f"one short line: {verdict} (CPU {c:.2f} s, ratio goal / CPU {GOAL_S / c:.1f}; wall {w:.2f} s; "
          f"messages one line <= {MESSAGE_MAX} characters: {short})")
    return 0 if goal is not None else 1


if __name__ == "__main__":
    raise SystemExit(main(ARGS))
