"""Time of the full REMUS leader + follower LQG/LTR design against a python-control baseline.

    python benchmarks/bench_design.py            # everything below, one run each
    python benchmarks/bench_design.py --quick    # sections 2 to 5 (no per-frequency loop of section 1)

Sections (each a ratio or a wall time on this machine, one process, interleaved):

1. ``ltr`` of the two REMUS plants vs the per-frequency python-control loop (below);
2. ``design_study`` of the paper's study (``margins=False``, what ``simulate`` needs, and with
   the margins tables) vs ``benchmarks/baseline_design_pycontrol.py`` (issue 14's by-hand
   baseline: ``lqe`` + ``ss`` + ``singular_values_response``), as a ratio;
3. a discrete leader + follower design at 10 Hz with a 20-value rho sweep (``c2d`` + ``ltr``) vs
   the same by hand with ``control.dlqr`` / ``control.dlqe`` (baseline script ``--discrete``);
4. ``ltr(..., square_up="auto")`` on a random n = 100 plant (2 inputs, 3 outputs), 20 rho
   (goal <= 5 s);
5. the per-rho work: one ``kalman(..., check=False)`` call (what an LTR sweep makes per rho; the
   detectability test runs once per sweep) vs ``control.lqe`` on random n = 5, 40, 100 plants
   with 3 outputs, CPU time per call: against python-control's default solver (SciPy's
   ``solve_continuous_are``, what ``pip install control`` gives) and, when slycot is installed,
   against its SLICOT SB02MD path.

Each design: LQR target (Q, R of ``studies/remus_platoon.yaml``), automatic square-up, a
20-value rho sweep (1e-2 .. 1e6) of Kalman filters with the fictitious noise rho*Bbar*Bbar^T,
the compensators and the recovery error over the design frequency grid (``lqgltr.ltr``).

Baseline ("python-control loop"): the same sweep written the straightforward way with
python-control 0.10 -- ``control.lqr`` for the target, ``control.lqe`` for every filter,
``control.ss`` compensators and loops built with ``*`` (series), and the loop frequency
responses evaluated one frequency at a time by calling the StateSpace objects in a Python loop,
then the same recovery error. The baseline reuses our dummy column (python-control has no
square-up), so its time excludes squaring-up while ours includes it. Both are run in this
process on the same grid and their recovery errors are compared.

BLAS threads are pinned to one (``OMP_NUM_THREADS=1`` unless set): for 5-state problems
multithreaded LAPACK calls are 10-20x slower on a loaded machine.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import time

import control
import numpy as np

from lqgltr.augment import augment_follower, augment_leader
from lqgltr.design import lqr, ltr
from lqgltr.remus import paper_model

RHO = np.logspace(-2, 6, 20)
R = np.diag([0.04, 17.75])
W0 = 1e-6 * np.eye(5)
V = np.diag([1e-4, 7.615e-5, 1e-2])
Q = {"leader": np.diag([0, 0, 0, 32.8, 4.0]), "follower": np.diag([0, 0, 0, 32.8, 1.0])}


def plants() -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    out = {}
    for name, aug in (("leader", augment_leader), ("follower", augment_follower)):
        P = aug(paper_model()).plant
        out[name] = tuple(np.asarray(M, dtype=float) for M in (P.A, P.B, P.C))
    return out


def ours(A, B, C, q):
    F = lqr(A, B, q, R).K
    return ltr((A, B, C), F, W0, V, RHO)


def baseline(A, B, C, q, Bd, omega):
    K, _, _ = control.lqr(A, B, q, R)
    Bb = np.hstack([B, Bd])
    P = control.ss(A, B, C, 0)
    LT = control.ss(A, B, K, 0)
    errs = []
    for r in RHO:
        L, _, _ = control.lqe(A, np.eye(5), C, W0 + r * (Bb @ Bb.T), V)
        Kc = control.ss(A - B @ K - L @ C, L, K, 0)
        loop = Kc * P
        e = 0.0
        for w in omega:
            lt = np.asarray(LT(1j * w))
            lr = np.asarray(loop(1j * w))
            E = (lt - lr) @ np.linalg.inv(np.eye(2) + lt)
            e = max(e, np.linalg.svd(E, compute_uv=False)[0])
        errs.append(e)
    return np.array(errs)


def best_of(fn, repeat: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main() -> None:
    ps = plants()
    ours(*ps["leader"], Q["leader"])  # warm-up (imports, caches)
    t_ours = {}
    results = {}
    for name, (A, B, C) in ps.items():
        t_ours[name], results[name] = best_of(lambda A=A, B=B, C=C, q=Q[name]: ours(A, B, C, q), 5)
    t_base = {}
    for name, (A, B, C) in ps.items():
        res = results[name]
        t_base[name], errs = best_of(
            lambda A=A, B=B, C=C, q=Q[name], res=res: baseline(A, B, C, q, res.dummy_columns, res.omega), 1
        )
        dev = np.max(np.abs(errs - res.recovery_error) / np.maximum(res.recovery_error, 1e-12))
        print(f"{name:9s} grid {res.omega.size} pts, {RHO.size} rho; recovery error "
              f"{res.recovery_error[0]:.3f} -> {res.recovery_error[-1]:.4f}; "
              f"max rel. difference to baseline {dev:.1e}")
    total_o, total_b = sum(t_ours.values()), sum(t_base.values())
    print()
    print(f"{'design':9s} {'lqgltr [s]':>11s} {'python-control loop [s]':>24s} {'speed-up':>9s}")
    for name in ps:
        print(f"{name:9s} {t_ours[name]:11.3f} {t_base[name]:24.3f} {t_base[name] / t_ours[name]:8.1f}x")
    print(f"{'total':9s} {total_o:11.3f} {total_b:24.3f} {total_b / total_o:8.1f}x")
    print("\nours: LQR + square-up (4 candidates) + 20 Kalman filters + compensators + vectorized "
          "recovery errors; baseline: control.lqr/lqe + StateSpace calls per frequency "
          "(our dummy column, no square-up).")


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def _baseline_setup(path, base):
    """The paper's study with the baseline script's setup, so both compute the same result: the
    continuous design (no ``design_rate``), the recovery-error criterion, the baseline's weights
    and its dummy column. The committed study designs at 10 Hz and picks rho by disk margin,
    which the by-hand script does not do (its discrete variant is timed below)."""
    import yaml

    from lqgltr.config import parse_study

    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    for p in data["plants"]:
        p.pop("design_rate", None)
        p["recovery"] = {k: v for k, v in p["recovery"].items() if k in ("tol", "band")}
        p["Q"] = [float(base.Q[p["name"]][i, i]) for i in range(5)]
        p["square_up"] = base.BD.tolist()
    for key in ("mission", "campaign", "calibration"):
        data.pop(key, None)
    return parse_study(data)


def study_vs_baseline() -> None:
    import warnings
    from pathlib import Path

    import baseline_design_pycontrol as base

    from lqgltr.design import c2d
    from lqgltr.study import design_study

    warnings.simplefilter("ignore")
    cfg = _baseline_setup(Path(__file__).parents[1] / "studies" / "remus_platoon.yaml", base)
    design_study(cfg, margins=False)  # warm-up
    t_nomarg, sd = _timed(lambda: design_study(cfg, margins=False))
    t_base, ref = _timed(lambda: base.run(False))
    t_full, _ = _timed(lambda: design_study(cfg))
    for p in sd.plants:
        print(f"  {p.name}: lqgltr rho {p.choice.rho:.4g}, baseline rho {ref[p.name][0]:.4g}")
    print(f"design_study (margins=False) {t_nomarg:.3f} s, with margins tables {t_full:.3f} s; "
          f"python-control by hand {t_base:.3f} s -> ratio {t_base / t_nomarg:.1f}x "
          f"({t_base / t_full:.2f}x with the margins tables)")
    # discrete, 10 Hz, 20 rho
    ps = plants()

    def ours_discrete():
        out = {}
        for name, (A, B, C) in ps.items():
            Pd = c2d(control.ss(A, B, C, 0), base.DT)
            F = lqr(Pd, Q[name], R)
            out[name] = ltr(Pd, F, W0 * base.DT, V / base.DT, RHO, square_up=base.BD)
        return out

    ours_discrete()
    t_d, _ = _timed(ours_discrete)
    t_db, _ = _timed(lambda: base.run(True))
    print(f"discrete 10 Hz leader + follower, 20 rho: lqgltr {t_d:.3f} s, control.dlqr/dlqe by hand "
          f"{t_db:.3f} s -> ratio {t_db / t_d:.1f}x")


def big_square_up() -> None:
    rng = np.random.default_rng(0)
    n, m, p = 100, 2, 3
    A = rng.standard_normal((n, n)) / np.sqrt(n) - 1.5 * np.eye(n)
    B, C = rng.standard_normal((n, m)), rng.standard_normal((p, n))
    F = lqr(A, B, np.eye(n), np.eye(m)).K
    t, res = _timed(lambda: ltr((A, B, C), F, np.eye(n), np.eye(p), np.logspace(-2, 6, 20)))
    print(f"ltr(square_up='auto'), random n = 100, 20 rho: {t:.2f} s (goal <= 5 s); "
          f"recovery error {res.recovery_error[0]:.3f} -> {res.recovery_error[-1]:.4f}")


def per_rho_kalman() -> None:
    import control

    from lqgltr.design.riccati import kalman

    try:
        import slycot  # noqa: F401
        have_slycot = True
    except ImportError:
        have_slycot = False
    rng = np.random.default_rng(0)
    print("per-rho Kalman filter, CPU time per call [ms] (median of 5 x 10 calls)")
    print("     n   kalman(check=False)   control.lqe (SciPy)   ratio" + ("   control.lqe (slycot)   ratio" if have_slycot else ""))
    for n in (5, 40, 100):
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

        ours_ms = per_call(lambda: kalman(A, C, W=W, V=V, check=False))
        base_ms = per_call(lambda: control.lqe(A, G, C, W, V, method="scipy"))
        L_ours = kalman(A, C, W=W, V=V, check=False).L
        L_base = np.asarray(control.lqe(A, G, C, W, V, method="scipy")[0])
        assert np.allclose(L_ours, L_base, rtol=1e-6, atol=1e-9), "kalman and control.lqe disagree"
        line = f"  {n:4d}   {ours_ms:19.2f}   {base_ms:19.2f}   {base_ms / ours_ms:4.2f}x"
        if have_slycot:
            sly_ms = per_call(lambda: control.lqe(A, G, C, W, V, method="slycot"))
            line += f"   {sly_ms:20.2f}   {sly_ms / ours_ms:4.2f}x"
        print(line)
    print("ratio = control.lqe time / kalman time (> 1: kalman is faster); the same gains to 1e-6")


if __name__ == "__main__":
    import sys

    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    quick = "--quick" in sys.argv
    if not quick:  # the per-frequency python-control loop alone takes 20-50 s
        main()
    study_vs_baseline()
    big_square_up()
    per_rho_kalman()
