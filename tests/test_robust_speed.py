"""The cuts of issue 23 leave every result as it was: each shortcut against the computation it
replaces (docs/robust.md, "The same numbers for less CPU")."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_robust import _two_mass

import lqgltr
import lqgltr.analysis.robust_mu as rm
from lqgltr.analysis.mu import _mu_upper_batch, _mu_upper_peak
from lqgltr.analysis.robust_search import _best_starts, _starts, crossing, pieces
from lqgltr.lti import FreqResponse


def _random_loop(seed: int, m: int):
    """A stable 3-state system with ``m`` rank-one parameters, one of them rational (feedthrough
    in the LFT), so that some directions cross the boundary within the search range."""
    rng = np.random.default_rng(seed)
    A0 = rng.standard_normal((3, 3))
    A0 -= (np.max(np.linalg.eigvals(A0).real) + 0.5) * np.eye(3)
    p = [lqgltr.ureal(f"p{i}", 1.0, percent=40) for i in range(m)]
    A = lqgltr.umat(A0) + (1 / p[0]) * np.outer(rng.standard_normal(3), rng.standard_normal(3))
    for x in p[1:]:
        A = A + x * np.outer(rng.standard_normal(3), rng.standard_normal(3))
    return lqgltr.uss(A, np.eye(3)[:, :1], np.eye(3)[:1], 0)


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 10_000), m=st.integers(1, 5), count=st.integers(1, 3))
def test_best_starts_are_the_head_of_every_start_bisected_and_sorted(seed, m, count):
    """The pruned vertex scoring of the eigenvalue sweep gives exactly the first entries of the
    list the search used to build: every start's crossing (same samples and width), stably sorted."""
    P = pieces(_random_loop(seed, m))
    starts = _starts(m)
    t_max = 6.0
    full = sorted(((crossing(P, d, t_max, samples=16, rtol=1e-4), i) for i, d in enumerate(starts)),
                  key=lambda x: x[0])
    want = [(t, i) for t, i in full if math.isfinite(t)][:count]
    got = _best_starts(P, starts, t_max, count)
    assert [t for t, _ in got] == [t for t, _ in want]  # the same floats, not approximately
    ids = {id(d): i for i, d in enumerate(starts)}
    assert [ids[id(d)] for _, d in got] == [i for _, i in want]


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), k=st.integers(1, 90), m=st.integers(2, 5))
def test_peak_of_the_optimized_complex_mu_is_the_full_curves(seed, k, m):
    rng = np.random.default_rng(seed)
    M = rng.standard_normal((k, m, m)) + 1j * rng.standard_normal((k, m, m))
    M *= np.exp(rng.uniform(-3, 3, (k, 1, 1)))
    assert _mu_upper_peak(M) == float(np.max(_mu_upper_batch(M)[0]))


def test_robstab_runs_ab13md_at_the_witness_frequency_once(monkeypatch):
    """The witness frequency's seed is taken by the screen: AB13MD runs on that matrix once (the
    seed's), and the recorded value there is the seed's (MathWorks' two-mass example)."""
    T = _two_mass()
    seen: list[bytes] = []
    inner = rm._ab13md

    def counted(M, s):
        seen.append(np.ascontiguousarray(M).tobytes())
        return inner(M, s)

    monkeypatch.setattr(rm, "_ab13md", counted)
    r = lqgltr.robstab(T)
    assert math.isfinite(r.critical_frequency) and r.verified
    Pc = pieces(T)
    Mw = FreqResponse(Pc.A, Pc.Bw, Pc.Cz, Pc.Dzw, Pc.dt)(np.array([r.critical_frequency]))[0]
    assert seen.count(np.ascontiguousarray(Mw).tobytes()) == 1
    i = int(np.flatnonzero(r.omega == r.critical_frequency)[0])
    assert r.mu_upper[i] == rm.mu_upper(Mw, rm.Structure(Pc.q, reps=Pc.reps))
    # the published numbers stay (tests/test_robust.py has the full check)
    assert r.upper == pytest.approx(2.8864, abs=1e-4) and r.critical_frequency == pytest.approx(575.0339, abs=1e-3)


def test_uss_parts_are_computed_once_and_matrices_at_is_usubs():
    P = _random_loop(3, 3)
    assert P.A is P.A and P.lft is P.lft
    vals = {"p0": 1.2, "p2": 0.7}
    S = P.usubs(vals)
    for X, Y in zip(P.matrices_at(vals), (S.A, S.B, S.C, S.D)):
        assert np.array_equal(X, np.asarray(Y)) and X.flags.c_contiguous


def test_study_robustness_in_workers_gives_the_same_records():
    """The plants analysed in forked workers (``workers=2``) give the records of the in-process
    analysis, byte for byte (the design command's margin of the paper's two plants)."""
    import json

    from lqgltr.config import load_study
    from lqgltr.robust_study import study_robustness
    from lqgltr.study import design_study

    design = design_study(load_study("studies/remus_platoon.yaml"), margins=False)
    one = study_robustness(design, loops=("ltr",), disk=False)
    two = study_robustness(design, loops=("ltr",), disk=False, workers=2)
    assert [r.plant for r in two] == ["leader", "follower"]
    assert json.dumps([r.to_dict() for r in one]) == json.dumps([r.to_dict() for r in two])
    for bad in (0, 1.5, True):
        with pytest.raises(lqgltr.InputError) as err:
            study_robustness(design, workers=bad)
        assert err.value.argument == "workers"


def test_the_robust_analyses_load_no_python_control():
    """An uncertain plant closed by a compensator given as matrices (lti.SystemData, as the study
    closes its loops) is analysed by robstab without importing python-control (about 1 s of CPU
    per process); reading ``usys.lft`` or ``usys.nominal`` builds python-control systems, and loads
    it then."""
    import subprocess
    import sys

    code = (
        "import sys, numpy as np, lqgltr\n"
        "from lqgltr.lti import SystemData\n"
        "a = lqgltr.ureal('a', -1.0, percent=30)\n"
        "P = lqgltr.uss(lqgltr.umat([[a, 1.0], [0.0, -2.0]]), [[0.0], [1.0]], [[1.0, 0.0]], 0.0)\n"
        "K = SystemData(np.array([[-3.0]]), np.array([[1.0]]), np.array([[2.0]]), np.array([[0.5]]), None)\n"
        "r = lqgltr.robstab(lqgltr.feedback(P, K))\n"
        "assert r.lower > 0\n"
        "print('control' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split()[-1] == "False", out.stdout
