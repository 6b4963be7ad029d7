"""The compensator handover quantum (``lqgltr.mission.setup.handover_matrix``): the vehicles run
the design's compensator on 9 significant digits of each matrix's largest entry, so the last bits
a BLAS kernel leaves in the design do not reach the missions (docs/reliability.md)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lqgltr.mission.setup import HANDOVER_DIGITS, handover_matrix


def test_round_off_of_the_design_does_not_reach_the_vehicle():
    """Two compensators that differ by 1e-13 of each matrix's largest entry (the measured
    Haswell/Sandybridge difference of the REMUS study is 1.5e-13) are handed over equal."""
    rng = np.random.default_rng(7)
    A = rng.standard_normal((5, 5))
    B = A * (1 + 1e-13 * rng.choice([-1.0, 1.0], size=A.shape))
    assert not np.array_equal(A, B)
    assert np.array_equal(handover_matrix(A), handover_matrix(B))


def test_quantum_is_relative_to_the_largest_entry():
    X = np.array([[123.456789012345, 1e-8], [-0.5, 3.0]])
    Y = handover_matrix(X)
    assert Y[0, 0] == pytest.approx(123.456789, abs=0)  # 9 significant digits of 123.45...
    assert Y[0, 1] == 0.0  # below the quantum 1e-6 of a matrix whose largest entry is 123
    assert Y[1, 0] == -0.5 and Y[1, 1] == 3.0
    assert handover_matrix(np.zeros((2, 2))).tolist() == [[0.0, 0.0], [0.0, 0.0]]
    assert handover_matrix(np.zeros((0, 3))).shape == (0, 3)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-1e6, 1e6, allow_nan=False), min_size=1, max_size=12))
def test_handover_moves_no_entry_by_more_than_half_a_quantum(values):
    X = np.array(values)
    m = np.max(np.abs(X))
    Y = handover_matrix(X)
    if m == 0.0:
        assert np.array_equal(Y, X)
        return
    q = 10.0 ** (np.floor(np.log10(m)) - (HANDOVER_DIGITS - 1))
    assert np.all(np.abs(Y - X) <= 0.5 * q * (1 + 1e-12))
    assert np.allclose(Y / q, np.round(Y / q), rtol=0, atol=1e-6)  # on the quantum's grid
