"""The benchmark scripts run as benchmarks/README.md documents them (issue 23).

``python benchmarks/bench_X.py`` from the repository root, with no install and no PYTHONPATH:
a script's ``sys.path[0]`` is ``benchmarks/``, so every script imports ``benchmarks/_repo.py``
first, which puts the repository root on ``sys.path``. These tests run each script's ``--help``
(argparse runs before the heavy imports, so this is cheap) in a fresh interpreter without
PYTHONPATH, and check that ``_repo`` makes ``import lqgltr`` find this checkout even from another
working directory, where an installed copy (or none) would otherwise be found.
"""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "benchmarks"
SCRIPTS = sorted(BENCH.glob("bench_*.py")) + [BENCH / "run_all.py"]


def _clean_env() -> dict[str, str]:
    """The caller's environment without PYTHONPATH (what a user running the README's command has)."""
    return {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}


def _run(args: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, *args], cwd=cwd, env=_clean_env(), capture_output=True, text=True,
                          timeout=120, check=False)


def test_scripts_found():
    assert len(SCRIPTS) >= 10, SCRIPTS


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.name)
def test_help_exits_zero_from_the_repository_root(script):
    res = _run([str(script.relative_to(ROOT)), "--help"], ROOT)
    assert res.returncode == 0, res.stderr[-2000:]
    assert res.stdout.startswith("usage:"), res.stdout[:200]


def test_repo_module_finds_this_checkout_from_anywhere(tmp_path):
    """From a folder that holds no lqgltr, ``benchmarks/_repo.py`` still makes this checkout's
    package the one imported (without it the import fails or finds an installed copy)."""
    res = _run([str(BENCH / "_repo.py")], tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    assert Path(res.stdout.strip()) == ROOT / "lqgltr"


def test_an_explicit_pythonpath_tree_stays_first(tmp_path):
    """A child started with ``PYTHONPATH=DIR`` (``bench_campaign.py --baseline DIR``,
    ``bench_robust.py --against DIR``) measures the lqgltr of DIR, not this checkout."""
    other = tmp_path / "other"
    (other / "lqgltr").mkdir(parents=True)
    (other / "lqgltr" / "__init__.py").write_text("", encoding="utf-8")
    env = {**_clean_env(), "PYTHONPATH": str(other)}
    res = subprocess.run([sys.executable, str(BENCH / "_repo.py")], cwd=tmp_path, env=env, capture_output=True,
                         text=True, timeout=60, check=False)
    assert res.returncode == 0, res.stderr[-2000:]
    assert Path(res.stdout.strip()) == other / "lqgltr"


def _imports(tree: ast.Module) -> list[tuple[int, str]]:
    """``(line, top-level module)`` of every import statement in the module, in file order."""
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.extend((node.lineno, a.name.split(".")[0]) for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.append((node.lineno, node.module.split(".")[0]))
    return sorted(found)


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.name)
def test_repo_imported_before_lqgltr(script):
    """A script that imports lqgltr in its own process imports ``_repo`` (directly or through
    ``_fair``) at module level before the first import of lqgltr."""
    tree = ast.parse(script.read_text(encoding="utf-8"))
    order = _imports(tree)
    first_lqgltr = next((line for line, mod in order if mod == "lqgltr"), None)
    if first_lqgltr is None:
        return  # the script runs lqgltr only in child processes, with their own PYTHONPATH
    top = [(node.lineno, node) for node in tree.body if isinstance(node, (ast.Import, ast.ImportFrom))]
    repo_lines = [line for line, node in top
                  if (isinstance(node, ast.Import) and any(a.name in ("_repo", "_fair") for a in node.names))
                  or (isinstance(node, ast.ImportFrom) and node.module in ("_repo", "_fair"))]
    assert repo_lines and min(repo_lines) < first_lqgltr, (
        f"{script.name}: import _repo (benchmarks/_repo.py) at module level before lqgltr (line {first_lqgltr})")
