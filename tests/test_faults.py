"""Fault cases of issue 13, run in CI: a worker killed during a campaign, a disk that fills up
and a resumed campaign, a SIGKILLed writer's staging directory, two concurrent writers,
symbolic-link and ``.`` output directories at the command line, and the template sandbox.

The campaign cases use the stand-in simulator of ``test_campaign_standin`` (same seed contract
as the real one, no compiled kernel), so they take seconds.
"""

from __future__ import annotations

import errno
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from test_campaign_standin import standin_batch
from test_cli import TOY, run, write_cfg

from lqgltr import _atomic
from lqgltr._io import atomic_output_dir
from lqgltr.campaign.config import CampaignSpec, CaseSpec
from lqgltr.campaign.runner import monte_carlo
from lqgltr.config import parse_study
from lqgltr.errors import ConfigError, InputError
from lqgltr.report.render import render_html, resolve_template_dir

TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent
ENV = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(TESTS)])}


def _leftovers(*dirs: Path) -> list[str]:
    return sorted(p.name for d in dirs if d.is_dir() for p in d.iterdir() if ".tmp-" in p.name or ".old-" in p.name)


def _wait_for(path: Path, timeout: float = 60.0) -> None:
    t0 = time.monotonic()
    while not path.exists():
        if time.monotonic() - t0 > timeout:
            raise AssertionError(f"timed out waiting for {path}")
        time.sleep(0.01)


def _python(code: str, *args: object, **kw) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-c", code, *map(str, args)], env=ENV, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, **kw)


# ------------------------------------------------------------------------------ worker killed
_KILL_ONE_WORKER = """
import json, os, signal, sys, threading, time
from lqgltr.campaign.config import CampaignSpec, CaseSpec
from lqgltr.campaign.runner import monte_carlo
from test_campaign_standin import pid_reporting_batch

pid_dir, out = sys.argv[1], sys.argv[2]

def kill_first_worker():
    while not os.listdir(pid_dir):
        time.sleep(0.005)
    os.kill(int(os.listdir(pid_dir)[0]), signal.SIGKILL)

threading.Thread(target=kill_first_worker, daemon=True).start()
camp = CampaignSpec(runs=8, seed=3, chunk_size=2, workers=2, cases=[CaseSpec(scenario="single", current=False)])
res = monte_carlo({"pid_dir": pid_dir, "sleep": 0.5}, None, camp, out_dir=out, batch_fn=pid_reporting_batch)
print(json.dumps({"replaced": res.stats.pools_replaced, "computed": res.stats.chunks_computed,
                  "t": res.case("single", False)["t_total_min"].tolist()}))
"""


def test_killed_local_worker_is_replaced_and_the_campaign_finishes(tmp_path):
    """SIGKILL of one worker process mid-campaign: the lost chunks are rerun in a new pool,
    the campaign exits 0 with the numbers of an undisturbed run, and no resource_tracker
    warning (leaked semaphores of a pool that was never shut down) is printed."""
    pid_dir = tmp_path / "pids"
    pid_dir.mkdir()
    proc = _python(_KILL_ONE_WORKER, pid_dir, tmp_path / "camp")
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    assert "resource_tracker" not in err and "BrokenProcessPool" not in err
    assert "a local worker process died; rerunning" in err  # the warning says what happened
    got = json.loads(out)
    assert got["replaced"] >= 1 and got["computed"] == 4
    camp = CampaignSpec(runs=8, seed=3, chunk_size=2, workers=1, cases=[CaseSpec(scenario="single", current=False)])
    ref = monte_carlo({}, None, camp, out_dir=tmp_path / "ref", batch_fn=standin_batch)
    np.testing.assert_array_equal(got["t"], ref.case("single", False)["t_total_min"])
    index = json.loads((tmp_path / "camp" / "index.json").read_text())
    assert len(index["chunks"]) == 4


# ------------------------------------------------------------------------------ disk full
def _camp(**kw):
    base = {"runs": 10, "seed": 7, "chunk_size": 3, "workers": 1,
            "cases": [CaseSpec(scenario="single", current=False), CaseSpec(scenario="multi_swap", current=True)]}
    return CampaignSpec(**{**base, **kw})


def test_disk_full_during_index_write_then_resume(tmp_path, monkeypatch):
    """ENOSPC while the index is rewritten after the third chunk: no temporary file stays, and
    the resumed campaign's index lists every chunk (the third one found on disk)."""
    out = tmp_path / "camp"
    real = _atomic._write_all
    index_writes = {"n": 0}

    def filling_disk(fd, data):
        if os.readlink(f"/proc/self/fd/{fd}").startswith(str(out / ".index.json.tmp-")):
            index_writes["n"] += 1
            if index_writes["n"] == 4:  # the first write is the empty index, then one per chunk
                raise OSError(errno.ENOSPC, "No space left on device")
        real(fd, data)

    monkeypatch.setattr(_atomic, "_write_all", filling_disk)
    with pytest.raises(OSError, match="No space left"):
        monte_carlo({}, None, _camp(), out_dir=out, batch_fn=standin_batch)
    monkeypatch.setattr(_atomic, "_write_all", real)
    assert _leftovers(out, out / "chunks") == []
    assert len(list((out / "chunks").glob("*.npz"))) == 3
    assert len(json.loads((out / "index.json").read_text())["chunks"]) == 2  # the failed write's chunk is missing

    resumed = monte_carlo({}, None, _camp(), out_dir=out, batch_fn=standin_batch)
    assert (resumed.stats.chunks_reused, resumed.stats.chunks_computed) == (3, 5)
    index = json.loads((out / "index.json").read_text())
    on_disk = sorted(p.name for p in (out / "chunks").glob("*.npz"))
    assert sorted(e["file"] for e in index["chunks"].values()) == on_disk and len(on_disk) == 8
    assert all("job" in e and "runs" in e for e in index["chunks"].values())
    monte_carlo({}, None, _camp(), out_dir=tmp_path / "fresh", batch_fn=standin_batch)
    assert (out / "summary.json").read_bytes() == (tmp_path / "fresh" / "summary.json").read_bytes()
    assert _leftovers(out, out / "chunks") == []


def test_disk_full_at_the_command_line_exits_2_and_writes_nothing(tmp_path, capsys, monkeypatch):
    def full(fd, data):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(_atomic, "_write_all", full)
    cfg = write_cfg(tmp_path, TOY)
    code, _, err = run(["design", cfg, "--out", tmp_path / "o"], capsys)
    assert code == 2 and len(err.splitlines()) == 1 and "No space left on device" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["study.yaml"]


# ------------------------------------------------------------------------------ killed writer
_HANG_IN_STAGING = """
import sys, time
from pathlib import Path
from lqgltr._io import atomic_output_dir
with atomic_output_dir(sys.argv[1]) as stage:
    (stage / "report.html").write_text("partial" * 1000)
    Path(sys.argv[2]).touch()
    time.sleep(120)
"""


def test_staging_of_a_sigkilled_writer_is_cleaned_by_the_next_run(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "report.html").write_text("previous")
    ready = tmp_path / "ready"
    proc = _python(_HANG_IN_STAGING, out, ready)
    _wait_for(ready)
    # a live writer's staging area survives another run's cleanup
    with atomic_output_dir(out) as stage:
        (stage / "other.txt").write_text("o")
    assert len(_leftovers(tmp_path)) == 1
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=30)
    assert (out / "report.html").read_text() == "previous"  # the kill published nothing
    assert len(_leftovers(tmp_path)) == 1
    with atomic_output_dir(out) as stage:
        (stage / "report.html").write_text("new")
    assert _leftovers(tmp_path) == [] and (out / "report.html").read_text() == "new"


# ------------------------------------------------------------------------------ concurrency
_WRITER = """
import sys, time
from pathlib import Path
from lqgltr._io import atomic_output_dir
out, me, go = sys.argv[1:4]
with atomic_output_dir(out) as stage:
    (stage / "common.txt").write_text(me)
    (stage / f"{me}.txt").write_text(me)
    Path(f"{go}.{me}").touch()
    while not Path(go).exists():
        time.sleep(0.0005)
"""


@pytest.mark.parametrize("round_", range(3))
def test_two_concurrent_writers_to_a_new_out_both_succeed(tmp_path, round_):
    """Both writers stage, then publish at the same moment into a directory that does not exist
    yet: both exit 0, the directory holds both writers' files and the last writer's version of
    the file both wrote, and nothing else."""
    out, go = tmp_path / "new" / "out", tmp_path / "go"
    procs = [_python(_WRITER, out, me, go) for me in ("A", "B")]
    for me in ("A", "B"):
        _wait_for(Path(f"{go}.{me}"))
    go.touch()
    errs = [p.communicate(timeout=60)[1] for p in procs]
    assert [p.returncode for p in procs] == [0, 0], errs
    assert sorted(p.name for p in out.iterdir()) == ["A.txt", "B.txt", "common.txt"]
    assert (out / "common.txt").read_text() in ("A", "B")
    assert _leftovers(out.parent) == []


# ------------------------------------------------------------------------------ the command line
def test_symlink_out_at_the_command_line(tmp_path, capsys):
    target = tmp_path / "real"
    target.mkdir()
    (target / "notes.txt").write_text("keep")
    (tmp_path / "link").symlink_to(target)
    cfg = write_cfg(tmp_path, TOY)
    code, out, err = run(["design", cfg, "--out", tmp_path / "link"], capsys)
    assert code == 0, err
    assert (tmp_path / "link").is_symlink() and (target / "design.json").is_file()
    assert (target / "notes.txt").read_text() == "keep"
    assert _leftovers(tmp_path) == []


def test_out_dot_at_the_command_line_keeps_the_working_directory(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    cfg = write_cfg(tmp_path, TOY)
    inode = os.stat(".").st_ino
    code, _, err = run(["design", cfg, "--out", "."], capsys)
    assert code == 0, err
    assert os.stat(".").st_ino == inode and (tmp_path / "design.json").is_file()
    assert _leftovers(tmp_path, tmp_path.parent) == []


@pytest.mark.parametrize("name", [".", ".."])
def test_study_named_dot_is_refused(tmp_path, capsys, monkeypatch, name):
    monkeypatch.chdir(tmp_path)
    cfg = write_cfg(tmp_path, {**TOY, "name": name})
    code, _, err = run(["design", cfg], capsys)
    assert code == 2 and err.startswith("lqgltr: error: name: ") and len(err.splitlines()) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["study.yaml"]


# ------------------------------------------------------------------------------ templates
_ESCAPES = {
    "mro": "{{ ''.__class__.__mro__[1].__subclasses__() }}",
    "globals": "{{ cycler.__init__.__globals__.os.popen('id').read() }}",
    "format": "{{ '{0.__class__}'.format(1) }}",
}


@pytest.mark.parametrize("case", sorted(_ESCAPES))
def test_template_escapes_fail_safely(tmp_path, case):
    (tmp_path / "report.html.j2").write_text(_ESCAPES[case])
    with pytest.raises(InputError, match="^report.template_dir: template report.html.j2: ") as info:
        render_html({"figures": {}, "css": ""}, template_dir=tmp_path, template_field="report.template_dir")
    assert len(str(info.value).splitlines()) == 1


def test_user_template_renders_in_the_sandbox(tmp_path):
    (tmp_path / "report.html.j2").write_text("<h1>{{ title|upper }}</h1>{% include 'macros.html.j2' ignore missing %}")
    assert render_html({"figures": {}, "css": "", "title": "a<b"}, template_dir=tmp_path).startswith("<h1>A&lt;B</h1>")


def test_template_symlinked_out_of_its_folder_is_not_read(tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("do not publish")
    tdir = tmp_path / "tpl"
    tdir.mkdir()
    (tdir / "report.html.j2").write_text("{% include 'leak.j2' %}")
    (tdir / "leak.j2").symlink_to(secret)
    with pytest.raises(InputError, match="^template_dir: .*TemplateNotFound"):
        render_html({"figures": {}, "css": ""}, template_dir=tdir)


def _study(tmp_path, template_dir):
    data = {**TOY, "report": {"template_dir": template_dir}}
    return parse_study(data), write_cfg(tmp_path, data)


@pytest.mark.parametrize("bad", ["../x", "/etc", "tpl/../../x", "~/tpl"])
def test_config_template_dir_outside_the_study_folder_is_refused(bad):
    with pytest.raises(ConfigError, match="^report.template_dir: ") as info:
        parse_study({**TOY, "report": {"template_dir": bad}})
    assert info.value.field == "report.template_dir"


def test_config_template_dir_is_relative_to_the_study_folder(tmp_path, monkeypatch):
    (tmp_path / "tpl").mkdir()
    cfg, path = _study(tmp_path, "tpl")
    monkeypatch.chdir("/")
    assert resolve_template_dir(cfg, path) == tmp_path / "tpl"
    # a symbolic link inside the folder does not open a way out
    (tmp_path / "out_link").symlink_to("/etc")
    cfg, path = _study(tmp_path, "out_link")
    with pytest.raises(ConfigError, match="^report.template_dir: out_link resolves to /etc, outside"):
        resolve_template_dir(cfg, path)
    # the command line may name any directory
    assert resolve_template_dir(cfg, path, "/etc", argument="--template-dir") == Path("/etc")
    with pytest.raises(InputError, match="^--template-dir: "):
        resolve_template_dir(cfg, path, tmp_path / "missing", argument="--template-dir")


def test_report_refuses_a_bad_template_dir_before_any_work(tmp_path, capsys):
    (tmp_path / "out_link").symlink_to(tmp_path.parent)
    _, path = _study(tmp_path, "out_link")
    t0 = time.perf_counter()
    code, _, err = run(["report", path, "--out", tmp_path / "r"], capsys)
    assert code == 2 and err.startswith("lqgltr: error: report.template_dir: ") and len(err.splitlines()) == 1
    assert time.perf_counter() - t0 < 30 and not (tmp_path / "r").exists()
    code, _, err = run(["report", path, "--out", tmp_path / "r", "--template-dir", tmp_path / "nope"], capsys)
    assert code == 2 and err.startswith("lqgltr: error: --template-dir: ")


def test_bad_config_files_for_paths_are_in_the_shared_format():
    """The path cases are also files of the shared bad-config harness (tests/data/bad/)."""
    for case, field in (("name_dot", "name"), ("name_dotdot", "name"), ("template_dir_parent", "report.template_dir"),
                        ("template_dir_absolute", "report.template_dir")):
        text = (TESTS / "data" / "bad" / f"{case}.yaml").read_text()
        assert text.startswith(f"# field: {field}\n")
        with pytest.raises(ConfigError) as info:
            parse_study(yaml.safe_load(text))
        assert info.value.field == field


def test_unwritable_home_does_not_stop_the_command_line(tmp_path):
    """With HOME (and every cache location) unwritable, ``lqgltr design`` runs: it does not load
    the compiled kernel, so numba's cache cannot fail it (the kernel's own fallback to a private
    temporary cache is tested in test_mission_interface.py)."""
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    cfg = write_cfg(tmp_path, TOY)
    env = {**ENV, "HOME": str(blocker / "home"), "XDG_CACHE_HOME": str(blocker / "xdg"),
           "MPLCONFIGDIR": str(tmp_path / "mpl")}
    env.pop("NUMBA_CACHE_DIR", None)
    r = subprocess.run([sys.executable, "-m", "lqgltr.cli", "design", str(cfg), "--out", str(tmp_path / "o")],
                       env=env, capture_output=True, text=True, timeout=600, check=False)
    assert r.returncode == 0 and r.stderr == "", r.stderr
    assert (tmp_path / "o" / "design.json").is_file()
