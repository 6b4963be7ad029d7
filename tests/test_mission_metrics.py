"""run_metrics on synthetic tracks with a known cross-track deviation (issue 20: a direct unit
test of the metrics, σ_tr guarded by more than inequalities and golden files).

Two vehicles fly one lane leg along +Y inside the field: the leader on its lane x = 50 m with a
square wave of ±a about it (standard deviation exactly a), the follower on its own lane
(x = 50 + 10 m) with ±b. σ_tr is the standard deviation of the cross-track error to the
vehicle's own lane (docs/mission.md, "Metric definitions").
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from lqgltr._io import dumps_json
from lqgltr.mission.config import MissionSpec
from lqgltr.mission.guidance import MissionPath
from lqgltr.mission.layout import COL, N_REC, N_REC_RUN, RUN_COL
from lqgltr.mission.metrics import MissionMetrics, run_metrics


def _tracks(a: float, b: float, n: int = 400):
    spec = MissionSpec()
    W, L = spec.field_width, spec.field_length
    x0 = 0.25 * W
    path = MissionPath(waypoints=np.array([[x0, 0.0], [x0, L]]), wp_lane=np.array([0, 0]), lane_x=np.array([x0]),
                       lane_dir=np.array([1.0]), follower_side=np.array([1.0]), corners=np.array([], dtype=np.int64),
                       start=np.array([x0, 0.0]), start_heading=0.0, arcs=False)
    t = np.arange(n, dtype=float)
    rec = np.zeros((n, 2, N_REC))
    wave = np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
    rec[:, 0, COL["X"]] = x0 + a * wave
    rec[:, 1, COL["X"]] = x0 + 10.0 + b * wave
    rec[:, :, COL["Y"]] = np.linspace(1.0, 0.9 * L, n)[:, None]
    rec[:, :, COL["thrust"]] = 0.5 * (spec.thrust_min + spec.thrust_max)
    rec_run = np.zeros((n, N_REC_RUN))
    rec_run[:, RUN_COL["wp_index"]] = 1
    lat = np.array([0.0, 10.0])
    cov = np.array([0.25, 0.75])
    det = np.array([0, -1, 1])
    return rec, rec_run, t, path, lat, spec, cov, det


def test_sigma_tr_is_the_known_standard_deviation():
    rec, rec_run, t, path, lat, spec, cov, det = _tracks(a=0.3, b=1.7)
    m = run_metrics(rec, rec_run, t, path, lat, spec, 600.0, 12.5, cov, det)
    assert isinstance(m, MissionMetrics)
    assert m.sigma_tr == pytest.approx([0.3, 1.7], rel=1e-12)
    assert m["sigma_tr"] == m.sigma_tr  # mapping access for the JSON writers
    assert m.t_total_min == pytest.approx(10.0)
    assert m.coverage_pct == pytest.approx(50.0)
    assert (m.mines, m.detected, m.missed) == (3, 2, 1)
    assert m.min_separation == 12.5
    # no corner passed: no convergence window, so no converged sample for the steady errors
    assert m.convergence_s == [[]] and np.isnan(m.steady_error_X[0]) and np.isnan(m.steady_error_Y[0])
    assert "acceptance_radius_m" not in m


def test_a_sample_off_the_lane_does_not_count():
    """Moving the leader 1 km off its lane on samples outside the field leaves σ_tr unchanged."""
    rec, rec_run, t, path, lat, spec, cov, det = _tracks(a=0.5, b=0.5)
    rec[:4, 0, COL["Y"]] = -50.0  # before the field (an even number: the square wave keeps its mean)
    rec[:4, 0, COL["X"]] += 1000.0
    m = run_metrics(rec, rec_run, t, path, lat, spec, 600.0, 12.5, cov, det)
    assert m.sigma_tr[0] == pytest.approx(0.5, rel=1e-12)


def test_json_of_the_typed_metrics_is_the_json_of_the_dict():
    rec, rec_run, t, path, lat, spec, cov, det = _tracks(a=0.3, b=1.7)
    m = run_metrics(rec, rec_run, t, path, lat, spec, 600.0, 12.5, cov, det, acceptance_radius_m=7.5)
    assert m["acceptance_radius_m"] == 7.5
    assert dumps_json(m, digits=6) == dumps_json(m.to_dict(), digits=6) == dumps_json(dict(m), digits=6)
    assert set(json.loads(dumps_json(m))) == set(m.to_dict())
    with pytest.raises(KeyError):
        m["no_such_metric"]


def test_the_command_at_the_limit_counts_not_the_applied_rudder():
    """Synthetic records: the applied rudder never reaches the limit; the command is at it on a
    quarter of the leader's records and half of the follower's."""
    rec, rec_run, t, path, lat, spec, cov, det = _tracks(a=0.3, b=0.3)
    lim = spec.rudder_limit
    n = rec.shape[0]
    rec[:, :, COL["rudder"]] = 0.9 * lim  # behind a servo: short of the limit
    rec[:, :, COL["rudder_cmd"]] = 0.5 * lim
    rec[: n // 4, 0, COL["rudder_cmd"]] = lim
    rec[: n // 2, 1, COL["rudder_cmd"]] = -lim
    m = run_metrics(rec, rec_run, t, path, lat, spec, 600.0, 12.5, cov, det)
    assert m.rudder_saturated_pct == pytest.approx([25.0, 50.0], abs=1e-12)
    rec[:, :, COL["rudder_cmd"]] = 0.5 * lim  # the applied rudder at the limit alone counts nothing
    rec[:, :, COL["rudder"]] = lim
    assert run_metrics(rec, rec_run, t, path, lat, spec, 600.0, 12.5, cov, det).rudder_saturated_pct == [0.0, 0.0]
