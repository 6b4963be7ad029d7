"""Tests of lqgltr.design.squareup (dummy inputs / outputs by zero placement)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lqgltr.design.squareup import default_zero_locations, square_up
from lqgltr.design.zeros import transmission_zeros

#: REMUS follower / leader (Okamoto et al. 2004, eqs. 3.4-3.5 and 3.7-3.8, resolved B).
A_F = np.array([[-0.372, 0, 0, 0, 0], [0, -2.7815, -0.6315, 0, 0], [0, -5.0016, -1.9732, 0, 0],
                [0, 0, 1, 0, 0], [-1, 0, 0, 0, 0]])
B_F = np.array([[0.032, 0], [0, 0.2821], [0, -1.5952], [0, 0], [0, 0]])
C_F = np.zeros((3, 5))
C_F[0, 0] = C_F[1, 3] = C_F[2, 4] = 1.0
RUDDER_ZERO = -(2.7815 + 5.0016 * 0.2821 / 1.5952)


def _close(z, want, tol=1e-6):
    z, want = np.asarray(z, complex), np.asarray(want, complex)
    return z.size == want.size and all(np.min(np.abs(z - w)) <= tol * max(1.0, abs(w)) for w in want)


def test_remus_follower_rank_cb_deficient():
    """REMUS follower (3.4)/(3.5): rank(CB) = 1 < m = 2, so the squared plant cannot have
    relative degree one; the four dummy directions u, v, r, psi are degenerate and only the
    e_x direction counts. square_up must return a non-degenerate, minimum-phase square plant
    whose only zero is the plant's fixed rudder zero -3.666 (no free zero)."""
    Bd = square_up(A_F, B_F, C_F)
    assert Bd.shape == (5, 1)
    res = transmission_zeros((A_F, np.hstack([B_F, Bd]), C_F))
    assert not res.degenerate and res.normal_rank == 3 and res.minimum_phase
    np.testing.assert_allclose(res.zeros, [RUDDER_ZERO], rtol=1e-9)
    # the canonical column carries nothing in the degenerate directions
    np.testing.assert_allclose(Bd[:4, 0], 0.0, atol=1e-12)
    assert abs(Bd[4, 0]) > 0.5
    with pytest.raises(ValueError, match=r"^zeros: 1 requested but .* only 0 free"):
        square_up(A_F, B_F, C_F, zeros=[-1.0])


def test_remus_leader_same_structure():
    """The leader (3.7)/(3.8) has the same (A, B, C) as the follower (the paper: 'almost
    identical to (3.4)'); squaring-up gives the same non-degenerate result."""
    Bd = square_up(A_F.copy(), B_F.copy(), C_F.copy(), seed=7)
    res = transmission_zeros((A_F, np.hstack([B_F, Bd]), C_F))
    assert not res.degenerate and res.minimum_phase


def test_candidates_and_score_keep_the_zeros():
    """Candidates differ only by components in the degenerate directions: the same zeros,
    and the lowest score wins."""
    def score(Bd):
        return -abs(Bd[1, 0])  # prefer a large v component

    Bd0 = square_up(A_F, B_F, C_F)
    Bd = square_up(A_F, B_F, C_F, candidates=6, score=score, seed=3)
    res = transmission_zeros((A_F, np.hstack([B_F, Bd]), C_F))
    np.testing.assert_allclose(res.zeros, [RUDDER_ZERO], rtol=1e-9)
    assert not res.degenerate
    assert score(Bd) < score(Bd0)


def _rhp_tall_plant():
    """y = [w/(s+3); w/(s+4)], w = (s-2)/(s+1) u: a 2x1 plant with the RHP zero s = 2."""
    A = np.array([[-1.0, 0, 0], [-3.0, -3.0, 0], [-3.0, 0, -4.0]])
    B = np.array([[1.0], [1.0], [1.0]])
    C = np.array([[0, 1.0, 0], [0, 0, 1.0]])
    return A, B, C


def test_rhp_plant_is_refused_naming_the_zero():
    A, B, C = _rhp_tall_plant()
    np.testing.assert_allclose(transmission_zeros((A, B, C)).zeros, [2.0], atol=1e-9)
    with pytest.raises(ValueError, match=r"^\(A, B, C\): the plant has RHP zeros 2\b"):
        square_up(A, B, C)
    Bd = square_up(A, B, C, require_minimum_phase=False)
    z = transmission_zeros((A, np.hstack([B, Bd]), C)).zeros
    assert np.any(np.abs(z - 2.0) < 1e-8)  # the fixed RHP zero stays


def test_argument_errors():
    with pytest.raises(ValueError, match=r"^C: squaring-up needs more outputs than inputs"):
        square_up(A_F, B_F, C_F[:2])
    with pytest.raises(ValueError, match=r"^B: output-side squaring needs more inputs"):
        square_up(A_F, B_F, C_F, side="output")
    with pytest.raises(ValueError, match=r"^side:"):
        square_up(A_F, B_F, C_F, side="middle")
    with pytest.raises(ValueError, match=r"^B: expected shape"):
        square_up(A_F, B_F[:4], C_F)
    with pytest.raises(ValueError, match=r"^A: contains NaN"):
        square_up(np.full((5, 5), np.nan), B_F, C_F)
    rng = np.random.default_rng(0)
    A, B, C = rng.standard_normal((5, 5)), rng.standard_normal((5, 1)), rng.standard_normal((2, 5))
    with pytest.raises(ValueError, match=r"^zeros: must lie in the open left half plane"):
        square_up(A, B, C, zeros=[1.0])
    with pytest.raises(ValueError, match=r"^zeros: complex zeros must come in conjugate pairs"):
        square_up(A, B, C, zeros=[-1 + 1j])
    with pytest.raises(ValueError, match=r"^zeros: must be distinct"):
        square_up(A, B, C, zeros=[-1.0, -1.0])
    with pytest.raises(ValueError, match=r"^candidates:"):
        square_up(A, B, C, candidates=0)
    with pytest.raises(ValueError, match=r"^C: its 3 rows are linearly dependent"):
        square_up(A, B, np.vstack([C, C[:1] + C[1:]]))
    with pytest.raises(ValueError, match=r"^B: its 3 columns are linearly dependent"):
        square_up(A.T, np.vstack([C, C[:1] + C[1:]]).T, B.T, side="output")


def test_default_zero_pattern_is_well_damped():
    z = default_zero_locations(4, 2.0)
    np.testing.assert_allclose(np.abs(z), 2.0)
    zeta = -z.real / np.abs(z)
    assert zeta.min() == pytest.approx(np.sin(np.pi / 8))
    assert default_zero_locations(3, 1.0)[0] == pytest.approx(-1.0)


def test_output_side_is_the_dual():
    """Dummy output rows for a wide plant (m > p): the transposed REMUS follower."""
    A, B, C = A_F.T, C_F.T, B_F.T  # 3 inputs, 2 outputs
    Cd = square_up(A, B, C, side="output")
    assert Cd.shape == (1, 5)
    res = transmission_zeros((A, B, np.vstack([C, Cd])))
    assert not res.degenerate and res.minimum_phase
    np.testing.assert_allclose(res.zeros, [RUDDER_ZERO], rtol=1e-9)


@settings(max_examples=25, deadline=None)
@given(n=st.integers(3, 6), m=st.integers(1, 2), q=st.integers(1, 2), seed=st.integers(0, 100_000))
def test_random_plants_square_up_places_requested_zeros(n, m, q, seed):
    """Random tall plants (generically zero-free): the default squaring gives a
    non-degenerate minimum-phase square plant, and requested zeros are placed exactly."""
    rng = np.random.default_rng(seed)
    p = m + q
    p = min(p, n)
    if p <= m:
        return
    A, B, C = rng.standard_normal((n, n)), rng.standard_normal((n, m)), rng.standard_normal((p, n))
    tall = transmission_zeros((A, B, C))
    if tall.zeros.size:  # non-generic draw with zeros of its own: not what this property is about
        return
    Bd = square_up(A, B, C, seed=seed)
    res = transmission_zeros((A, np.hstack([B, Bd]), C))
    assert not res.degenerate and res.minimum_phase
    k = res.zeros.size
    want = (-0.5 - np.arange(k) * 0.7).astype(complex)
    if k >= 2:
        want[:2] = [-1.2 + 0.8j, -1.2 - 0.8j]
    Bd2 = square_up(A, B, C, zeros=want, seed=seed)
    res2 = transmission_zeros((A, np.hstack([B, Bd2]), C))
    assert not res2.degenerate and res2.minimum_phase
    assert _close(res2.zeros, want, tol=1e-5)


def test_fallback_when_exact_placement_is_impossible(monkeypatch):
    """If the reachable zero polynomials have degree gaps (exact placement impossible), the
    default path falls back to members of R that are minimum phase; explicit zeros still raise.
    The gap is simulated by making the placement step refuse every non-empty target list."""
    import lqgltr.design.squareup as su
    import lqgltr.design.zero_placement as zp

    real = zp.place_last

    def refuse(A, Baug, C, targets, rng, *names):
        if targets.size:
            raise ValueError("zeros: cannot place (simulated degree gap)")
        return real(A, Baug, C, targets, rng, *names)

    monkeypatch.setattr(zp, "place_last", refuse)
    rng = np.random.default_rng(11)
    A, B, C = rng.standard_normal((5, 5)) - 2 * np.eye(5), rng.standard_normal((5, 1)), rng.standard_normal((2, 5))
    Bd = su.square_up(A, B, C, seed=1)
    res = transmission_zeros((A, np.hstack([B, Bd]), C))
    assert not res.degenerate and res.minimum_phase and res.zeros.size == 3
    with pytest.raises(ValueError, match=r"simulated degree gap"):
        su.square_up(A, B, C, zeros=[-1.0, -2.0, -3.0])
