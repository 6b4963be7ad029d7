"""The REMUS leader + follower LQG/LTR design against the shared fair baseline, with and without slycot.

    python benchmarks/bench_design.py [--quick] [--slycot-dir DIR]

The reference is ``../shared/baselines/design_fair.py`` (imported from there, never copied; see
``benchmarks/_fair.py``): ``control.lqr``, 20 x ``control.lqe``, the frequency responses of all
frequencies at once ("modal" eigendecomposition or "batched" ``numpy.linalg.solve``), the recovery
error over 0.01-10 rad/s and the smallest rho meeting 0.15. lqgltr's counterpart is
``lqgltr.design_study(cfg, margins=False)`` of the paper's study with the script's setup: the
continuous design (no ``design_rate``), the recovery-error criterion, the script's weights and its
dummy column. Both run on *the same grid*: the baseline is given the frequencies of lqgltr's design
grid (400 points), and both must choose the same rho.

The script runs itself twice in fresh interpreters: once with slycot importable (installed, or
from ``--slycot-dir DIR`` / ``$LQGLTR_SLYCOT_DIR``, e.g. ``pip install --target DIR slycot``) and
once with ``import slycot`` blocked by a meta-path finder, so python-control's ``lqr``/``lqe``
take their SciPy path. Each run times lqgltr and both baseline variants interleaved, as CPU time
(best of N rounds), and prints ``ratio = baseline / lqgltr`` against the faster variant
(> 1: lqgltr is faster; issue 23's goal is >= 1.5 in both states).

Further rows, in the "off" run only (they do not involve slycot or python-control's Riccati path
beyond what they name):

* ``ltr(..., square_up="auto")`` on a random n = 100 plant (2 inputs, 3 outputs), 20 rho (goal <= 5 s);
* one ``kalman(..., check=False)`` (the per-rho filter of an LTR sweep) against ``control.lqe`` on
  random n = 5, 40, 100 plants (``--quick``: 5 and 40; the margins-table row only without ``--quick``), CPU time per call (the "on" run adds its SLICOT path).

BLAS runs on one thread (``OMP_NUM_THREADS=1`` unless set).
"""

from __future__ import annotations

import argparse
import os
import sys
from functools import partial

from _repo import ROOT  # noqa: F401 - first: this checkout's lqgltr on sys.path

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """The command line (parsed before the heavy imports, so ``--help`` is instant)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true",
                    help="3 interleaved rounds, the per-rho Kalman rows at n = 5 and 40, no margins-table row")
    ap.add_argument("--slycot-dir", help="a folder holding slycot (pip install --target DIR slycot) for the 'on' run")
    ap.add_argument("--child-slycot", choices=("on", "off"), help=argparse.SUPPRESS)
    return ap.parse_args(argv)


ARGS = parse_args() if __name__ == "__main__" else None

import _fair

STATE = _fair.child_slycot_state(sys.argv)  # blocks slycot before python-control is imported

import time
import warnings

import numpy as np


def fair_config(base):
    """The paper's study with ``design_fair``'s setup (continuous, error criterion, its Q and
    dummy column), so that lqgltr and the baseline compute the same result."""
    import yaml

    from lqgltr.config import parse_study

    path = _fair.ROOT / "studies" / "remus_platoon.yaml"
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    for p in data["plants"]:
        p.pop("design_rate", None)
        p["recovery"] = {"tol": base.TOL, "band": list(base.BAND)}
        p["Q"] = [float(base.Q[p["name"]][i, i]) for i in range(5)]
        p["R"] = [float(base.R[i, i]) for i in range(2)]
        p["W0"] = float(base.W0[0, 0])
        p["V"] = [float(base.V[i, i]) for i in range(3)]
        p["rho"] = {"start": float(base.RHO[0]), "stop": float(base.RHO[-1]), "num": int(base.RHO.size), "log": True}
        p["square_up"] = base.BD.tolist()
    for key in ("mission", "campaign", "calibration"):
        data.pop(key, None)
    return parse_study(data)


def design_vs_fair(repeat: int, tables: bool) -> None:
    _fair.shared_baselines()
    import design_fair as base

    from lqgltr.study import design_study

    warnings.simplefilter("ignore")
    cfg = fair_config(base)
    sd = design_study(cfg, margins=False)  # warm-up, and the grid both sides use
    omega = np.asarray(sd.plants[0].ltr.omega, dtype=float)
    assert all(np.array_equal(np.asarray(p.ltr.omega), omega) for p in sd.plants), "plants on different grids"
    ps = base.plants()
    base.run(omega, "modal", ps)
    base.run(omega, "batched", ps)
    (t_us, t_mod, t_bat), (ours, ref, _) = _fair.interleaved_cpu(
        [lambda: design_study(cfg, margins=False), lambda: base.run(omega, "modal", ps),
         lambda: base.run(omega, "batched", ps)], repeat)
    for p in ours.plants:
        r_base, e_base = ref[p.name]
        dev = float(np.max(np.abs(np.asarray(p.band_errors) - e_base)))  # both: the max over the band
        assert p.choice.rho == r_base, f"{p.name}: lqgltr rho {p.choice.rho} != baseline rho {r_base}"
        assert dev < 1e-9, f"{p.name}: recovery errors differ from the baseline's by {dev:.1e}"
        print(f"  {p.name}: rho {p.choice.rho:.4g} both; max |band recovery error difference| {dev:.1e}")
    t_base = min(t_mod, t_bat)
    print(f"design sweep, slycot {STATE}, {omega.size}-point grid, CPU best of {repeat}: design_study(margins=False) "
          f"{1e3 * t_us:.1f} ms, design_fair modal {1e3 * t_mod:.1f} ms, batched {1e3 * t_bat:.1f} ms "
          f"-> ratio {t_base / t_us:.2f}x vs design_fair (slycot {STATE}; goal >= 1.5x)")
    if not tables:
        return
    t_full, _ = _fair.interleaved_cpu([lambda: design_study(cfg)], max(1, repeat // 2))
    print(f"  with the margins tables (design_study(cfg), what `design` and `report` add): {1e3 * t_full[0]:.1f} ms CPU")


def big_square_up() -> None:
    from lqgltr.design import lqr, ltr

    rng = np.random.default_rng(0)
    n, m, p = 100, 2, 3
    A = rng.standard_normal((n, n)) / np.sqrt(n) - 1.5 * np.eye(n)
    B, C = rng.standard_normal((n, m)), rng.standard_normal((p, n))
    F = lqr(A, B, np.eye(n), np.eye(m)).K
    t0 = time.process_time()
    res = ltr((A, B, C), F, np.eye(n), np.eye(p), np.logspace(-2, 6, 20))
    t = time.process_time() - t0
    print(f"ltr(square_up='auto'), random n = 100, 20 rho: {t:.2f} s CPU (goal <= 5 s); "
          f"recovery error {res.recovery_error[0]:.3f} -> {res.recovery_error[-1]:.4f}")


def per_rho_kalman(sizes: tuple[int, ...]) -> None:
    import control

    from lqgltr.design.riccati import kalman

    sly = _fair.have_slycot()
    rng = np.random.default_rng(0)
    print(f"per-rho Kalman filter, slycot {STATE}, CPU time per call [ms] (median of 5 x 10 calls)")
    print("     n   kalman(check=False)   control.lqe (SciPy)   ratio" + ("   control.lqe (slycot)   ratio" if sly else ""))
    for n in sizes:
        A = rng.standard_normal((n, n)) / np.sqrt(n) - 1.5 * np.eye(n)
        C = rng.standard_normal((3, n))
        W, V, G = np.eye(n), np.eye(3), np.eye(n)

        def per_call(fn):
            fn()
            runs = []
            for _ in range(5):
                t0 = time.process_time()
                for _ in range(10):
                    fn()
                runs.append((time.process_time() - t0) / 10 * 1e3)
            return float(np.median(runs))

        ours_ms = per_call(partial(kalman, A, C, W=W, V=V, check=False))
        base_ms = per_call(partial(control.lqe, A, G, C, W, V, method="scipy"))
        L_ours = kalman(A, C, W=W, V=V, check=False).L
        L_base = np.asarray(control.lqe(A, G, C, W, V, method="scipy")[0])
        assert np.allclose(L_ours, L_base, rtol=1e-6, atol=1e-9), "kalman and control.lqe disagree"
        line = f"  {n:4d}   {ours_ms:19.2f}   {base_ms:19.2f}   {base_ms / ours_ms:4.2f}x"
        if sly:
            sly_ms = per_call(partial(control.lqe, A, G, C, W, V, method="slycot"))
            line += f"   {sly_ms:20.2f}   {sly_ms / ours_ms:4.2f}x"
        print(line)
    print("  ratio = control.lqe time / kalman time (> 1: kalman is faster); the same gains to 1e-6")


def child(quick: bool) -> None:
    sly = _fair.have_slycot()
    if (STATE == "on") != sly:
        print(f"slycot {STATE}: not available in this interpreter (pip install slycot, or --slycot-dir DIR); skipped")
        return
    design_vs_fair(3 if quick else 15, tables=not quick)
    per_rho_kalman((5, 40) if quick else (5, 40, 100))
    if STATE == "off":
        big_square_up()


def main(args: argparse.Namespace) -> int:
    if STATE is not None:
        child(args.quick)
        return 0
    print(f"bench_design: {_fair.machine_line()}")
    return _fair.run_both_slycot_states(os.path.abspath(__file__), ["--quick"] if args.quick else [], sys.argv)


if __name__ == "__main__":
    raise SystemExit(main(ARGS))
