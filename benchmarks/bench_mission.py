"""The mission kernel against fair plain-Python baselines, the compiled vs the numba kernel, its
physical floor, and the time of the six Table 1 missions.

    python benchmarks/bench_mission.py [--quick]

Throughput = simulated vehicle-seconds per CPU second (``time.process_time``: all threads of the
process; CPU time is what a shared machine does not inflate). The closed loop of the baselines:
the leader plant (2.1) with the NED kinematics, LOS steering to a waypoint (eq. 3.1), actuator
saturation, the leader's LTR compensator and the e_x0 integrator, over 120 s of simulated time.
Baselines, written the way a competent numpy/scipy user would write them (no python-control
``nlsys`` layer, one function evaluation per right-hand side):

* ``scipy.integrate.solve_ivp(..., method="LSODA")`` on that loop with the continuous
  compensator, one vehicle per call (LSODA: the faster of LSODA/RK45 for this loop);
* a numpy-batched RK4: the whole batch of vehicles as one ``(N, 11)`` array, the compensator
  sampled at 10 Hz (zero-order hold, as the mission runs it), RK4 at the mission's 0.1 s step.

Ours: ``run_batch`` of ``N`` single-vehicle missions (the same loop, plus the mission's guidance
over the whole lawn-mower path, the sensor noise, the mine detections and the metrics: more work
than the baselines), and a 3-vehicle multi_swap batch with current for scale.

Physical floor: the kernel must evaluate, per vehicle and RK4 step, the glibc ``sin``/``cos`` of
the heading at each of the 4 RK4 stages and an ``atan2`` for the guidance (bit-reproducible
numbers rule out vectorized approximations); ``floor_ns`` times those calls in a small C loop
compiled here (skipped without a C compiler) and prints the kernel's ns per vehicle-step beside it.

Kernels: the compiled C kernel (``lqgltr.mission.native``) against the numba kernel on the same
32-run multi_swap batch with current, kernel call only, interleaved, median; outputs bitwise
equal. ``--quick``: 20-run batches, 16-run kernel batches, one repeat.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import tempfile
import time

from _repo import ROOT  # noqa: F401 - first: this checkout's lqgltr on sys.path


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """The command line (parsed before the heavy imports, so ``--help`` is instant)."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="smaller batches, one repeat")
    return ap.parse_args(argv)


ARGS = parse_args() if __name__ == "__main__" else None

import numpy as np
import scipy.linalg as sla
from scipy.integrate import solve_ivp

from lqgltr import remus
from lqgltr.mission import MissionSpec, kernel, native, run_batch, run_table1
from lqgltr.mission import batch as mission_batch
from lqgltr.mission import setup as mission_setup
from lqgltr.mission import simulate as mission_simulate
from lqgltr.mission.mines import mine_field
from lqgltr.mission.reference import reference_controllers
from lqgltr.mission.streams import run_seed_sequences, stream_states

T_SIM = 120.0
WAYPOINT = (1000.0, 200.0)
U_TRIM, THRUST_TRIM, RUDDER_MAX = 1.5, 8.718, 0.2374


def _loop(ctl):
    sys = remus.paper_model()
    A, B = np.asarray(sys.A, float), np.asarray(sys.B, float)
    K = ctl.leader
    return A, B, np.asarray(K.A, float), np.asarray(K.B, float), np.asarray(K.C, float)[:2]


def lsoda_rate(ctl, T: float = T_SIM) -> float:
    """Vehicle-s per CPU-s of ``solve_ivp`` LSODA on the continuous closed loop, one vehicle."""
    A, B, AK, BK, CK = _loop(ctl)
    nk = AK.shape[0]

    def f(t, x):
        psi, X, Y, e0 = x[3], x[4], x[5], x[6]
        xk = x[7:]
        psid = np.arctan2(WAYPOINT[1] - Y, WAYPOINT[0] - X)
        y = np.array([x[0], (psi - psid + np.pi) % (2 * np.pi) - np.pi, e0])
        uc = -(CK @ xk)
        uc = np.array([min(max(uc[0], -THRUST_TRIM), 20 - THRUST_TRIM), min(max(uc[1], -RUDDER_MAX), RUDDER_MAX)])
        dx = A @ x[0:4] + B @ uc
        u_abs = U_TRIM + x[0]
        c, s = np.cos(psi), np.sin(psi)
        return np.concatenate([dx, [u_abs * c - x[1] * s, u_abs * s + x[1] * c, -x[0]], AK @ xk + BK @ y])

    x0 = np.zeros(7 + nk)
    t_eval = np.arange(0, T, 0.1)
    best = np.inf
    for _ in range(3):
        t0 = time.process_time()
        sol = solve_ivp(f, (0.0, T), x0, method="LSODA", t_eval=t_eval, rtol=1e-6, atol=1e-9)
        best = min(best, time.process_time() - t0)
    assert sol.success
    return T / best


def rk4_batch_rate(ctl, n: int, T: float = T_SIM, dt: float = 0.1) -> float:
    """Vehicle-s per CPU-s of a numpy-batched RK4 of ``n`` vehicles, compensator sampled at 10 Hz."""
    A, B, AK, BK, CK = _loop(ctl)
    nk = AK.shape[0]
    # zero-order hold of the compensator (Franklin, Powell & Workman 1998, sec. 4.3.3)
    Mz = sla.expm(np.block([[AK, BK], [np.zeros((BK.shape[1], nk + BK.shape[1]))]]) * dt)
    Ad, Bd = Mz[:nk, :nk], Mz[:nk, nk:]
    rng = np.random.default_rng(0)
    x = np.zeros((n, 7))
    x[:, 3] = 0.1 * rng.standard_normal(n)
    xk = np.zeros((n, nk))
    lo, hi = np.array([-THRUST_TRIM, -RUDDER_MAX]), np.array([20 - THRUST_TRIM, RUDDER_MAX])

    def f(x, uc):
        psi = x[:, 3]
        u_abs = U_TRIM + x[:, 0]
        c, s = np.cos(psi), np.sin(psi)
        dx = np.empty_like(x)
        dx[:, :4] = x[:, :4] @ A.T + uc @ B.T
        dx[:, 4] = u_abs * c - x[:, 1] * s
        dx[:, 5] = u_abs * s + x[:, 1] * c
        dx[:, 6] = -x[:, 0]
        return dx

    steps = round(T / dt)
    t0 = time.process_time()
    for _ in range(steps):
        psid = np.arctan2(WAYPOINT[1] - x[:, 5], WAYPOINT[0] - x[:, 4])
        y = np.stack([x[:, 0], (x[:, 3] - psid + np.pi) % (2 * np.pi) - np.pi, x[:, 6]], axis=1)
        uc = np.clip(-(xk @ CK.T), lo, hi)
        xk = xk @ Ad.T + y @ Bd.T
        k1 = f(x, uc)
        k2 = f(x + 0.5 * dt * k1, uc)
        k3 = f(x + 0.5 * dt * k2, uc)
        k4 = f(x + dt * k3, uc)
        x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    cpu = time.process_time() - t0
    assert np.all(np.isfinite(x))
    return n * T / cpu


_FLOOR_C = r"""
#include <math.h>
#include <stdio.h>
#include <time.h>
int main(void) {
    volatile double sink = 0.0; double x = 0.1, acc = 0.0; const long n = 4000000;
    struct timespec a, b;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &a);
    for (long i = 0; i < n; i++) { double psi = x + 1e-7 * (double)i; acc += cos(psi) + sin(psi); }
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &b);
    double t_sc = ((b.tv_sec - a.tv_sec) * 1e9 + (b.tv_nsec - a.tv_nsec)) / n;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &a);
    for (long i = 0; i < n; i++) { acc += atan2(200.0 - 1e-5 * (double)i, 1000.0 - x * (double)i); }
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &b);
    double t_at = ((b.tv_sec - a.tv_sec) * 1e9 + (b.tv_nsec - a.tv_nsec)) / n;
    sink = acc;
    printf("%.3f %.3f\n", t_sc, t_at);
    return sink == 12345.0;
}
"""


def floor_ns() -> tuple[float, float] | None:
    """ns per glibc ``sin``+``cos`` pair and per ``atan2`` (CPU time, compiled with -O2), or None."""
    cc = os.environ.get("CC", "cc")
    with tempfile.TemporaryDirectory() as d:
        src, exe = os.path.join(d, "floor.c"), os.path.join(d, "floor")
        with open(src, "w", encoding="ascii") as fh:
            fh.write(_FLOOR_C)
        try:
            subprocess.run([cc, "-O2", "-ffp-contract=off", src, "-o", exe, "-lm"], check=True, capture_output=True)
            out = subprocess.run([exe], capture_output=True, text=True, check=True).stdout.split()
        except (OSError, subprocess.CalledProcessError):
            return None
    return float(out[0]), float(out[1])


def kernel_comparison(ctl, spec: MissionSpec, runs: int, repeat: int) -> None:
    """Compiled vs numba kernel on one batch, interleaved; identical outputs checked."""
    if not native.available():
        print("compiled kernel not built (pip install . builds it): numba kernel only")
        return
    su = mission_batch.scenario_setup(spec, ctl, "multi_swap")
    seqs = run_seed_sequences(list(range(runs)))
    mines = mine_field(spec, seqs)
    x0 = np.repeat(mission_setup.initial_state(spec, su, su.path.follower_side[0])[None], runs, axis=0)
    rec_every = round(spec.record_dt / spec.controller_period)

    def go(sim):
        t0 = time.perf_counter()
        out = mission_simulate.simulate_runs(spec, ctl, su, x0, True, stream_states(seqs), mines, su.n_steps, rec_every, sim=sim)
        return time.perf_counter() - t0, out

    sims = {"numba": kernel.simulate, "compiled": native.simulate}
    for sim in sims.values():
        go(sim)  # load / compile
    times: dict[str, list[float]] = {k: [] for k in sims}
    outs = {}
    for _ in range(repeat):
        for k, sim in sims.items():
            t, outs[k] = go(sim)
            times[k].append(t)
    same = all(np.array_equal(getattr(outs["numba"], f).view(np.uint8), getattr(outs["compiled"], f).view(np.uint8))
               for f in outs["numba"]._fields)
    tn, tc = (float(np.median(times[k])) for k in ("numba", "compiled"))
    print(f"kernel, {runs} runs x 3 vehicles (multi_swap, current): compiled {tc:.3f} s, numba {tn:.3f} s "
          f"-> compiled / numba time ratio {tc / tn:.2f} (goal <= 1.2); outputs bitwise equal: {same}")


def main(args: argparse.Namespace) -> int:
    nb, rep = (20, 1) if args.quick else (100, 2)
    ctl = reference_controllers()
    spec = MissionSpec(field_length=100.0, field_width=405.0, mine_count=20)
    run_batch(spec, ctl, "multi_swap", True, [0])  # load / warm up
    kernel_comparison(ctl, spec, 16 if args.quick else 32, 5 if args.quick else 9)

    def cpu_rate(scenario: str, current: bool, vehicles: int) -> tuple[float, float]:
        best, steps = np.inf, 0.0
        for _ in range(rep):
            t0 = time.process_time()
            b = run_batch(spec, ctl, scenario, current, list(range(nb)))
            best = min(best, time.process_time() - t0)
        sim_s = sum(m["t_total_min"] * 60.0 for m in b.metrics) * vehicles
        steps = sim_s / spec.dt
        return sim_s / best, best / steps * 1e9

    ours1, ns1 = cpu_rate("single", False, 1)
    ours3, ns3 = cpu_rate("multi_swap", True, 3)
    lsoda = lsoda_rate(ctl)
    rk4 = rk4_batch_rate(ctl, nb)
    print(f"lqgltr.mission run_batch, {nb} single-vehicle missions: {ours1:,.0f} vehicle-s per CPU-s "
          f"({ns1:.0f} ns per vehicle-step, metrics and sensors included); {nb} x 3 vehicles multi_swap with "
          f"current: {ours3:,.0f} ({ns3:.0f} ns per vehicle-step)")
    print(f"baselines (same closed loop, 120 s): solve_ivp LSODA {lsoda:,.0f} vehicle-s per CPU-s; "
          f"numpy-batched RK4 ({nb} vehicles, 10 Hz ZOH compensator, 0.1 s step) {rk4:,.0f}")
    print(f"ratio vs solve_ivp LSODA (1-vehicle loop): {ours1 / lsoda:,.1f}x; vs numpy-batched RK4 of {nb}: "
          f"{ours1 / rk4:,.1f}x (CPU time)")
    fl = floor_ns()
    if fl is None:
        print("physical floor: no C compiler, not measured")
    else:
        sc, at = fl
        floor = 4 * sc + at
        print(f"physical floor (glibc, per vehicle-step: 4 sin+cos {sc:.1f} ns each, 1 atan2 {at:.1f} ns): "
              f"{floor:.0f} ns; the kernel's single-vehicle missions {ns1:.0f} ns per vehicle-step = "
              f"{ns1 / floor:.1f}x the floor (ratio kernel / floor)")
    t0 = time.perf_counter()
    res = run_table1(MissionSpec(), ctl, 0)
    print(f"six Table 1 missions: {time.perf_counter() - t0:.2f} s")
    for r in res.to_json_dict()["table1"]:
        print(f"  {r['scenario']:10s} current={r['current']!s:5s} t_total={r['t_total_min']:.1f} min sigma_tr={np.round(r['sigma_tr'], 2)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(ARGS))
