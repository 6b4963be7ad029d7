"""Tests of the command-line edge: atomic output (lqgltr._io) and the ``lqgltr`` commands."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

from lqgltr._io import atomic_output_dir, dumps_json, to_jsonable, write_json, write_npz


# --------------------------------------------------------------------------- _io
def test_atomic_dir_creates_new_directory_and_parents(tmp_path):
    final = tmp_path / "a" / "b" / "out"
    with atomic_output_dir(final) as stage:
        assert stage.parent == final.parent and stage != final
        assert not final.exists()
        (stage / "x.txt").write_text("1")
        (stage / "sub").mkdir()
        (stage / "sub" / "y.txt").write_text("2")
    assert (final / "x.txt").read_text() == "1"
    assert (final / "sub" / "y.txt").read_text() == "2"
    assert sorted(p.name for p in final.parent.iterdir()) == ["out"]  # no staging left


def test_atomic_dir_merges_keeps_unrewritten_files(tmp_path):
    final = tmp_path / "out"
    final.mkdir()
    (final / "keep.txt").write_text("old")
    (final / "replace.txt").write_text("old")
    (final / "d").mkdir()
    (final / "d" / "k.txt").write_text("old")
    with atomic_output_dir(final) as stage:
        (stage / "replace.txt").write_text("new")
        (stage / "d").mkdir()
        (stage / "d" / "n.txt").write_text("new")
    assert (final / "keep.txt").read_text() == "old"
    assert (final / "replace.txt").read_text() == "new"
    assert (final / "d" / "k.txt").read_text() == "old"
    assert (final / "d" / "n.txt").read_text() == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_atomic_dir_failure_leaves_target_untouched(tmp_path):
    final = tmp_path / "out"
    final.mkdir()
    (final / "report.html").write_text("previous")
    before = {p.name: p.read_text() for p in final.iterdir()}
    with pytest.raises(RuntimeError), atomic_output_dir(final) as stage:
        (stage / "report.html").write_text("half")
        (stage / "new.txt").write_text("half")
        raise RuntimeError("boom")
    assert {p.name: p.read_text() for p in final.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_atomic_dir_failure_removes_created_parents(tmp_path):
    final = tmp_path / "x" / "y" / "out"
    with pytest.raises(ValueError), atomic_output_dir(final) as stage:
        (stage / "f").write_text("1")
        raise ValueError("bad")
    assert list(tmp_path.iterdir()) == []


def test_atomic_dir_refuses_file_target(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(OSError, match="^out: "), atomic_output_dir(f):
        pass
    assert f.read_text() == "x"


def test_json_conversion_rules():
    obj = {
        "b": np.array([[1.0, -0.0], [np.inf, np.nan]]),
        "a": (np.int64(3), np.float32(0.5), np.bool_(True)),
        "c": 1 + 2j,
        "d": Path("p/q"),
    }
    out = to_jsonable(obj)
    assert out == {
        "a": [3, 0.5, True],
        "b": [[1.0, 0.0], ["inf", None]],
        "c": {"re": 1.0, "im": 2.0},
        "d": "p/q",
    }
    text = dumps_json(obj)
    assert text.index('"a"') < text.index('"b"') < text.index('"c"')
    assert json.loads(text) == out
    assert to_jsonable(0.1 + 0.2) == 0.30000000000000004  # shortest round-trip repr
    assert to_jsonable(0.1 + 0.2, digits=12) == 0.3
    with pytest.raises(TypeError, match="^obj: "):
        to_jsonable(object())
    # round-off in matrices is zeroed relative to the matrix; vectors are left alone
    M = np.array([[100.0, 3e-9], [-2e-15, 1.0]])
    assert to_jsonable(M, clean=1e-12) == [[100.0, 3e-9], [0.0, 1.0]]
    assert to_jsonable(np.array([1e-9, 1e6]), clean=1e-12) == [1e-9, 1e6]
    assert to_jsonable(np.array([[1e-16j + 2.0]]), clean=1e-12) == [[{"re": 2.0, "im": 0.0}]]
    text = dumps_json({"m": np.eye(2), "z": [1 + 2j]})
    assert '[1.0, 0.0]' in text and '{"im": 2.0, "re": 1.0}' in text


def test_write_json_and_npz_are_byte_deterministic(tmp_path):
    rng = np.random.default_rng(0)
    arrays = {"t": np.linspace(0, 1, 50), "x": rng.standard_normal((3, 50)), "n": np.arange(4)}
    p1 = write_npz(tmp_path / "a.npz", arrays)
    os.utime(tmp_path, None)
    p2 = write_npz(tmp_path / "b.npz", dict(reversed(list(arrays.items()))))
    assert p1.read_bytes() == p2.read_bytes()
    with np.load(p1) as z:
        assert sorted(z.files) == ["n", "t", "x"]
        np.testing.assert_array_equal(z["x"], arrays["x"])
    j1 = write_json(tmp_path / "a.json", {"z": arrays["x"], "a": 1})
    j2 = write_json(tmp_path / "b.json", {"a": 1, "z": arrays["x"]})
    assert j1.read_bytes() == j2.read_bytes()
    with pytest.raises(ValueError, match="^arrays"):
        write_npz(tmp_path / "c.npz", {"o": np.array([object()])})


# --------------------------------------------------------------------------- the lqgltr command
import subprocess
import sys

import yaml

import lqgltr
from lqgltr import cli

ROOT = Path(__file__).resolve().parents[1]
STUDIES = ROOT / "studies"

_P = {
    "name": "leader", "A": [[0.0, 1.0], [0.0, 0.0]], "B": [[0.0], [1.0]], "C": [[1.0, 0.0]],
    "Q": [1.0, 1.0], "R": 1.0, "W0": [1.0, 1.0], "V": 1.0, "rho": [1.0, 1e4, 1e8],
}
#: A double integrator twice, named like the mission's default plants (so the plant names resolve;
#: the mission's pre-check of their shape refuses them, see the unstabilizable case).
TOY = {"name": "toy", "plants": [_P, {**_P, "name": "follower"}]}


def run(argv, capsys):
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def write_cfg(tmp_path, data, name="study.yaml"):
    p = tmp_path / name
    p.write_text(data if isinstance(data, str) else yaml.safe_dump(data))
    return p


def test_version(capsys):
    code, out, err = run(["--version"], capsys)
    assert code == 0 and out.strip() == f"lqgltr {lqgltr.__version__}" and err == ""


def _toy_with(**changes):
    d = copy.deepcopy(TOY)
    d["plants"][0].update(changes)
    return d


import copy

BAD_CONFIGS = [
    ("unknown key", {**TOY, "colour": 1}, "colour: unknown key"),
    ("bad yaml", "name: x\nplants: [\n", "config: invalid YAML at line"),
    ("duplicate key", "name: a\nname: b\n", "config: invalid YAML at line 2, column 1: duplicate key 'name'"),
    ("wrong shape", _toy_with(Q=[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]), "plants[0].Q: expected 2x2, got 3x3"),
    ("not PSD", _toy_with(V=-1.0), "plants[0].V: must be positive definite"),
    ("unstabilizable", _toy_with(A=[[1.0, 0.0], [0.0, -1.0]]), "plants[0].A: (A, B) not stabilizable"),
    ("unknown model", {"name": "t", "plants": [{k: v for k, v in TOY["plants"][0].items() if k not in "ABC"} | {"model": "boat"}]},
     "plants[0].model: unknown model 'boat'"),
    ("mission plant", {**TOY, "mission": {"leader_plant": "leader", "follower_plant": "nobody"}},
     "mission.follower_plant: no plant named 'nobody'"),
]


@pytest.mark.parametrize("command", ["design", "simulate", "report", "sweep"])
@pytest.mark.parametrize("desc,data,prefix", BAD_CONFIGS, ids=[b[0] for b in BAD_CONFIGS])
def test_invalid_config_exit_2_one_line_nothing_written(tmp_path, capsys, command, desc, data, prefix):
    if desc == "unstabilizable" and command in ("simulate", "sweep"):
        # the toy plants are not the vehicle's shape: the mission's pre-check (lqgltr.study_checks)
        # refuses them before the design would find the unstabilizable plant
        prefix = "mission.leader_plant: plant 'leader' has 1 measured output"
    cfg = write_cfg(tmp_path, data)
    out_dir = tmp_path / "out" / "deeper"
    code, out, err = run([command, cfg, "--out", out_dir], capsys)
    assert code == 2
    assert err.count("\n") == 1 and err.startswith(f"lqgltr: error: {prefix}"), err
    assert "Traceback" not in err and out == ""
    assert not (tmp_path / "out").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["study.yaml"]


@pytest.mark.parametrize(
    "argv,prefix",
    [
        ([], "COMMAND: required argument is missing"),
        (["design"], "CONFIG: required argument is missing"),
        (["design", "{cfg}", "--bogus"], "--bogus: unrecognized argument"),
        (["sweep", "{cfg}", "--runs", "x"], "--runs: expected an integer, got 'x'"),
        (["sweep", "{cfg}", "--runs", "0"], "--runs: must be >= 1, got 0"),
        (["sweep", "{cfg}", "--runs", "1"], "--runs: must be >= 2"),
        (["simulate", "{cfg}", "--seed", "-1"], "--seed: must be >= 0, got -1"),
        (["frobnicate", "{cfg}"], "COMMAND: invalid choice: 'frobnicate'"),
        (["design", "{missing}"], "config: file not found: "),
        (["design", "{cfg}", "--out", "{file}"], "--out: "),
        (["design", "{cfg}", "--out", "{file}/sub/out"], "output: "),
    ],
)
def test_invalid_arguments_exit_2_one_line(tmp_path, capsys, argv, prefix):
    cfg = write_cfg(tmp_path, TOY)
    afile = tmp_path / "afile"
    afile.write_text("x")
    argv = [a.format(cfg=cfg, missing=tmp_path / "nope.yaml", file=afile) for a in argv]
    code, out, err = run(argv, capsys)
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith(f"lqgltr: error: {prefix}"), err
    assert out == ""
    assert afile.read_text() == "x"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile", "study.yaml"]


def test_internal_error_exit_1_traceback_only_with_debug(tmp_path, capsys, monkeypatch):
    import lqgltr.study

    def boom(cfg):
        raise RuntimeError("kaput")

    monkeypatch.setattr(lqgltr.study, "design_study", boom)
    cfg = write_cfg(tmp_path, TOY)
    code, _, err = run(["design", cfg, "--out", tmp_path / "o"], capsys)
    assert code == 1 and err.count("\n") == 1
    assert err.startswith("lqgltr: internal error: RuntimeError: kaput") and "Traceback" not in err
    code, _, err = run(["--debug", "design", cfg, "--out", tmp_path / "o"], capsys)
    assert code == 1 and "Traceback" in err and "kaput" in err
    assert not (tmp_path / "o").exists()


def test_failed_design_leaves_existing_output_untouched(tmp_path, capsys):
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    (out_dir / "design.json").write_text("previous")
    cfg = write_cfg(tmp_path, _toy_with(A=[[1.0, 0.0], [0.0, -1.0]]))
    code, _, err = run(["design", cfg, "--out", out_dir], capsys)
    assert code == 2 and "plants[0].A" in err
    assert [p.name for p in out_dir.iterdir()] == ["design.json"]
    assert (out_dir / "design.json").read_text() == "previous"


def test_design_literature_study_is_byte_deterministic(tmp_path, capsys):
    """Same config -> identical design.json and figure bytes; unrelated files in --out are kept."""
    a, b = tmp_path / "a", tmp_path / "b"
    b.mkdir()
    (b / "notes.txt").write_text("keep me")
    for d in (a, b):
        code, out, err = run(["design", STUDIES / "distillation_lv.yaml", "--out", d], capsys)
        assert code == 0, err
        assert "column" in out and err == ""
    names = sorted(p.name for p in a.iterdir())
    assert names == ["design.json", "recovery_column.png", "recovery_column.svg",
                     "rho_family_column.png", "rho_family_column.svg"]
    for n in names:
        assert (a / n).read_bytes() == (b / n).read_bytes(), n
    assert (b / "notes.txt").read_text() == "keep me"


def test_design_draws_its_plots_while_it_computes_the_robust_margin(tmp_path, capsys, monkeypatch):
    """The plot workers start as soon as the design exists and draw while this process computes
    the robust stability margin; the files are those of a run that draws them in-process."""
    import lqgltr.robust_study

    events = []
    real_figures, real_robust = cli.design_figures, lqgltr.robust_study.study_robustness

    def figures(design, **kw):
        pool = real_figures(design, **kw)
        events.append(("figures", pool))
        return pool

    def robust(design, **kw):
        events.append(("robust", events[-1][1].in_workers if events else None))
        return real_robust(design, **kw)

    monkeypatch.setattr(cli, "design_figures", figures)
    monkeypatch.setattr(lqgltr.robust_study, "study_robustness", robust)
    runs = {}
    for workers in ("2", "1"):
        monkeypatch.setenv("LQGLTR_FIGURE_WORKERS", workers)
        events.clear()
        code, _, err = run(["design", STUDIES / "distillation_lv.yaml", "--out", tmp_path / workers], capsys)
        assert code == 0, err
        assert [e[0] for e in events] == ["figures", "robust"] and events[1][1] == (workers == "2")
        runs[workers] = {p.name: p.read_bytes() for p in (tmp_path / workers).iterdir()}
    assert runs["1"] == runs["2"] and len(runs["1"]) == 5


def test_design_remus_study_default_out_dir(tmp_path, capsys, monkeypatch):
    """`lqgltr design studies/remus_platoon.yaml` writes reports/remus_platoon/ under the cwd."""
    monkeypatch.chdir(tmp_path)
    code, out, err = run(["design", STUDIES / "remus_platoon.yaml"], capsys)
    assert code == 0, err
    d = tmp_path / "reports" / "remus_platoon"
    assert {"design.json", "recovery_leader.svg", "recovery_follower.png", "rho_family_follower.svg"} <= {
        p.name for p in d.iterdir()
    }
    data = json.loads((d / "design.json").read_text())
    assert [p["name"] for p in data["plants"]] == ["leader", "follower"]
    for p in data["plants"]:
        assert {"target", "squaring_up", "recovery", "chosen", "controller", "closed_loop_poles",
                "margins", "lqr_guarantees"} <= set(p)
        assert p["chosen"]["error"] <= p["recovery"]["tol"]
        assert len(p["squaring_up"]["dummy"]) == 5
        # designed at 10 Hz (docs/discrete.md): zeros inside the unit circle, a 0.1 s compensator;
        # the continuous LQR guarantee check does not apply (null), see tests/test_study.py
        assert all(abs(complex(z["re"], z["im"])) < 1 for z in p["squaring_up"]["zeros"])
        assert p["controller"]["dt"] == 0.1 and p["lqr_guarantees"] is None
    lines = out.splitlines()
    assert lines[0].split()[:2] == ["plant", "n"] and lines[2].startswith("leader") and lines[3].startswith("follower")
    # the margins summary puts target, plain LQG and LQG/LTR side by side, at the plant input
    margin_rows = [ln for ln in lines if ln.startswith(("leader ", "follower ")) and " input " in ln]
    assert len(margin_rows) == 6
    assert [("LQR target" in r, "LQG (ρ = 0)" in r, "LQG/LTR" in r) for r in margin_rows[:3]] == [
        (True, False, False), (False, True, False), (False, False, True)]
    # discrete LQR (10 Hz): |1 + l_i| >= beta_i = sqrt(R_ii / H_ii), H = R + B^T P B, on the decoupled
    # thrust and rudder channels, so sigma_min(I + L) >= min beta = sqrt(17.75 / 20.576) = 0.9288
    # (discrete return difference; the continuous bound 1 of Kalman 1964; tests/test_study.py)
    assert float(margin_rows[0].split()[-1]) >= round(np.sqrt(17.75 / 20.5761), 3)
    assert (d / "recovery_leader.svg").read_text().lstrip().startswith("<?xml")


def test_console_script_runs(tmp_path):
    """The installed entry point gives the same exit codes as main()."""
    exe = [sys.executable, "-m", "lqgltr.cli"]
    r = subprocess.run(exe + ["--version"], capture_output=True, text=True, timeout=120, check=False)
    assert r.returncode == 0 and r.stdout.strip() == f"lqgltr {lqgltr.__version__}"
    r = subprocess.run(exe + ["design", str(tmp_path / "none.yaml")], capture_output=True, text=True, timeout=120, check=False)
    assert r.returncode == 2 and r.stderr.startswith("lqgltr: error: config: file not found")
    assert r.stderr.count("\n") == 1


from hypothesis import given, settings
from hypothesis import strategies as st

_names = st.sampled_from(["a.json", "b.svg", "c.png", "sub/d.txt", "sub/e.txt", "f"])


@settings(max_examples=40, deadline=None)
@given(old=st.dictionaries(_names, st.binary(max_size=5), max_size=5),
       new=st.dictionaries(_names, st.binary(max_size=5), max_size=5),
       fail=st.booleans())
def test_atomic_dir_merge_property(tmp_path_factory, old, new, fail):
    """After success the directory holds old files overridden by new ones; after a failure, old only."""
    root = tmp_path_factory.mktemp("prop")
    final = root / "out"
    for rel, text in old.items():
        (final / rel).parent.mkdir(parents=True, exist_ok=True)
        (final / rel).write_bytes(text)

    def snapshot():
        if not final.exists():
            return None
        return {p.relative_to(final).as_posix(): p.read_bytes() for p in final.rglob("*") if p.is_file()}

    before = snapshot()
    try:
        with atomic_output_dir(final) as stage:
            for rel, text in new.items():
                (stage / rel).parent.mkdir(parents=True, exist_ok=True)
                (stage / rel).write_bytes(text)
            if fail:
                raise KeyError("stop")
    except KeyError:
        assert snapshot() == before
    else:
        assert snapshot() == ({**old, **new} if (old or new) else {})
    assert [p.name for p in root.iterdir()] in ([], ["out"])


def test_simulate_sweep_report_on_a_small_field(tmp_path, capsys):
    """`simulate` writes the six Table 1 rows and the trajectories; `sweep` writes its campaign
    under <report dir>/campaign/ and `report` picks it up (Table 1 with intervals).

    The paper's study with a one-strip field (mission settings only) and no PDF, so it is quick.
    """
    d = yaml.safe_load((STUDIES / "remus_platoon.yaml").read_text())
    d["name"] = "mini"
    d["mission"].update(field_length=60.0, field_width=135.0, mine_count=5, time_limit=900.0)
    d["campaign"] = {"runs": 2, "workers": 1, "chunk_size": 2,
                     "cases": [{"scenario": "multi_swap", "current": True}]}
    d["report"] = {"pdf": False}
    cfg = write_cfg(tmp_path, d)
    code, out, err = run(["simulate", cfg, "--out", tmp_path / "sim", "--seed", "7"], capsys)
    assert code == 0, err
    res = json.loads((tmp_path / "sim" / "results.json").read_text())
    assert res["seed"] == 7 and res["study"] == "mini"
    cases = [(r["scenario"], r["current"]) for r in res["table1"]]
    assert sorted(cases) == sorted((s, c) for s in ("single", "multi", "multi_swap") for c in (False, True))
    assert all(len(r["sigma_tr"]) == (1 if r["scenario"] == "single" else 3) for r in res["table1"])
    with np.load(tmp_path / "sim" / "trajectories.npz") as z:
        assert any(k.startswith("multi_swap_current/") for k in z.files)
    assert out.splitlines()[0].startswith("scenario")
    rep = tmp_path / "reports" / "mini"
    code, out, err = run(["sweep", cfg, "--out", rep / "campaign"], capsys)
    assert code == 0, err
    assert (rep / "campaign" / "summary.json").is_file() and "multi_swap" in out
    code, out, err = run(["report", cfg, "--out", rep], capsys)
    assert code == 0, err
    assert {"report.html", "results.json", "figures", "campaign"} <= {p.name for p in rep.iterdir()}
    results = json.loads((rep / "results.json").read_text())
    assert results["campaign_table1"][0]["n_runs"] == 2


def test_simulate_writes_the_counterpart_plant(tmp_path, capsys):
    """`simulate` also flies the design on the nonlinear Prestero plant, same seeds
    (issue 4: "report both"); results.json gains `counterpart_plant` in the table1 row format."""
    d = yaml.safe_load((STUDIES / "remus_platoon.yaml").read_text())
    d["name"] = "mini"
    d["mission"].update(field_length=60.0, field_width=135.0, mine_count=5, time_limit=900.0)
    cfg = write_cfg(tmp_path, d)
    code, out, err = run(["simulate", cfg, "--out", tmp_path / "sim", "--seed", "7"], capsys)
    assert code == 0, err
    res = json.loads((tmp_path / "sim" / "results.json").read_text())
    assert res["plant"] == "linear"
    other = res["counterpart_plant"]
    assert other["plant"] == "nonlinear" and other["coefficients"] == "prestero"
    assert [(r["scenario"], r["current"]) for r in other["table1"]] == [(r["scenario"], r["current"]) for r in res["table1"]]
    assert all(set(r) == set(s) for r, s in zip(other["table1"], res["table1"]))
    assert other["acceptance_radius_m"] > res["acceptance_radius_m"]
    assert [r["t_total_min"] for r in other["table1"]] != [r["t_total_min"] for r in res["table1"]]
    assert "on the nonlinear plant (same seeds" in out


# --------------------------------------------------------------------------- typed errors, registry
def test_only_input_errors_exit_2_other_value_errors_are_internal(tmp_path, capsys, monkeypatch):
    """A ValueError that is not an InputError (numpy's own, say) is an internal error, exit 1,
    even when its text looks like "field: reason"."""
    import lqgltr.study
    from lqgltr.errors import InputError

    cfg = write_cfg(tmp_path, TOY)

    def numpy_like(cfg):
        raise ValueError("plants[0].Q: operands could not be broadcast together")

    monkeypatch.setattr(lqgltr.study, "design_study", numpy_like)
    code, out, err = run(["design", cfg, "--out", tmp_path / "o"], capsys)
    assert code == 1 and err.count("\n") == 1, err
    assert err.startswith("lqgltr: internal error: ValueError: plants[0].Q: operands") and "rerun with --debug" in err

    def refused(cfg):
        raise InputError("plants[0].Q", "refused")

    monkeypatch.setattr(lqgltr.study, "design_study", refused)
    code, out, err = run(["design", cfg, "--out", tmp_path / "o"], capsys)
    assert (code, err) == (2, "lqgltr: error: plants[0].Q: refused\n")
    code, out, err = run(["--debug", "design", cfg, "--out", tmp_path / "o"], capsys)
    assert code == 2 and "Traceback" in err and err.rstrip().endswith("lqgltr: error: plants[0].Q: refused")
    assert not (tmp_path / "o").exists()


def test_usage_errors_are_typed():
    from lqgltr.errors import InputError

    with pytest.raises(cli.UsageError) as info:
        cli.parse_args(["sweep", "x.yaml", "--runs", "0"])
    assert isinstance(info.value, InputError) and (info.value.argument, info.value.reason) == ("--runs", "must be >= 1, got 0")
    with pytest.raises(cli.UsageError) as info:
        cli.parse_args(["design"])
    assert info.value.argument == "CONFIG"
    with pytest.raises(cli.UsageError) as info:
        cli.parse_args(["sweep", "x.yaml", "--s", "1"])  # ambiguous abbreviation: argparse's own text
    assert info.value.argument == "arguments" and "--s" in info.value.reason


def test_command_registry_is_the_dispatcher(tmp_path, capsys, monkeypatch):
    """A command added with @command appears in --help and runs; study commands take CONFIG."""
    monkeypatch.setattr(cli, "COMMANDS", dict(cli.COMMANDS))
    seen = {}

    @cli.command("echo", "print the config path", lambda p: p.add_argument("--times", type=int, default=1))
    def cmd_echo(args):
        seen["args"] = (args.config, args.times, args.out)
        return 0

    assert list(cli.COMMANDS)[:4] == ["design", "simulate", "report", "sweep"]
    code, out, err = run(["echo", "a.yaml", "--times", "3"], capsys)
    assert code == 0 and seen["args"] == ("a.yaml", 3, None)
    code, out, err = run(["--help"], capsys)
    assert code == 0 and "echo" in out and "print the config path" in out
    with pytest.raises(ValueError, match="^name: command 'echo' is already registered"):
        cli.command("echo", "again")(cmd_echo)


def test_closed_stdout_ends_quietly_after_the_files_are_written(tmp_path):
    """`lqgltr design ... | head -1`: the reader leaves before the summary is printed; the command
    still writes its files, prints no error line and exits 141 (the shell's SIGPIPE status)."""
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "lqgltr.cli", "design", str(ROOT / "studies" / "inverted_pendulum.yaml"),
                             "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, cwd=tmp_path)
    proc.stdout.close()  # the reader is gone before anything is printed
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=600) == 141, err
    assert err == ""
    assert (out / "design.json").is_file()


def test_simulate_by_default_leaves_the_report_directory_alone(tmp_path, capsys, monkeypatch):
    """`simulate` writes reports/<study>/simulate/ by default: its results.json (Table 1 of one
    seed) once replaced the committed report's results.json of the same name (2026-12-21)."""
    d = yaml.safe_load((STUDIES / "remus_platoon.yaml").read_text())
    d["name"] = "mini"
    d["mission"].update(field_length=60.0, field_width=135.0, mine_count=5, time_limit=900.0)
    cfg = write_cfg(tmp_path, d)
    report_dir = tmp_path / "reports" / "mini"
    report_dir.mkdir(parents=True)
    (report_dir / "results.json").write_text('{"report": true}\n')
    monkeypatch.chdir(tmp_path)
    code, out, err = run(["simulate", cfg, "--seed", "7"], capsys)
    assert code == 0, err
    assert (report_dir / "results.json").read_text() == '{"report": true}\n'
    res = json.loads((report_dir / "simulate" / "results.json").read_text())
    assert res["seed"] == 7 and (report_dir / "simulate" / "trajectories.npz").is_file()
    assert str(Path("reports") / "mini" / "simulate") in out
