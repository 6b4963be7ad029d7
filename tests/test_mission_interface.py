"""Mission layer interfaces: the named kernel arguments and recorded columns, discrete
compensators, bounded and finite mission fields, the memory estimate and its limit, and the
numba cache fallback (issues 12.3, 13).
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import control
import numpy as np
import pytest
from pydantic import ValidationError

from lqgltr.errors import InputError, ResourceLimitError
from lqgltr.mission import MissionSpec, discretize_compensator, run_mission
from lqgltr.mission import layout as L
from lqgltr.mission.batch import scenario_setup
from lqgltr.mission.config import MEMORY_LIMIT_ENV, RESOURCE_ERROR_TYPE, memory_limit_mb
from lqgltr.mission.controller import MissionControllers
from lqgltr.mission.reference import reference_controllers
from lqgltr.mission.setup import MissionSetup

ROOT = Path(__file__).resolve().parents[1]
SMALL = {"field_length": 60.0, "field_width": 270.0, "mine_count": 5, "time_limit": 2000.0}


@pytest.fixture(scope="module")
def ctl():
    return reference_controllers()


def test_recorded_columns_are_one_list_read_by_name(ctl):
    """The trajectories carry exactly the layout's column names, and each holds its variable."""
    assert len(set(L.REC_COLUMNS)) == L.N_REC and [L.COL[n] for n in L.REC_COLUMNS] == list(range(L.N_REC))
    r = run_mission(MissionSpec(**SMALL), ctl, "multi_swap", False, 0)
    tr = r.trajectories
    assert set(L.REC_COLUMNS) <= set(tr)
    # u is the recorded surge speed, near the reference; the leader's thrust stays in its limits
    assert abs(np.median(tr["u"][:, 0]) - 1.5) < 0.05
    assert np.all((tr["thrust"] >= 0.0) & (tr["thrust"] <= 20.0))
    # X/Y are positions: the leader's speed over ground matches u without current
    v = np.hypot(np.diff(tr["X"][:, 0]), np.diff(tr["Y"][:, 0])) / np.diff(tr["t"])
    assert abs(np.median(v) - 1.5) < 0.05


def test_setup_is_a_named_structure(ctl):
    su = scenario_setup(MissionSpec(**SMALL, acceptance_radius=5.0), ctl, "multi")
    assert isinstance(su, MissionSetup)
    assert su.V == 3 and list(su.ref) == [-1, 0, 0] and list(su.depth) == [0, 1, 1]
    fm = su.formation(MissionSpec(**SMALL))
    assert isinstance(fm, L.Formation) and np.array_equal(fm.lat_off, [0.0, 45.0, 90.0])
    adj = scenario_setup(MissionSpec(**SMALL, acceptance_radius=5.0, follower_reference="adjacent"), ctl, "multi")
    assert list(adj.ref) == [-1, 0, 1] and list(adj.depth) == [0, 1, 2]
    assert np.array_equal(adj.formation(MissionSpec(**SMALL)).lat_off, [0.0, 45.0, 45.0])


def test_discrete_compensator_is_used_as_is(ctl):
    """A compensator already sampled at the controller period is not re-discretized, and the
    mission flies it like the continuous one sampled here (same ZOH, no anti-windup)."""
    Tc = 0.1
    Kd = control.c2d(ctl.leader, Tc, "zoh")
    dc = discretize_compensator(Kd, Tc, anti_windup=False, name="leader")
    assert np.array_equal(dc.Ad, np.asarray(Kd.A)) and np.array_equal(dc.Bd, np.asarray(Kd.B))
    cont = discretize_compensator(ctl.leader, Tc, anti_windup=False, name="leader")
    assert np.allclose(cont.Ad, dc.Ad, rtol=1e-10, atol=1e-12)
    # with anti-windup the discrete conditioning gain makes A + M C Schur
    aw = discretize_compensator(Kd, Tc, anti_windup=True, name="leader")
    assert np.max(np.abs(np.linalg.eigvals(aw.Ad + aw.Md @ aw.Cd))) < 1.0
    sp = MissionSpec(**SMALL, anti_windup=False, acceptance_radius=5.0)
    disc = MissionControllers(leader=Kd, follower=control.c2d(ctl.follower, Tc, "zoh"), speed=ctl.speed, thrust=ctl.thrust)
    a = run_mission(sp, ctl, "multi_swap", True, 4).metrics
    b = run_mission(sp, disc, "multi_swap", True, 4).metrics
    assert a["t_total_min"] == pytest.approx(b["t_total_min"], rel=1e-9)
    assert np.allclose(a["sigma_tr"], b["sigma_tr"], rtol=1e-6)


def test_discrete_compensator_with_wrong_period_names_it(ctl):
    Kd = control.c2d(ctl.follower, 0.05, "zoh")
    with pytest.raises(InputError) as exc:
        discretize_compensator(Kd, 0.1, name="follower")
    assert exc.value.argument == "follower" and "dt=0.05" in str(exc.value)
    disc = MissionControllers(leader=ctl.leader, follower=Kd, speed=ctl.speed, thrust=ctl.thrust)
    with pytest.raises(InputError, match="^follower: "):
        run_mission(MissionSpec(**SMALL, acceptance_radius=5.0), disc, "multi_swap", False, 0)
    with pytest.raises(InputError, match="^leader: .*dt"):
        MissionControllers(leader=control.ss(ctl.leader.A, ctl.leader.B, ctl.leader.C, ctl.leader.D, True),
                           follower=ctl.follower)


@pytest.mark.parametrize("field, value", [
    ("lateral_offsets", [0.0, float("nan")]),
    ("lateral_offsets", [float("inf"), 90.0]),
    ("lateral_offsets", [1e300, 90.0]),
    ("forward_offsets", [float("nan"), 0.0]),
    ("speed", float("nan")),
    ("field_length", 1e300),
    ("lane_spacing", 1e-9),
    ("coverage_cell", 1e-6),
    ("dt", 1e-9),
    ("record_dt", 1e-9),
    ("current_dt", float("inf")),
])
def test_unbounded_or_non_finite_fields_are_refused_by_name(field, value):
    with pytest.raises(ValidationError) as exc:
        MissionSpec(**{field: value})
    assert exc.value.errors()[0]["loc"][0] == field


def test_nan_offset_is_refused_before_any_work(ctl):
    with pytest.raises(InputError, match=r"^spec\.lateral_offsets\.1: .*finite"):
        run_mission({"lateral_offsets": [0.0, float("nan")]}, ctl, "multi_swap", False, 0)


def test_memory_estimate_bounds_the_arrays(ctl):
    """The estimate is an upper bound of the recorded arrays of a real run, and scales with runs."""
    sp = MissionSpec(**SMALL, acceptance_radius=5.0)
    r = run_mission(sp, ctl, "multi_swap", True, 0)
    n = r.trajectories["t"].size
    recorded = n * 3 * L.N_REC * 8
    est = sp.memory_estimate("multi_swap", 1, keep=True)
    assert recorded < est < 40 * recorded + 10 * 2**20
    assert sp.memory_estimate("multi", 10, keep=False) > 5 * sp.memory_estimate("multi", 1, keep=False)
    length, n_wp = sp.path_bound("multi_swap")
    from lqgltr.mission.guidance import mission_path

    p = mission_path(sp, "multi_swap")
    assert p.waypoints.shape[0] <= n_wp
    assert float(np.sum(np.hypot(*np.diff(p.waypoints, axis=0).T))) <= length


def test_memory_limit_refuses_with_resource_limit_error(ctl, monkeypatch):
    # a 20 km x 900 m field flown at 2.5 m/s, recorded at 40 Hz: about 3.8 GB of trajectories
    huge = {"field_length": 20000.0, "field_width": 900.0, "speed": 2.5, "coverage_cell": 0.5, "time_limit": 200000.0,
            "controller_rate": 40.0, "dt": 0.025, "record_dt": 0.025}
    with pytest.raises(ValidationError) as exc:
        MissionSpec(**huge)
    assert exc.value.errors()[0]["type"] == RESOURCE_ERROR_TYPE
    with pytest.raises(ResourceLimitError, match=r"^spec: estimated memory of one mission .* exceeds the limit of 2,048 MB"):
        run_mission(huge, ctl, "single", False, 0)
    # the budget is configurable: environment variable, and the field (which wins)
    monkeypatch.setenv(MEMORY_LIMIT_ENV, "1")
    assert memory_limit_mb() == 1.0
    with pytest.raises(ValidationError):
        MissionSpec()
    assert MissionSpec(memory_limit_mb=100.0).memory_limit_mb == 100.0
    monkeypatch.setenv(MEMORY_LIMIT_ENV, "lots")
    with pytest.raises(ValueError, match=MEMORY_LIMIT_ENV):
        memory_limit_mb()


def _run_quiet(code: str, env: dict) -> subprocess.CompletedProcess:
    full = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    full.update(PYTHONPATH=str(ROOT), **env)
    return subprocess.run([sys.executable, "-c", code], env=full, capture_output=True, text=True, timeout=600)


def test_unwritable_numba_cache_falls_back_with_one_warning(tmp_path):
    """No writable cache locator (read-only install, unwritable HOME): a one-line warning and
    the compiled code still runs, cached in a private temporary directory, else uncached."""
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    env = {"HOME": str(blocker / "home"), "XDG_CACHE_HOME": str(blocker / "xdg"),
           "NUMBA_CACHE_LOCATOR_CLASSES": "UserProvidedCacheLocator,UserWideCacheLocator",
           "TMPDIR": str(tmp_path / "tmp")}
    (tmp_path / "tmp").mkdir()
    code = ("import numpy as np\nfrom lqgltr.mission.rng import next_uniform\n"
            "print(next_uniform(np.zeros(3, dtype=np.uint64), 0))")
    res = _run_quiet(code, env)
    assert res.returncode == 0, res.stderr
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "NumbaCacheWarning" in lines[0] and str(tmp_path / "tmp") in lines[0]
    assert 0.0 <= float(res.stdout) < 1.0
    assert any((tmp_path / "tmp").glob("lqgltr-numba-*/**/*.nbi"))
    # a shared (group/other-writable) fallback directory is not trusted: a fresh private one
    shared = tmp_path / "tmp" / f"lqgltr-numba-{os.getuid()}"
    for f in shared.rglob("*"):
        if f.is_file():
            f.unlink()
    shared.chmod(0o777)
    res = _run_quiet(code, env)
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert res.returncode == 0 and len(lines) == 1 and "lqgltr-numba-" in lines[0]
    # the directory the warning names (its last word) is not the shared one; a substring test
    # would fail when mkdtemp's random suffix starts with the uid's digits
    assert lines[0].rsplit(" ", 1)[-1] != str(shared)


def test_spatial_current_gives_each_vehicle_its_own_current(ctl):
    """With a spatial current field the followers no longer crab identically (issue 10)."""
    base = {**SMALL, "acceptance_radius": 5.0, "current_step_std": 0.05}
    uni = run_mission(MissionSpec(**base), ctl, "multi_swap", True, 3).metrics
    spa = run_mission(MissionSpec(**base, current_field="spatial", current_correlation_length=40.0),
                      ctl, "multi_swap", True, 3).metrics
    assert all(math.isfinite(s) for s in spa["sigma_tr"])
    assert spa["sigma_tr"] != uni["sigma_tr"]
    again = run_mission(MissionSpec(**base, current_field="spatial", current_correlation_length=40.0),
                        ctl, "multi_swap", True, 3).metrics
    assert again == spa  # seeded


def test_measurement_and_reference_options(ctl):
    base = {**SMALL, "acceptance_radius": 5.0}
    ref = run_mission(MissionSpec(**base), ctl, "multi_swap", True, 1).metrics
    o90 = run_mission(MissionSpec(**base, overshoot_step_deg=90), ctl, "multi_swap", True, 1).metrics
    assert o90["overshoot_pct"] == ref["overshoot_90_pct"] and o90["sigma_tr"] == ref["sigma_tr"]
    inf = run_mission(MissionSpec(**base, sigma_tr_samples="in_field", lane_overrun=0.0), ctl, "multi_swap", True, 1).metrics
    lan = run_mission(MissionSpec(**base, lane_overrun=0.0), ctl, "multi_swap", True, 1).metrics
    # the whole in-field track includes the turns, so its spread is at least the lane legs'
    assert inf["sigma_tr"][0] >= lan["sigma_tr"][0]
    tight = run_mission(MissionSpec(**base, convergence_tol=0.2), ctl, "multi_swap", True, 1).metrics
    assert tight["convergence_mean_s"] >= ref["convergence_mean_s"]
    adj = run_mission(MissionSpec(**base, follower_reference="adjacent"), ctl, "multi_swap", True, 1).metrics
    assert math.isfinite(adj["t_total_min"]) and adj["min_separation"] > 15.0
