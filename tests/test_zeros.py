"""Tests of lqgltr.design.zeros (invariant zeros, normal rank, degeneracy)."""

from __future__ import annotations

import control
import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

from lqgltr.design.zeros import normal_rank, transmission_zeros

#: REMUS follower (Okamoto et al. 2004, eqs. 3.4-3.5, resolved B).
A_F = np.array([[-0.372, 0, 0, 0, 0], [0, -2.7815, -0.6315, 0, 0], [0, -5.0016, -1.9732, 0, 0],
                [0, 0, 1, 0, 0], [-1, 0, 0, 0, 0]])
B_F = np.array([[0.032, 0], [0, 0.2821], [0, -1.5952], [0, 0], [0, 0]])
C_F = np.zeros((3, 5))
C_F[0, 0] = C_F[1, 3] = C_F[2, 4] = 1.0


def _sorted(z):
    z = np.asarray(z, dtype=complex)
    return z[np.lexsort((np.round(z.imag, 9), np.round(z.real, 9)))]


def test_matlab_tzero_doc_example():
    """MATLAB ``tzero`` documentation example: H = [1/(s+1) 1/(s+2); 1/(s+3) 2/(s+4)] has the
    invariant zeros -2.5 +- 1.3229i (det numerator s^2 + 5 s + 8) and normal rank 2."""
    A = np.diag([-1.0, -2.0, -3.0, -4.0])
    B = np.array([[1, 0], [0, 1], [1, 0], [0, 1.0]])
    C = np.array([[1, 1, 0, 0], [0, 0, 1, 2.0]])
    res = transmission_zeros((A, B, C))
    assert res.normal_rank == 2 and not res.degenerate
    np.testing.assert_allclose(_sorted(res.zeros), [-2.5 - 1.3229j, -2.5 + 1.3229j], atol=1e-4)
    np.testing.assert_allclose(np.sort(np.abs(res.zeros.imag)), [np.sqrt(7) / 2] * 2, rtol=1e-10)


def test_skogestad_postlethwaite_rhp_zero():
    """Skogestad & Postlethwaite (2005), ch. 4: G(s) = [[s-1, 4], [4.5, 2(s-1)]]/(s+2) has a
    single RHP zero at z = 4 (det G = 2(s-4)/(s+2)). Minimal one-state realization
    G = diag(1, 2) + [-3; 4.5][1, -4/3]/(s+2)."""
    res = transmission_zeros(([[-2.0]], [[1.0, -4 / 3]], [[-3.0], [4.5]], np.diag([1.0, 2.0])))
    np.testing.assert_allclose(res.zeros, [4.0], atol=1e-12)
    assert not res.minimum_phase
    np.testing.assert_allclose(res.rhp(), [4.0])


def test_scilab_trzeros_degenerate_example():
    """Scilab ``trzeros`` doc example W2 = (s-3) W W^T, W = [1/(s+1); 1/(s-2)]: a 2x2 plant of
    normal rank 1 (degenerate: every s is a zero); its rank drops to 0 only at s = 3."""
    # (s-3) W^T : u (2) -> v, states a (pole -1), b (pole 2); then y = W v, states c, d
    A = np.array([[-1, 0, 0, 0], [0, 2, 0, 0], [-4, -1, -1, 0], [-4, -1, 0, 2.0]])
    B = np.array([[1, 0], [0, 1], [1, 1], [1, 1.0]])
    C = np.array([[0, 0, 1, 0], [0, 0, 0, 1.0]])
    # check the realization against the transfer matrix at a test point
    s0 = 0.7 + 0.3j
    G0 = C @ np.linalg.solve(s0 * np.eye(4) - A, B)
    W = np.array([[1 / (s0 + 1)], [1 / (s0 - 2)]])
    np.testing.assert_allclose(G0, (s0 - 3) * W @ W.T, rtol=1e-12)
    res = transmission_zeros((A, B, C))
    assert res.normal_rank == 1 and res.degenerate and not res.minimum_phase
    np.testing.assert_allclose(res.zeros, [3.0], atol=1e-8)


def test_relative_degree_three_has_no_spurious_zeros():
    """Random 4-state SISO systems with relative degree 3 (CB = CAB = 0) have exactly
    n - 3 = 1 finite zero. python-control 0.10's QZ fallback keeps the perturbed infinite
    eigenvalues (e.g. +-5.7e7 in about 65 % of such draws); the reduction returns none."""
    rng = np.random.default_rng(0)
    for _ in range(20):
        n = 4
        A, B, C = rng.standard_normal((n, n)), rng.standard_normal((n, 1)), rng.standard_normal((1, n))
        Q = np.linalg.qr(np.hstack([B, A @ B]))[0]
        C = C - (C @ Q) @ Q.T
        res = transmission_zeros((A, B, C))
        assert res.zeros.size == 1 and res.normal_rank == 1
        S = np.block([[A - res.zeros[0] * np.eye(n), B], [C, np.zeros((1, 1))]])
        sv = np.linalg.svd(S, compute_uv=False)
        assert sv[-1] <= 1e-8 * sv[0]
    # triple integrator chain with poles -1, -2, -3: no finite zero at all
    A = np.diag([1.0, 1.0], 1) + np.diag([-1.0, -2.0, -3.0])
    res = transmission_zeros((A, np.array([[0], [0], [1.0]]), np.array([[1.0, 0, 0]])))
    assert res.zeros.size == 0 and res.normal_rank == 1


def test_remus_follower_zero_and_rank_cb():
    """REMUS follower (3.4)-(3.5): rank(CB) = 1 < m = 2, one fixed zero at the rudder-to-yaw-rate
    zero s = -(2.7815 + 5.0016*0.2821/1.5952) = -3.666, normal rank 2."""
    assert np.linalg.matrix_rank(C_F @ B_F) == 1
    res = transmission_zeros((A_F, B_F, C_F))
    assert res.normal_rank == 2 and not res.degenerate
    np.testing.assert_allclose(res.zeros, [-(2.7815 + 5.0016 * 0.2821 / 1.5952)], rtol=1e-10)
    # naive dummy columns along u, v, r or psi give a degenerate squared plant
    for k in range(4):
        e = np.zeros((5, 1))
        e[k] = 1.0
        assert transmission_zeros((A_F, np.hstack([B_F, e]), C_F)).degenerate
    e = np.zeros((5, 1))
    e[4] = 1.0
    sq = transmission_zeros((A_F, np.hstack([B_F, e]), C_F))
    assert not sq.degenerate and sq.minimum_phase


def test_decoupling_zeros_like_matlab_tzero():
    """MATLAB ``tzero`` tip ("Identify unobservable and uncontrollable modes"): with C = 0 and
    D = 0 the invariant zeros are the uncontrollable modes; an uncontrollable mode of a square
    system is an invariant zero too (invariant = transmission zeros only for minimal systems)."""
    A = np.array([[-1.0, 1.0, 0.0], [0.0, -2.0, 0.0], [0.0, 0.0, -5.0]])
    B = np.array([[0.0], [1.0], [0.0]])
    res = transmission_zeros((A, B, np.zeros((1, 3))))
    assert res.normal_rank == 0 and res.degenerate
    np.testing.assert_allclose(res.zeros, [-5.0], atol=1e-12)
    res = transmission_zeros((A, B, np.array([[1.0, 0.0, 0.0]])))
    assert res.normal_rank == 1 and not res.degenerate
    np.testing.assert_allclose(res.zeros, [-5.0], atol=1e-12)


def test_tolerance_treats_a_tiny_direct_term_as_zero():
    """G = 1/(s+1) + eps: with eps = 1e-12 the default tolerance (1e-10) treats D as zero
    (no finite zero), a tight one keeps the far zero at -1 - 1/eps."""
    sys = ([[-1.0]], [[1.0]], [[1.0]], [[1e-12]])
    assert transmission_zeros(sys).zeros.size == 0
    np.testing.assert_allclose(transmission_zeros(sys, tol=1e-14).zeros, [-1.0 - 1e12], rtol=1e-6)


def test_accepts_statespace_and_transferfunction():
    s = control.tf("s")
    G = (s + 3) / ((s + 1) * (s + 2) * (s + 5))
    np.testing.assert_allclose(transmission_zeros(G).zeros, [-3.0], atol=1e-10)
    np.testing.assert_allclose(transmission_zeros(control.ss(G)).zeros, [-3.0], atol=1e-10)


def test_rejects_bad_input():
    with pytest.raises(ValueError, match=r"^sys\.B"):
        transmission_zeros((np.eye(2), np.ones((3, 1)), np.ones((1, 2))))
    with pytest.raises(ValueError, match=r"^sys\.A: contains NaN"):
        transmission_zeros(([[np.nan]], [[1.0]], [[1.0]]))
    with pytest.raises(ValueError, match=r"^sys: contains NaN or inf"):
        transmission_zeros(control.ss([[np.nan]], [[1.0]], [[1.0]], [[0.0]]))
    with pytest.raises(ValueError, match=r"^tol:"):
        transmission_zeros(([[-1.0]], [[1.0]], [[1.0]]), tol=2.0)
    with pytest.raises(ValueError, match=r"^sys: discrete system with an unspecified sample time"):
        transmission_zeros(control.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]], True))


def test_discrete_zeros_are_z_plane_values():
    """A discrete system's zeros are z-plane values; minimum phase means |z| < 1.

    ``G(z) = (z - 0.5)/((z - 0.2)(z - 0.9))`` and ``(z - 2)/(...)`` (Franklin, Powell &
    Workman 1998, sec. 4.4: a zero outside the unit circle is non-minimum phase).
    """
    z = control.tf([1, 0], [1], 0.1)
    inside = transmission_zeros((z - 0.5) / ((z - 0.2) * (z - 0.9)))
    outside = transmission_zeros((z - 2) / ((z - 0.2) * (z - 0.9)))
    np.testing.assert_allclose(inside.zeros, [0.5], atol=1e-10)
    assert inside.dt == 0.1 and inside.minimum_phase and inside.unstable().size == 0
    # 0.5 has a positive real part: the s-plane test would call it RHP, the z-plane test does not
    assert inside.rhp().size == 1
    np.testing.assert_allclose(outside.unstable(), [2.0], atol=1e-10)
    assert not outside.minimum_phase


def _pycontrol_pencil_zeros(A, B, C, D):
    """python-control's ``StateSpace.zeros()`` for square systems without slycot (statesp.py:
    the finite generalized eigenvalues of ([A B; C D], [I 0; 0 0])).

    Called directly because with slycot installed ``zeros()`` goes through AB08ND, whose slycot
    0.7.1 wrapper raises "illegal value: ldwork" for n < m (found 2026-12-21 with n = 1, m = 3).
    """
    n = A.shape[0]
    L = np.block([[A, B], [C, D]])
    M = np.zeros_like(L)
    M[:n, :n] = np.eye(n)
    ev = scipy.linalg.eigvals(L, M)
    return ev[np.isfinite(ev)].astype(complex)


@settings(max_examples=40, deadline=None)
@given(n=st.integers(1, 6), m=st.integers(1, 3), direct=st.booleans(), seed=st.integers(0, 10_000))
def test_square_random_matches_python_control(n, m, direct, seed):
    """Square random systems: same zeros as python-control's pencil (finite ones) and each is a
    rank drop of the system matrix."""
    rng = np.random.default_rng(seed)
    A, B, C = rng.standard_normal((n, n)), rng.standard_normal((n, m)), rng.standard_normal((m, n))
    D = rng.standard_normal((m, m)) if direct else np.zeros((m, m))
    z = transmission_zeros((A, B, C, D)).zeros
    zc = _pycontrol_pencil_zeros(A, B, C, D)
    zc = zc[np.isfinite(zc) & (np.abs(zc) < 1e6)]
    assert z.size == zc.size
    np.testing.assert_allclose(_sorted(z), _sorted(zc), atol=1e-6 * max(1.0, np.abs(zc).max(initial=1)))
    for zi in z:
        S = np.block([[A - zi * np.eye(n), B], [C, D]])
        sv = np.linalg.svd(S, compute_uv=False)
        assert sv[-1] <= 1e-7 * sv[0]


@settings(max_examples=40, deadline=None)
@given(n=st.integers(2, 6), m=st.integers(1, 2), extra=st.integers(1, 2), seed=st.integers(0, 10_000))
def test_nonsquare_zeros_are_rank_drops(n, m, extra, seed):
    """Tall systems: normal rank m; every reported zero drops the rank of S(z) below n + m, and
    the zeros of (A, B, C) are among those of every squared-up (A, [B b], C)."""
    rng = np.random.default_rng(seed)
    p = m + extra
    A, B, C = rng.standard_normal((n, n)), rng.standard_normal((n, m)), rng.standard_normal((p, n))
    res = transmission_zeros((A, B, C))
    assert res.normal_rank == min(m, p) == normal_rank(A, B, C, np.zeros((p, m)))
    for zi in res.zeros:
        S = np.block([[A - zi * np.eye(n), B], [C, np.zeros((p, m))]])
        sv = np.linalg.svd(S, compute_uv=False)
        assert sv[n + m - 1] <= 1e-7 * sv[0]
    Bs = np.hstack([B, rng.standard_normal((n, p - m))])
    zs = transmission_zeros((A, Bs, C)).zeros
    for zi in res.zeros:
        assert np.min(np.abs(zs - zi)) <= 1e-6 * max(1.0, abs(zi))


@settings(max_examples=30, deadline=None)
@given(n=st.integers(1, 4), p=st.integers(2, 3), z0=st.floats(-3.0, 3.0), seed=st.integers(0, 10_000))
def test_planted_zero_of_a_tall_plant_is_found(n, p, z0, seed):
    """G(s) = H(s) (s - z0)/(s + 1), H tall (p x 1) and random: the whole column vanishes at
    z0, so z0 is a zero of the non-square plant (and the only one, generically)."""
    rng = np.random.default_rng(seed)
    Ah, Bh, Ch = rng.standard_normal((n, n)), rng.standard_normal((n, 1)), rng.standard_normal((p, n))
    # prefilter (s - z0)/(s + 1) = 1 - (1 + z0)/(s + 1): a' = -a + u, v = -(1 + z0) a + u
    A = np.block([[np.array([[-1.0]]), np.zeros((1, n))], [-(1 + z0) * Bh, Ah]])
    B = np.vstack([[1.0], Bh])
    C = np.hstack([np.zeros((p, 1)), Ch])
    res = transmission_zeros((A, B, C))
    assert res.normal_rank == 1 and not res.degenerate
    assert np.min(np.abs(res.zeros - z0)) <= 1e-6 * max(1.0, abs(z0))
    assert res.zeros.size == 1 or abs(z0 + 1) < 1e-3
