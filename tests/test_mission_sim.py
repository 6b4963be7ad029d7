"""Mission simulator: physics, guidance, formation, determinism, chunking, Table 1 ordering.

References: Okamoto, Feeley, Edwards & Wall (2004), sections III-IV and Table 1 (single 51.4 min,
multi 39.2 min, multi with swap 24.9 min: swap saves 50 % vs single, 37 % vs multi).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from lqgltr.mission import (
    MissionSpec,
    mission_path,
    run_batch,
    run_mission,
    run_table1,
    turning_radius,
)
from lqgltr.mission.reference import reference_controllers

SMALL = {"field_length": 60.0, "field_width": 270.0, "mine_count": 10, "time_limit": 2000.0}


@pytest.fixture(scope="module")
def ctl():
    return reference_controllers()


@pytest.fixture(scope="module")
def spec():
    return MissionSpec(**SMALL)


def test_straight_run_holds_speed_and_heading_no_drift(ctl):
    """No current: a straight lane is held at 1.5 m/s with no heading drift or lateral drift."""
    sp = MissionSpec(field_length=400.0, field_width=45.0, mine_count=0)
    r = run_mission(sp, ctl, "single", False, 0)
    tr = r.trajectories
    lane = tr["wp_index"] < 20  # first lane only
    assert np.allclose(tr["u"][lane, 0], 1.5, atol=1e-6)
    assert np.allclose(tr["psi"][lane, 0], math.pi / 2, atol=1e-9)
    assert np.allclose(tr["X"][lane, 0], 22.5, atol=1e-9)


def test_turning_radius_matches_commanded_turn(ctl):
    """The acceptance radius (advance of a 90 deg step turn) agrees with the full-rudder circle.

    Steady full-rudder turn of (2.1): r = -[A_vr^-1 b]_r delta_max, radius u/r ~ 2.5 m; the
    advance of a controlled 90 deg turn must lie between that radius and a few times it."""
    R = turning_radius(MissionSpec(), ctl)
    A = np.array([[-2.7815, -0.6315], [-5.0016, -1.9732]])
    b = np.array([0.2821, -1.5952])
    r_ss = abs(np.linalg.solve(A, -b)[1]) * math.radians(13.6)
    assert 1.5 / r_ss < R < 4 * 1.5 / r_ss


def test_waypoints_reached_in_order(ctl, spec):
    """The leader's waypoint index never decreases and every waypoint is passed within the
    acceptance circle (distance at switch < radius + one step of travel)."""
    r = run_mission(spec, ctl, "single", False, 1)
    tr = r.trajectories
    w = tr["wp_index"]
    assert np.all(np.diff(w) >= 0) and np.isfinite(r.metrics["t_total_min"])
    racc = r.metrics["acceptance_radius_m"]
    k = np.nonzero(np.diff(w) > 0)[0] + 1
    idx = w[k - 1].astype(int)
    d = np.hypot(tr["X"][k, 0] - tr["waypoints"][idx, 0], tr["Y"][k, 0] - tr["waypoints"][idx, 1])
    assert np.all(d < racc + 1.5 * 0.5 + 1e-9)


def test_swap_formation_bounded_and_no_collisions(ctl, spec):
    """multi_swap without current: followers converge, steady errors small, separations kept."""
    m = run_mission(spec, ctl, "multi_swap", False, 2).metrics
    assert max(m["steady_error_X"] + m["steady_error_Y"]) < 1.5
    assert m["min_separation"] > 20.0
    assert all(np.isfinite(c) and c < 60 for cs in m["convergence_s"] for c in cs)
    assert m["coverage_pct"] > 95.0


def test_determinism_and_chunk_invariance(ctl, spec):
    """Same seed -> identical metrics; a batch equals its runs one by one (chunking invariance)."""
    sp = spec.model_copy(update={"range_noise_std": 0.5, "bearing_noise_std_deg": 1.0})
    seeds = [np.random.SeedSequence(7).spawn(10)[k] for k in range(10)]
    b = run_batch(sp, ctl, "multi_swap", True, seeds)
    b2 = run_batch(sp, ctl, "multi_swap", True, seeds[3:5])
    one = run_mission(sp, ctl, "multi_swap", True, seeds[9])
    assert b.metrics[3] == b2.metrics[0] and b.metrics[4] == b2.metrics[1]
    assert b.metrics[9] == one.metrics
    assert b.metrics[0] != b.metrics[1]


def test_table1_swap_faster_than_single_by_paper_margin(ctl):
    """Table 1: swap saves 50 % vs single (paper); accept 40-65 %, and the ordering single >
    multi > multi_swap."""
    res = run_table1(MissionSpec(mine_count=5), ctl, 0).to_json_dict()
    t = {(r["scenario"], r["current"]): r["t_total_min"] for r in res["table1"]}
    for cur in (False, True):
        assert t[("single", cur)] > t[("multi", cur)] > t[("multi_swap", cur)]
        assert 40.0 < 100 * (1 - t[("multi_swap", cur)] / t[("single", cur)]) < 65.0


def test_bad_arguments(ctl, spec):
    with pytest.raises(ValueError, match="^scenario"):
        run_mission(spec, ctl, "swarm", False, 0)
    with pytest.raises(ValueError, match="^seeds"):
        run_batch(spec, ctl, "single", False, [-1])
    with pytest.raises(ValueError, match="dt"):
        MissionSpec(dt=0.03)
    with pytest.raises(ValueError, match="forward_offsets"):
        MissionSpec(forward_offsets=(0.0,))


def test_paths_cover_field(spec):
    """Lanes of every scenario cover the field width with the swath; swap strips are adjacent."""
    for sc in ("single", "multi", "multi_swap"):
        p = mission_path(spec, sc)
        assert p.waypoints.shape[1] == 2 and len(p.corners) == 2 * (len(p.lane_x) - 1)
    p = mission_path(spec, "multi_swap")
    assert np.allclose(np.diff(p.lane_x), 135.0)


def test_spec_overrides_validated_with_field_names(ctl, spec):
    """model_copy(update=...) skips validation; the run functions re-validate and name the field."""
    with pytest.raises(ValueError, match=r"^spec\.speed: "):
        run_mission(spec.model_copy(update={"speed": 7.0}), ctl, "single", False, 0)
    with pytest.raises(ValueError, match=r"^spec\.dt: must divide"):
        run_mission(spec.model_copy(update={"dt": 0.03}), ctl, "single", False, 0)
    with pytest.raises(ValueError, match=r"^spec\.coefficient_factors: only"):
        run_mission(spec.model_copy(update={"coefficient_factors": {"n_uudr": 0.9}}), ctl, "single", False, 0)


def test_table1_missions_do_not_depend_on_the_threads(monkeypatch):
    """``run_table1`` runs its six missions on kernel threads: one thread or two, the same
    numbers and trajectories, bit for bit."""
    import json

    from lqgltr.mission import MissionSpec, run_table1
    from lqgltr.mission.reference import reference_controllers

    spec, ctl = MissionSpec(field_length=60.0, field_width=90.0, mine_count=2), reference_controllers()
    out = {}
    for n in ("1", "2"):
        monkeypatch.setenv("NUMBA_NUM_THREADS", n)
        out[n] = run_table1(spec, ctl, 7)
    text = {n: json.dumps(r.to_json_dict(), sort_keys=True) for n, r in out.items()}  # NaN != NaN
    assert text["1"] == text["2"]
    a, b = out["1"].trajectories, out["2"].trajectories
    assert sorted(a) == sorted(b)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])
