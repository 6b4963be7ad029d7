"""Campaign layer, local path: seeds, statistics, chunk store, resume, chunking invariance.

The batched simulator is the stand-in of ``test_campaign_standin`` (same signature and seed
contract as :func:`lqgltr.mission.run_batch`); tests with the real simulator are in
``test_campaign_mission.py``.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import scipy.stats
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import ValidationError
from test_campaign_standin import standin_batch

from lqgltr.campaign.config import CampaignSpec, CaseSpec, CoefficientSweep, RobustnessSpec
from lqgltr.campaign.execute import MissionJob, batch_metrics, execute, make_tasks
from lqgltr.campaign.identity import digest
from lqgltr.campaign.runner import monte_carlo, summarize
from lqgltr.campaign.seeds import perturbation_rng, run_seed, run_seeds
from lqgltr.campaign.stats import summarize_samples
from lqgltr.campaign.store import ChunkStore

TWO_CASES = [CaseSpec(scenario="single", current=False), CaseSpec(scenario="multi_swap", current=True)]


def _camp(**kw):
    base = {"runs": 10, "seed": 7, "chunk_size": 3, "workers": 1, "cases": TWO_CASES}
    base.update(kw)
    return CampaignSpec(**base)


def _same(a, b):
    assert a.table1.keys() == b.table1.keys()
    for k in a.table1:
        assert a.table1[k].keys() == b.table1[k].keys()
        for m in a.table1[k]:
            np.testing.assert_array_equal(a.table1[k][m], b.table1[k][m])


# ------------------------------------------------------------------------------ seeds
def test_run_seed_is_spawned_child():
    """Run i's seed equals SeedSequence(seed).spawn(n)[i] for every n > i (NumPy docs)."""
    for n in (5, 17):
        kids = np.random.SeedSequence(123).spawn(n)
        for i in (0, 3, 4):
            np.testing.assert_array_equal(kids[i].generate_state(4), run_seed(123, i).generate_state(4))
    got = run_seeds(123, 2, 5)
    assert [s.spawn_key for s in got] == [(2,), (3,), (4,)]
    with pytest.raises(ValueError, match="^seed:"):
        run_seed(-1, 0)
    with pytest.raises(ValueError, match="^stop:"):
        run_seeds(1, 5, 2)


def test_perturbation_stream_is_independent_of_runs():
    a = perturbation_rng(3, 2).random(3)
    b = perturbation_rng(3, 2).random(3)
    np.testing.assert_array_equal(a, b)
    run_draw = np.random.default_rng(run_seed(3, 2)).random(3)
    assert not np.allclose(a, run_draw)


# ------------------------------------------------------------------------------ stats
def test_student_t_interval_published_example():
    """Montgomery & Runger, Applied Statistics and Probability for Engineers, Example 8-5
    (alloy adhesion, n = 22, x̄ = 13.71, s = 3.55): 95 % CI 12.14 <= mu <= 15.28."""
    z = np.random.default_rng(0).normal(size=22)
    x = 13.71 + 3.55 * (z - z.mean()) / z.std(ddof=1)
    s = summarize_samples(x)
    assert s.n == 22 and s.mean == pytest.approx(13.71) and s.std == pytest.approx(3.55)
    assert round(s.ci_low, 2) == 12.14 and round(s.ci_high, 2) == 15.28


@settings(max_examples=30, deadline=None)
@given(st.lists(st.floats(-1e3, 1e3), min_size=2, max_size=40), st.sampled_from([0.9, 0.95, 0.99]))
def test_interval_matches_scipy(xs, level):
    s = summarize_samples(xs, level)
    x = np.asarray(xs)
    if np.std(x, ddof=1) > 1e-9:
        lo, hi = scipy.stats.t.interval(level, len(x) - 1, loc=x.mean(), scale=scipy.stats.sem(x))
        assert s.ci_low == pytest.approx(lo, rel=1e-9, abs=1e-9)
        assert s.ci_high == pytest.approx(hi, rel=1e-9, abs=1e-9)
    assert s.ci_low <= s.mean <= s.ci_high


def test_interval_coverage():
    """Over 4000 normal samples of size 8 the 95 % interval covers the mean 95 +/- 1.1 % of the
    time (3 binomial standard deviations)."""
    rng = np.random.default_rng(11)
    hits = 0
    for _ in range(4000):
        s = summarize_samples(rng.normal(2.0, 3.0, size=8))
        hits += s.ci_low <= 2.0 <= s.ci_high
    assert abs(hits / 4000 - 0.95) < 3 * math.sqrt(0.95 * 0.05 / 4000)


def test_stats_edge_cases():
    s = summarize_samples([1.0, np.nan, 3.0, np.inf])
    assert s.n == 2 and s.n_nonfinite == 2 and s.mean == 2.0
    one = summarize_samples([4.0])
    assert one.mean == 4.0 and math.isnan(one.ci_low)
    assert summarize_samples([]).n == 0
    assert one.to_json_dict()["ci"] == [None, None]
    with pytest.raises(ValueError, match="^level:"):
        summarize_samples([1, 2], level=1.5)
    with pytest.raises(ValueError, match="^samples:"):
        summarize_samples([[1, 2], [3, 4]])


# ------------------------------------------------------------------------------ config
def test_config_defaults_and_forbid():
    c = CampaignSpec()
    assert [(x.scenario, x.current) for x in c.cases] == [
        ("single", False), ("multi", False), ("multi_swap", False),
        ("single", True), ("multi", True), ("multi_swap", True)]
    with pytest.raises(ValidationError, match="chunksize"):
        CampaignSpec(chunksize=3)
    with pytest.raises(ValidationError, match="runs"):
        CampaignSpec(runs=1)
    with pytest.raises(ValidationError, match="duplicate"):
        CampaignSpec(cases=[TWO_CASES[0], TWO_CASES[0]])
    with pytest.raises(ValidationError, match="speed"):
        RobustnessSpec(speed=[1.0, -1.0])
    with pytest.raises(ValidationError, match="range_pct"):
        CoefficientSweep(range_pct=120)


# ------------------------------------------------------------------------------ metrics
def test_batch_metrics_stacks_pads_and_drops():
    rows = [{"a": 1, "v": [1.0, 2.0], "name": "x", "n": {"b": 2}}, {"a": 2, "v": [3.0], "name": "y", "n": {"b": None}}]
    m = batch_metrics(rows, 2)
    assert set(m) == {"a", "v", "n.b"}
    np.testing.assert_array_equal(m["v"], [[1, 2], [3, np.nan]])
    assert np.isnan(m["n.b"][1])
    with pytest.raises(ValueError, match="^batch:"):
        batch_metrics(rows, 3)


def test_make_tasks_cover_all_runs():
    jobs = [MissionJob("a", None, None, "single", False), MissionJob("b", None, None, "multi", True)]
    tasks = make_tasks(jobs, {"a": 10, "b": 4}, 3)
    assert [(t.job, t.start, t.stop) for t in tasks] == [
        ("a", 0, 3), ("a", 3, 6), ("a", 6, 9), ("a", 9, 10), ("b", 0, 3), ("b", 3, 4)]


# ------------------------------------------------------------------------------ invariance
def test_results_independent_of_chunking_and_workers(tmp_path):
    """Same seed -> identical per-run numbers for chunk sizes 1, 4, 10 and 1 or 2 processes."""
    ref = monte_carlo({}, None, _camp(chunk_size=10), out_dir=tmp_path / "ref", batch_fn=standin_batch)
    for i, (chunk, workers) in enumerate([(1, 1), (4, 2), (3, 2)]):
        other = monte_carlo({}, None, _camp(chunk_size=chunk, workers=workers), out_dir=tmp_path / f"o{i}",
                            batch_fn=standin_batch)
        _same(ref, other)
    diff = monte_carlo({}, None, _camp(seed=8), out_dir=tmp_path / "s8", batch_fn=standin_batch)
    assert not np.array_equal(diff.case("single", False)["t_total_min"], ref.case("single", False)["t_total_min"])


def test_common_random_numbers_across_cases(tmp_path):
    """Run i of every case uses the same seed, so the first runs of a longer campaign equal
    a shorter campaign's."""
    short = monte_carlo({}, None, _camp(runs=4), out_dir=tmp_path / "a", batch_fn=standin_batch)
    long = monte_carlo({}, None, _camp(runs=9), out_dir=tmp_path / "b", batch_fn=standin_batch)
    for k in short.table1:
        np.testing.assert_array_equal(short.table1[k]["sigma_tr"], long.table1[k]["sigma_tr"][:4])


# ------------------------------------------------------------------------------ store / resume
class _Interrupt(Exception):
    pass


def _failing_after(n):
    """A batch function that crashes on every chunk after the first ``n`` chunks in task order
    (of ``_camp()``: chunks of 3 runs, first case first), whichever thread runs it."""
    first = (TWO_CASES[0].scenario, TWO_CASES[0].current)

    def fn(spec, controllers, scenario, current, seeds):
        if (scenario, current) != first or seeds[0].spawn_key[-1] >= 3 * n:
            raise _Interrupt("simulated crash")
        return standin_batch(spec, controllers, scenario, current, seeds)

    return fn


def test_interrupted_campaign_resumes_only_missing_chunks(tmp_path):
    fresh = monte_carlo({}, None, _camp(), out_dir=tmp_path / "fresh", batch_fn=standin_batch)
    assert fresh.stats.chunks_computed == 8 and fresh.stats.chunks_reused == 0
    out = tmp_path / "run"
    # identity pins the batch function's name, so the crashing one must claim the same identity
    with pytest.raises(_Interrupt):
        monte_carlo({}, None, _camp(), out_dir=out, batch_fn=_named_like_standin(_failing_after(3)))
    assert len(list((out / "chunks").glob("*.npz"))) == 3
    resumed = monte_carlo({}, None, _camp(), out_dir=out, batch_fn=standin_batch)
    assert (resumed.stats.chunks_reused, resumed.stats.chunks_computed) == (3, 5)
    assert (resumed.stats.runs_reused, resumed.stats.runs_computed) == (9, 11)
    _same(fresh, resumed)
    # delete one chunk, corrupt another: exactly those two are recomputed
    files = sorted((out / "chunks").glob("*.npz"))
    files[0].unlink()
    files[1].write_bytes(files[1].read_bytes()[:40])
    again = monte_carlo({}, None, _camp(), out_dir=out, batch_fn=standin_batch)
    assert (again.stats.chunks_computed, again.stats.chunks_reused) == (2, 6)
    _same(fresh, again)
    assert json.loads((out / "summary.json").read_text()) == json.loads((tmp_path / "fresh" / "summary.json").read_text())
    assert not list(out.glob(".*tmp-*")) and not list((out / "chunks").glob(".*tmp-*"))


def _named_like_standin(fn):
    fn.__module__ = standin_batch.__module__
    fn.__qualname__ = standin_batch.__qualname__
    return fn


def test_store_refuses_other_campaign(tmp_path):
    monte_carlo({}, None, _camp(), out_dir=tmp_path, batch_fn=standin_batch)
    with pytest.raises(ValueError, match="^out_dir: .* different campaign"):
        monte_carlo({"scale": 2.0}, None, _camp(), out_dir=tmp_path, batch_fn=standin_batch)
    with pytest.raises(ValueError, match="^out_dir:"):
        ChunkStore(tmp_path / "summary.json", "x")


def test_store_roundtrip_and_validation(tmp_path):
    s = ChunkStore(tmp_path, digest({"a": 1}))
    s.save("p/r000000-000002", (0, 2), {"x": np.array([1.0, 2.0])}, meta={"job": "p"})
    assert s.has("p/r000000-000002", (0, 2)) and not s.has("p/r000000-000002", (0, 3))
    np.testing.assert_array_equal(s.load("p/r000000-000002")["x"], [1.0, 2.0])
    with pytest.raises(ValueError, match=r"^arrays\.x:"):
        s.save("p/r000002-000004", (2, 4), {"x": np.zeros(3)})
    with pytest.raises(ValueError, match="^key:"):
        s.path("../evil")
    assert ChunkStore(tmp_path, digest({"a": 1})).keys() == ["p/r000000-000002"]


# ------------------------------------------------------------------------------ summary
def test_summarize_table1(tmp_path):
    res = monte_carlo({}, None, _camp(runs=30, chunk_size=7), out_dir=tmp_path, batch_fn=standin_batch)
    tab = summarize(res)
    row = tab.case("multi_swap", True)
    t = res.case("multi_swap", True)["t_total_min"]
    assert row["t_total_min"].mean == pytest.approx(t.mean())
    assert len(row["sigma_tr"]) == 3 and len(tab.case("single", False)["sigma_tr"]) == 1
    assert "label" not in row.metrics
    js = json.loads(json.dumps(res.to_json_dict()))
    r0 = js["campaign"]["table1"][1]
    assert r0["scenario"] == "multi_swap" and r0["current"] is True and r0["n_runs"] == 30
    lo, hi = r0["t_total_min"]["ci"]
    assert lo < r0["t_total_min"]["mean"] < hi
    assert js["campaign"]["level"] == 0.95
    with pytest.raises(ValueError, match="^level:"):
        summarize(res, level=2.0)
    with pytest.raises(ValueError, match="^scenario:"):
        tab.case("multi", False)


def test_progress_quiet_without_tty(tmp_path, capfd):
    monte_carlo({}, None, _camp(runs=4), out_dir=tmp_path / "a", batch_fn=standin_batch, progress=None)
    assert capfd.readouterr().err == ""
    monte_carlo({}, None, _camp(runs=4), out_dir=tmp_path / "b", batch_fn=standin_batch, progress=True)
    assert "run" in capfd.readouterr().err


def test_argument_validation(tmp_path):
    with pytest.raises(ValueError, match="^runs:"):
        monte_carlo({}, None, _camp(), out_dir=tmp_path, runs=1, batch_fn=standin_batch)
    with pytest.raises(ValueError, match="^seed:"):
        monte_carlo({}, None, _camp(), out_dir=tmp_path, seed=-3, batch_fn=standin_batch)
    with pytest.raises(ValueError, match="^workers:"):
        monte_carlo({}, None, _camp(), out_dir=tmp_path, workers=0, batch_fn=standin_batch)
    jobs = [MissionJob("a", {}, None, "single", False)]
    with pytest.raises(ValueError, match="^chunk_size:"):
        execute(standin_batch, jobs, runs=3, seed=0, chunk_size=0, store=ChunkStore(tmp_path / "s", "f"))


# ------------------------------------------------------------------------------ identity / sweeps
def test_digest_ignores_generated_system_names():
    """python-control names every system ``sys[N]`` from a global counter; the campaign
    fingerprint must depend on the matrices only."""
    import control

    a = control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]])
    b = control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]])
    assert a.name != b.name
    assert digest({"K": a}) == digest({"K": b})
    assert digest({"K": a}) != digest({"K": control.ss([[-2.0]], [[1.0]], [[1.0]], [[0.0]])})


def test_coefficient_points_grid_and_sampled():
    from lqgltr.campaign.robustness import coefficient_points

    grid = coefficient_points(CoefficientSweep(names=["n_ur", "y_uv"], levels=3, range_pct=20), seed=0)
    assert [(p.label, p.factors) for p in grid] == [
        ("n_ur x 0.8", {"n_ur": 0.8}), ("n_ur x 1", {"n_ur": 1.0}), ("n_ur x 1.2", {"n_ur": 1.2}),
        ("y_uv x 0.8", {"y_uv": 0.8}), ("y_uv x 1", {"y_uv": 1.0}), ("y_uv x 1.2", {"y_uv": 1.2})]
    few = coefficient_points(CoefficientSweep(mode="sampled", samples=3, range_pct=30), seed=4)
    many = coefficient_points(CoefficientSweep(mode="sampled", samples=10, range_pct=30), seed=4)
    assert [p.factors for p in few] == [p.factors for p in many[:3]]  # sample j independent of the count
    assert all(0.7 <= f <= 1.3 for p in many for f in p.factors.values())
    assert len(many[0].factors) > 10  # every non-zero hydrodynamic derivative is perturbed
    other = coefficient_points(CoefficientSweep(mode="sampled", samples=3, range_pct=30), seed=5)
    assert [p.factors for p in other] != [p.factors for p in few]
    with pytest.raises(ValueError, match="^coefficients.names:"):
        coefficient_points(CoefficientSweep(names=["nope"]), seed=0)


def test_controller_rate_update_gives_a_valid_mission_spec():
    from lqgltr.campaign.robustness import _apply, mission_update
    from lqgltr.mission.config import MissionSpec

    spec = MissionSpec()
    for hz in (2.0, 4.0, 5.0, 8.0, 20.0):
        new = _apply(spec, mission_update(spec, "controller_rate", hz), "controller_rate")
        assert new.controller_rate == hz
        assert new.substeps * new.dt == pytest.approx(1.0 / hz)
    with pytest.raises(ValueError, match="^campaign.robustness.speed:"):
        _apply(spec, mission_update(spec, "speed", 9.0), "speed")


def test_break_plots_mark_unstable_points():
    from matplotlib.figure import Figure

    from lqgltr.campaign import plots
    from lqgltr.campaign.robustness import LoopCheck, RobustnessResult, SweepPoint

    ok = (LoopCheck("leader", True, -0.4, 1.2, (0.2, 5.0), 60.0), LoopCheck("follower", True, -0.3, 1.1, (0.2, 5.0), 58.0))
    bad = (LoopCheck("leader", False, 0.1, 0.0, (1.0, 1.0), 0.0), ok[1])
    pts = [SweepPoint(f"c/a={f}", "coefficient", f"a x {f}", f, {"a": f}) for f in (0.5, 1.0)]
    pts += [SweepPoint("n", "nominal", "nominal", None, mission=True),
            SweepPoint("s", "speed", "speed 2", 2.0, {}, {"speed": 2.0}, True)]
    loops = {"c/a=0.5": bad, "c/a=1.0": ok, "n": ok, "s": ok}
    samples = {"n": {"t_total_min": np.array([20.0, 21.0])}, "s": {"t_total_min": np.array([18.0, np.nan])}}
    res = RobustnessResult(tuple(pts), loops, samples, 2, "multi_swap", True)
    assert [p.key for p in res.broken()] == ["c/a=0.5", "s"]
    fig = plots.plot_coefficient_sweep(res)
    assert isinstance(fig, Figure)
    assert [t.get_text() for t in fig.axes[0].texts] == ["x"]
    assert isinstance(plots.plot_robustness(res), Figure)
    sampled = RobustnessResult(
        (SweepPoint("k0", "coefficient", "joint sample 0", 0, {"a": 0.6, "b": 1.1}),
         SweepPoint("k1", "coefficient", "joint sample 1", 1, {"a": 1.2, "b": 0.9})),
        {"k0": bad, "k1": ok}, {}, 0, "multi_swap", True)
    fig2 = plots.plot_coefficient_sweep(sampled)
    assert "1 unstable" in fig2.axes[0].get_title()
    js = res.to_json_dict()
    assert js["broken"] == ["c/a=0.5", "s"] and js["points"][3]["metrics"]["t_total_min"]["n_nonfinite"] == 1


def test_equal_runs_give_a_zero_width_interval():
    """Runs that differ only in the mine field have identical times: std 0, interval [x, x]
    exactly (not the ~1e-14 spread of a floating-point mean)."""
    s = summarize_samples([51.34] * 100)
    assert (s.mean, s.std, s.ci_low, s.ci_high, s.n) == (51.34, 0.0, 51.34, 51.34, 100)
