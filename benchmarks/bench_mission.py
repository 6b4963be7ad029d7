"""Mission simulator throughput vs python-control, the compiled vs the numba kernel, and the
time of the six Table 1 missions.

    python benchmarks/bench_mission.py [--quick]

Throughput = simulated vehicle-seconds per wall-clock second. The python-control reference is
``control.input_output_response`` on the same closed loop — leader plant (2.1) with the NED
kinematics and LOS steering to a waypoint (eq. 3.1), the leader's LTR compensator (continuous,
as python-control has no sampled hold in a nonlinear interconnection) and the e_x0 integrator —
over 120 s of simulated time, one vehicle per call (adaptive RK45 and LSODA, best of 3, the faster one counts). Ours: a
batch of 100 Monte Carlo runs of the 3-vehicle multi_swap mission with current, and a batch of
100 single-vehicle missions (the same loop as the reference, plus guidance and sensor).

Kernels: the ahead-of-time compiled C kernel (``lqgltr.mission.native``, built by ``pip
install``) against the numba kernel (``lqgltr.mission.kernel``) on the same 32-run multi_swap
batch with current, kernel call only (outputs allocated and split over threads as a batch
does), interleaved A B A B in this process, median of 3; the outputs must be bitwise equal.
``--quick``: 20-run batches, one repeat, RK45 only for python-control, 16-run kernel batches.
"""

from __future__ import annotations

import argparse
import time

import control
import numpy as np

from lqgltr import remus
from lqgltr.mission import MissionSpec, kernel, native, run_batch, run_table1
from lqgltr.mission import batch as mission_batch
from lqgltr.mission import setup as mission_setup
from lqgltr.mission import simulate as mission_simulate
from lqgltr.mission.mines import mine_field
from lqgltr.mission.reference import reference_controllers
from lqgltr.mission.streams import run_seed_sequences, stream_states


def python_control_rate(ctl, T: float = 120.0, method: str = "RK45") -> float:
    sys = remus.paper_model()
    A, B = np.asarray(sys.A), np.asarray(sys.B)
    K = ctl.leader
    AK, BK, CK = np.asarray(K.A), np.asarray(K.B), np.asarray(K.C)[:2]
    nk = AK.shape[0]

    def f(t, x, u, params):
        psi, X, Y, e0 = x[3], x[4], x[5], x[6]
        xk = x[7:]
        psid = np.arctan2(200.0 - Y, 1000.0 - X)
        y = np.array([x[0], (psi - psid + np.pi) % (2 * np.pi) - np.pi, e0])
        uc = -(CK @ xk)
        uc = np.array([np.clip(uc[0], -8.718, 20 - 8.718), np.clip(uc[1], -0.2374, 0.2374)])
        dx = A @ x[0:4] + B @ uc
        u_abs = 1.5 + x[0]
        dX = u_abs * np.cos(psi) - x[1] * np.sin(psi)
        dY = u_abs * np.sin(psi) + x[1] * np.cos(psi)
        return np.concatenate([dx, [dX, dY, -x[0]], AK @ xk + BK @ y])

    io = control.nlsys(f, None, inputs=0, states=7 + nk, outputs=7 + nk)
    t = np.arange(0, T, 0.1)
    x0 = np.zeros(7 + nk)
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        control.input_output_response(io, t, 0, x0, solve_ivp_method=method)
        best = min(best, time.perf_counter() - t0)
    return T / best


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


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="smaller batches, one repeat")
    args = ap.parse_args(argv)
    nb, rep = (20, 1) if args.quick else (100, 2)
    ctl = reference_controllers()
    spec = MissionSpec(field_length=100.0, field_width=405.0, mine_count=20)
    run_batch(spec, ctl, "multi_swap", True, [0])  # compile / warm up
    kernel_comparison(ctl, spec, 32, 5 if args.quick else 9)  # median of interleaved calls: one call is noise
    seeds = list(range(nb))
    wall = np.inf
    for _ in range(rep):
        t0 = time.perf_counter()
        b = run_batch(spec, ctl, "multi_swap", True, seeds)
        wall = min(wall, time.perf_counter() - t0)
    sim_s = sum(m["t_total_min"] * 60.0 for m in b.metrics) * 3
    ours = sim_s / wall
    seeds1 = list(range(nb))
    t0 = time.perf_counter()
    b1 = run_batch(spec, ctl, "single", False, seeds1)
    wall1 = time.perf_counter() - t0
    ours1 = sum(m["t_total_min"] * 60.0 for m in b1.metrics) / wall1
    rates = {m: python_control_rate(ctl, method=m) for m in (("RK45",) if args.quick else ("RK45", "LSODA"))}
    ref = max(rates.values())
    print(f"lqgltr.mission batch of {nb} x 3 vehicles: {sim_s:.0f} vehicle-s in {wall:.2f} s -> {ours:,.0f} vehicle-s/s")
    print("python-control input_output_response (1 vehicle, best of 3): "
          + ", ".join(f"{m} {r:,.0f}" for m, r in rates.items()) + " vehicle-s/s; the faster is the reference")
    print(f"lqgltr.mission batch of {nb} x 1 vehicle (single, the reference's loop): {ours1:,.0f} vehicle-s/s")
    print(f"ratio (3-vehicle batch / python-control): {ours / ref:,.0f}x; (1-vehicle batch): {ours1 / ref:,.0f}x")
    t0 = time.perf_counter()
    res = run_table1(MissionSpec(), ctl, 0)
    print(f"six Table 1 missions: {time.perf_counter() - t0:.2f} s")
    for r in res.to_json_dict()["table1"]:
        print(f"  {r['scenario']:10s} current={r['current']!s:5s} t_total={r['t_total_min']:.1f} min sigma_tr={np.round(r['sigma_tr'], 2)}")


if __name__ == "__main__":
    main()
