"""Benchmark: lqgltr.analysis vs python-control on the same random stable systems, fair grids.

Run as ``python benchmarks/bench_analysis.py [--quick] [--slycot-dir DIR]``. The script runs
itself twice in fresh interpreters, with slycot importable and with it blocked (see
``benchmarks/_fair.py``), and in each it times, as CPU time of interleaved runs (best of
``repeat``):

* ``lqgltr.sigma`` vs ``control.singular_values_response`` (3x3 systems, the same 1000-point grid:
  both do the same work, the whole curve);
* disk margins vs ``control.disk_margins`` **at the grid density that meets the same accuracy**:
  ``control.disk_margins`` returns the minimum over the grid it is given, lqgltr refines the
  minimum off its grid. Both search the same span: w = 0 and the range of lqgltr's default
  grid for the loop (from its poles and zeros). For every system the benchmark itself finds the
  smallest density ``N`` of ``[0, logspace(lo, hi, N)]`` (from :data:`DENSITIES`) at which
  python-control's alpha is within :data:`ACCURACY` = 1e-4 of lqgltr's refined alpha on the grid
  *and* on the grid shifted by 1/4, 1/2, 3/4 of its log step (so that the density, not the luck of
  where the points fall, meets the accuracy), and times python-control on that grid (a user who knew the density would pick no smaller one; a denser one is slower). SISO
  loops for n = 5 ... 200; multiloop 3x3 (n = 40, issue 23's goal row, and n = 100) only with
  slycot: python-control needs SLICOT AB13MD for MIMO loops (``ControlMIMONotImplemented``
  without it), so the slycot-blocked run has no MIMO baseline and says so.

Every ratio is ``time(python-control) / time(lqgltr)``; > 1 means lqgltr is faster (issue 23's
goal for the 3x3 row: >= 3). Loops are scaled to ``||L||_inf = 0.8`` so every closed loop is
stable (small-gain theorem). BLAS runs single-threaded (set before numpy is imported).
"""

from __future__ import annotations

import argparse
import os
import sys

from _repo import ROOT  # noqa: F401 - first: this checkout's lqgltr on sys.path

# Single-threaded BLAS for both libraries: on a shared machine OpenBLAS thread oversubscription
# makes a 200x200 eigendecomposition 10-40x slower and the timings meaningless.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """The command line (parsed before the heavy imports, so ``--help`` is instant)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="sizes 5, 20, 50 and the 3x3 n = 40 row, 2 repeats")
    ap.add_argument("--seed", type=int, default=20240601)
    ap.add_argument("--slycot-dir", help="a folder holding slycot (pip install --target DIR slycot) for the 'on' run")
    ap.add_argument("--child-slycot", choices=("on", "off"), help=argparse.SUPPRESS)
    return ap.parse_args(argv)


ARGS = parse_args() if __name__ == "__main__" else None

import _fair

STATE = _fair.child_slycot_state(sys.argv)  # blocks slycot before python-control is imported

import platform

import control
import numpy as np

from lqgltr.analysis import disk_margins, peak_gain, sigma

SIZES = (5, 10, 20, 50, 100, 200)
#: Grid densities tried for python-control, ascending (points of logspace(-2, 3, N)).
DENSITIES = (25, 50, 75, 100, 150, 200, 300, 400, 600, 800, 1000, 1500, 2000, 3000, 5000)
#: The accuracy both sides must meet on alpha.
ACCURACY = 1e-4
#: Shifts of a grid, in fractions of its log step, over which a density must meet ACCURACY.
PHASES = (0.0, 0.25, 0.5, 0.75)


def random_stable(n: int, p: int, m: int, seed: int) -> control.StateSpace:
    """Random stable system with a spread of lightly to well damped modes (seeded)."""
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n)) / np.sqrt(n) * 3.0
    A -= (np.max(np.linalg.eigvals(A).real) + 0.05 + 0.5 * rng.random()) * np.eye(n)
    G = control.ss(A, rng.standard_normal((n, m)), rng.standard_normal((p, n)), np.zeros((p, m)))
    return G * (0.8 / peak_gain(G).value)


def matched_grid(L: control.StateSpace, alpha: float, span: tuple[float, float],
                 history: list[str] | None = None) -> tuple[np.ndarray, float]:
    """The coarsest grid ``[0, logspace(span, N)]`` (N in :data:`DENSITIES`) whose density meets
    :data:`ACCURACY` whatever the grid's phase: ``control.disk_margins`` must be within it of
    ``alpha`` on the grid and on the same grid shifted by 1/4, 1/2 and 3/4 of its log step (on
    one grid alone the error jumps with where the points fall: a coarse grid can land on the
    peak by luck). Returns the unshifted grid and python-control's alpha there."""
    lo, hi = np.log10(span[0]), np.log10(span[1])
    worst = float("nan")
    for N in DENSITIES:
        step = (hi - lo) / (N - 1)
        grids = [np.concatenate([[0.0], np.logspace(lo + f * step, hi + f * step, N)]) for f in PHASES]
        alphas = [float(np.min(control.disk_margins(L, om)[0])) for om in grids]
        worst = max(abs(a - alpha) for a in alphas)
        if history is not None:
            history.append(f"{N}: {abs(alphas[0] - alpha):.0e} / {worst:.0e}")
        if worst <= ACCURACY:
            return grids[0], alphas[0]
    raise SystemExit(f"control.disk_margins misses alpha {alpha:.6f} by {worst:.1e} > {ACCURACY} at "
                     f"{DENSITIES[-1]} points")


def disk_row(L: control.StateSpace, repeat: int,
             history: list[str] | None = None) -> tuple[float, float, int, float, float]:
    """``(t_lqgltr, t_python_control, N, alpha, alpha_pc)``: CPU times at the matched density."""
    r = disk_margins(L)
    w = r.omega[r.omega > 0]
    om, a_pc = matched_grid(L, r.multiloop.alpha, (float(w.min()), float(w.max())), history)
    (t_us, t_pc), _ = _fair.interleaved_cpu([lambda: disk_margins(L), lambda: control.disk_margins(L, om)], repeat)
    return t_us, t_pc, om.size - 1, r.multiloop.alpha, a_pc


def child(quick: bool, seed: int) -> None:
    sizes = (5, 20, 50) if quick else SIZES
    repeat = 2 if quick else 5
    sly = _fair.have_slycot()
    if (STATE == "on") != sly:
        print(f"slycot {STATE}: not available in this interpreter (pip install slycot, or --slycot-dir DIR); skipped")
        return
    omega = np.logspace(-2, 3, 1000)
    print(f"slycot {STATE}: python {platform.python_version()}, numpy {np.__version__}, control "
          f"{control.__version__}; CPU time, best of {repeat}, interleaved")
    if STATE == "off":
        print("sigma (3x3), same 1000-point grid, [ms]   n   lqgltr  python-control  ratio  max rel diff")
        ratios: list[float] = []
        for n in sizes:
            G = random_stable(n, 3, 3, seed + n)
            (t_us, t_pc), (sv, ref) = _fair.interleaved_cpu(
                [lambda G=G: sigma(G, omega)[0], lambda G=G: control.singular_values_response(G, omega)], repeat)
            refm = np.asarray(ref.magnitude).reshape(3, -1).T
            diff = float(np.max(np.abs(sv - refm) / np.maximum(refm, 1e-300)))
            print(f"{'':40s}{n:4d} {1e3 * t_us:8.2f} {1e3 * t_pc:15.2f} {t_pc / t_us:6.1f}  {diff:.1e}")
            ratios.append(t_pc / t_us)
        print(f"  sigma speed-up over python-control (same grid): {min(ratios):.1f}-{max(ratios):.1f}x")
    print(f"disk margins SISO, slycot {STATE}, python-control at the density meeting |alpha diff| <= {ACCURACY:g}")
    print("  [ms]     n   lqgltr  python-control  grid N  ratio  alpha (lqgltr)  python-control - lqgltr")
    ratios = []
    for n in sizes:
        L = random_stable(n, 1, 1, seed + 1000 + n)
        t_us, t_pc, N, a, a_pc = disk_row(L, repeat)
        print(f"  {'':6s}{n:4d} {1e3 * t_us:8.2f} {1e3 * t_pc:15.2f} {N:7d} {t_pc / t_us:6.1f}  {a:14.6f}  {a_pc - a:+.1e}")
        ratios.append(t_pc / t_us)
    print(f"  disk_margins SISO ratio vs control.disk_margins at matched density (slycot {STATE}): "
          f"{min(ratios):.1f}-{max(ratios):.1f}x")
    if not sly:
        print("  multiloop (3x3) rows: control.disk_margins needs slycot for MIMO loops; none without it")
        return
    for n in ((40,) if quick else (40, 100)):
        L = random_stable(n, 3, 3, seed + 3040 if n == 40 else seed + 3000 + n)
        hist: list[str] = []
        t_us, t_pc, N, a, a_pc = disk_row(L, repeat, hist)
        print(f"  python-control's |alpha error| by density N (the grid / worst of its 4 phases): {', '.join(hist)}")
        print(f"disk margins 3x3 multiloop, n = {n}, slycot on: lqgltr {1e3 * t_us:.1f} ms, control.disk_margins "
              f"{1e3 * t_pc:.1f} ms at N = {N} (matched to {ACCURACY:g}: alpha {a:.6f} vs {a_pc:.6f}) -> ratio "
              f"{t_pc / t_us:.2f}x (goal >= 3x)")


def main(args: argparse.Namespace) -> int:
    if args.child_slycot:
        child(args.quick, args.seed)
        return 0
    print(f"bench_analysis: {_fair.machine_line()}")
    extra = (["--quick"] if args.quick else []) + ["--seed", str(args.seed)]
    return _fair.run_both_slycot_states(os.path.abspath(__file__), extra, sys.argv)


if __name__ == "__main__":
    raise SystemExit(main(ARGS))
