"""The metrics behind the paper's qualitative statements (lqgltr.mission.metrics), on synthetic
tracks with a known answer, and their claims (lqgltr.remus.claims) measured by the harness.

Okamoto et al. (2004), section V: "the leader had more oscillation due to its effort to reach the
waypoints. On the contrary, the followers did not have any oscillation once they were converged
to the formation"; Fig. 9a/9b and section IV, Fig. 5 for the no-swap statements.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lqgltr.errors import InputError
from lqgltr.fidelity.claims import claim_samples, evaluate, load_claim_set
from lqgltr.mission.metrics import (
    OSCILLATION_DEADBAND_DEG,
    deadband_crossings,
    leg_windows,
    reversals,
    turn_segments,
)

T = np.arange(0.0, 100.0, 0.4)


def _all(x):
    return np.array([0]), np.array([x.size])


def test_crossings_of_a_sine_are_two_per_period():
    # amplitude 5 deg, band +-2 deg about the mean 0: every half period crosses the band once;
    # 10 periods give 20 crossings, less the first (the signal starts on no side, at the mean)
    x = np.radians(5.0) * np.sin(2 * np.pi * T / 10.0)
    n = deadband_crossings(x, *_all(x), np.radians(OSCILLATION_DEADBAND_DEG))
    assert int(n[0]) == 19


def test_noise_inside_the_band_and_a_steady_heading_give_no_crossing():
    rng = np.random.default_rng(0)
    x = 1.3 + np.radians(1.0) * rng.uniform(-1, 1, T.size)  # |noise| <= 1 deg < 2 deg
    assert int(deadband_crossings(x, *_all(x), np.radians(2.0))[0]) == 0
    assert int(deadband_crossings(np.full(T.size, 0.7), *_all(x), np.radians(2.0))[0]) == 0


def test_a_slow_drift_across_the_band_is_one_crossing_and_windows_are_separate():
    x = np.concatenate([np.linspace(-0.2, 0.2, 100), 0.3 * np.sin(np.arange(100) / 3.0)])
    n = deadband_crossings(x, np.array([0, 100]), np.array([100, 200]), 0.05)
    assert int(n[0]) == 1
    assert int(n[1]) > 8  # the oscillating window counts its own crossings only


def test_crossings_refuse_bad_windows_and_deadband():
    x = np.zeros(10)
    with pytest.raises(InputError, match="deadband"):
        deadband_crossings(x, np.array([0]), np.array([10]), 0.0)
    with pytest.raises(InputError, match="i0"):
        deadband_crossings(x, np.array([5]), np.array([5]), 0.1)
    with pytest.raises(InputError, match="i0"):
        deadband_crossings(x, np.array([0]), np.array([11]), 0.1)


def _step(overshoot: float, zeta: float = 0.3) -> np.ndarray:
    """Heading progress of a 90 deg step: monotone, or with a decaying oscillation."""
    t = np.arange(0.0, 60.0, 0.1)
    if overshoot == 0:
        return 90.0 * (1 - np.exp(-t / 4.0))
    wn = 0.5
    wd = wn * np.sqrt(1 - zeta**2)
    return 90.0 * (1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / np.sqrt(1 - zeta**2) * np.sin(wd * t)))


def test_reversals_of_step_responses():
    assert reversals(_step(0.0), 2.0) == 0  # well damped: no reversal
    # zeta 0.3: the extrema about 90 deg are 33.5, -12.5, 4.65, -1.73, 0.64 deg (ratio 0.3725 per
    # half period); the swings between them, 46, 17, 6.4, 2.4, 0.9 deg: four exceed 2 deg
    swings = reversals(_step(1.0, 0.3), 2.0)
    assert swings == 4
    assert reversals(_step(1.0, 0.7), 2.0) == 1  # 4.6 % overshoot (4.1 deg), then -0.19 deg: one swing


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-10, 10), min_size=3, max_size=60), st.floats(0.1, 5.0), st.floats(-50, 50))
def test_reversals_ignore_an_offset_and_noise_below_the_deadband(xs, band, offset):
    x = np.asarray(xs)
    assert reversals(x + offset, band) == reversals(x, band)
    assert reversals(x, band) >= reversals(x, 2 * band)  # a wider band counts no more


def test_leg_windows_start_when_the_slowest_follower_has_converged():
    t = np.arange(0.0, 100.0, 1.0)
    bounds = np.array([10.0, 50.0, 100.0 + 1e-9])
    s0, s1 = leg_windows(t, bounds, [[5.0, 3.0], [8.0, np.nan]], min_records=5)
    # window 1: corner 10 s + the slower 8 s -> from t = 18 to the next corner (t = 50)
    assert s0.tolist() == [18] and s1.tolist() == [50]  # window 2: follower 2 never converged


def test_turn_segments_keep_turns_of_at_least_90_degrees():
    psi = np.concatenate([np.zeros(10), np.linspace(0, np.pi, 30), np.full(10, np.pi), np.linspace(np.pi, 1.2 * np.pi, 10)])
    turning = np.ones(psi.size, dtype=bool)
    turning[:10] = turning[40:50] = False
    s0, s1 = turn_segments(psi, turning)
    assert s0.tolist() == [10] and s1.tolist() == [40]  # the 36 deg wiggle at the end is no turn


class _Batch:
    def __init__(self, cols):
        self.cols = cols

    def column(self, name):
        return np.asarray(self.cols[name], dtype=float)


def test_new_claims_measure_what_they_say():
    claims, _ = load_claim_set("lqgltr.remus.claims")
    by = {c.id: c for c in claims}
    new = ["followers_damped/leader_oscillates", "followers_damped/converged", "noswap/outside_field",
           "noswap/formation_error", "noswap/turn_lengths", "noswap/speed_change"]
    assert set(new) <= set(by)
    for cid in new:
        assert by[cid].quote and by[cid].source and not by[cid].quantitative
    swap = {"turn_reversals": [[3, 0, 0], [4, 1, 0]], "heading_crossings": [[0, 0.2, 0.1], [0, 0.0, 0.3]],
            "outside_field_min": [[10, 10, 10], [10, 10, 11]], "formation_error_mean": [[0.1, 0.2], [0.1, 0.1]],
            "turn_length_spread": [0.01, 0.02], "turn_speed_range": [[0, 0.3, 0.3], [0, 0.2, 0.3]]}
    multi = {"outside_field_min": [[25, 25, 26], [25, 26, 26]], "formation_error_mean": [[0.5, 2.0], [0.4, 2.5]],
             "turn_length_spread": [1.3, 1.2], "turn_speed_range": [[0, 1.5, 1.7], [0, 1.6, 1.7]]}
    batches = {("multi_swap", False): _Batch(swap), ("multi", False): _Batch(multi)}
    s = {cid: claim_samples(by[cid], batches) for cid in new}
    assert s["followers_damped/leader_oscillates"].tolist() == [3, 3]  # leader − worst follower
    assert s["followers_damped/converged"].tolist() == pytest.approx([0.8, 0.7])  # 1 − worst follower
    assert s["noswap/outside_field"].tolist() == pytest.approx([15.333333, 15.333333])
    assert s["noswap/turn_lengths"].tolist() == pytest.approx([1.29, 1.18])
    # eight runs (the two above, four times each): every statement holds on them
    eight = {k: _Batch({m: np.tile(np.asarray(v, dtype=float), (4,) + (1,) * (np.ndim(v) - 1)) for m, v in cols.items()})
             for k, cols in ((("multi_swap", False), swap), (("multi", False), multi))}
    got = evaluate([by[c] for c in new], eight)
    assert {c: v.verdict for c, v in got.items()} == dict.fromkeys(new, "reproduces")
    # and the opposite tracks reverse them: the followers oscillate, the leader does not
    swap_bad = {**swap, "turn_reversals": [[0, 5, 6]] * 8, "heading_crossings": [[0, 6.4, 6.5]] * 8}
    bad = evaluate([by[c] for c in new[:2]], {("multi_swap", False): _Batch(swap_bad)})
    assert {c: v.verdict for c, v in bad.items()} == dict.fromkeys(new[:2], "reversed")


def _semicircle_track(R: float, n_leg: int = 50, n_turn: int = 360):
    """A lane leg north (psi = 90 deg), a 180 deg turn of radius R, a lane leg south."""
    leg = np.linspace(0.0, 50.0, n_leg)
    th = np.linspace(0.0, np.pi, n_turn)
    X = np.concatenate([np.zeros(n_leg), R - R * np.cos(th), np.full(n_leg, 2 * R)])
    Y = np.concatenate([leg, 50.0 + R * np.sin(th), 50.0 - leg])
    psi = np.concatenate([np.full(n_leg, np.pi / 2), np.pi / 2 - th, np.full(n_leg, -np.pi / 2)])
    return X, Y, psi


def test_turn_lengths_of_semicircles_are_their_arcs():
    from lqgltr.mission.turns import TURN_HEADING_DEG, turn_shape

    tracks = [_semicircle_track(R) for R in (20.0, 40.0, 20.0)]
    X, Y, psi = (np.stack([t[k] for t in tracks], axis=1) for k in range(3))
    u = np.full(X.shape, 1.5)
    lengths, spread, speed = turn_shape(X, Y, psi, u)
    # the records more than 20 deg off the lane direction: the arc from 20 to 160 deg, R * 140 deg
    arc = np.radians(180.0 - 2 * TURN_HEADING_DEG)
    assert lengths == pytest.approx([20.0 * arc, 40.0 * arc, 20.0 * arc], rel=2e-3)
    assert spread == pytest.approx((40.0 - 20.0) / (80.0 / 3.0), rel=2e-3)
    assert speed == [0.0, 0.0, 0.0]  # constant speed
    # a straight track has no turn
    straight = turn_shape(X[:50], Y[:50], psi[:50], u[:50])
    assert np.isnan(straight[0]).all() and np.isnan(straight[1])
