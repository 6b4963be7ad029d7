"""Canonical bytes under forced OpenBLAS kernels (issue 19, points 8 and 9).

OpenBLAS picks its kernels for the CPU it runs on; ``OPENBLAS_CORETYPE`` forces another one on
the same machine (Haswell: AVX2/FMA, Sandybridge: AVX, Prescott: SSE3), whose round-off differs
in the last bits. Under each kernel, in fresh interpreters, this module builds

* the design-only reports of ``studies/inverted_pendulum.yaml`` and ``studies/rhp_zero.yaml``
  (HTML, PDF, figures, results.json),
* ``lqgltr design studies/remus_platoon.yaml`` (design.json and the recovery plots),

and requires every output file to have the same bytes; and it runs ``lqgltr design`` on the
pendulum (whose automatic squaring-up flipped between kernels) under every accepted kernel,
requiring the same printed table and design.json.

The kernels used are those the CPU accepts (its ``/proc/cpuinfo`` flags) and that OpenBLAS
reports back through threadpoolctl as a different architecture. Under ``CI=true`` fewer than two
usable kernels is a failure, not a skip.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
STUDIES = ROOT / "studies"

#: Kernels tried, with the CPU flags each needs.
KERNELS = {"Haswell": ("avx2", "fma"), "Sandybridge": ("avx",), "Prescott": ("pni",)}

_PROBE = ("import numpy, scipy.linalg, threadpoolctl; "
          "print(sorted({d.get('architecture') for d in threadpoolctl.threadpool_info() if d.get('user_api') == 'blas'}))")


def _env(kernel: str) -> dict[str, str]:
    env = dict(os.environ)
    env.update(OPENBLAS_CORETYPE=kernel, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1",
               LQGLTR_FIGURE_WORKERS="1", MPLBACKEND="Agg", PYTHONPATH=str(ROOT))
    return env


def _cpu_flags() -> set[str] | None:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return None
    for line in text.splitlines():
        if line.startswith("flags"):
            return set(line.split(":", 1)[1].split())
    return None


def _usable_kernels() -> list[str]:
    """Kernels this CPU runs, each reported by OpenBLAS as a distinct architecture."""
    flags = _cpu_flags()
    seen: dict[str, str] = {}
    for kernel, need in KERNELS.items():
        if flags is None or not all(f in flags for f in need):
            continue
        proc = subprocess.run([sys.executable, "-c", _PROBE], env=_env(kernel), capture_output=True,
                              text=True, timeout=120)
        arch = proc.stdout.strip()
        if proc.returncode == 0 and arch and arch not in seen.values():
            seen[kernel] = arch
    return list(seen)


@pytest.fixture(scope="module")
def kernels() -> list[str]:
    ks = _usable_kernels()
    if len(ks) < 2:
        msg = f"fewer than two OpenBLAS kernels usable on this CPU ({ks})"
        if os.environ.get("CI"):
            pytest.fail(msg)
        pytest.skip(msg)
    return ks


def _run(kernel: str, *args: str) -> str:
    proc = subprocess.run([sys.executable, "-m", "lqgltr.cli", *args], env=_env(kernel), cwd=ROOT,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, f"{kernel}: lqgltr {' '.join(args)} failed:\n{proc.stderr[-2000:]}"
    return proc.stdout


def _files(root: Path) -> dict[str, bytes]:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def _differences(a: dict[str, bytes], b: dict[str, bytes]) -> list[str]:
    return sorted(k for k in a.keys() | b.keys() if a.get(k) != b.get(k))


def test_reports_and_remus_design_are_byte_identical_under_two_kernels(kernels, tmp_path):
    """Every file of the pendulum and RHP-zero design reports and of the REMUS design, built
    under two forced kernels, has the same bytes."""
    outs = []
    for kernel in kernels[:2]:
        out = tmp_path / kernel
        _run(kernel, "report", str(STUDIES / "inverted_pendulum.yaml"), "--out", str(out / "inverted_pendulum"))
        _run(kernel, "report", str(STUDIES / "rhp_zero.yaml"), "--out", str(out / "rhp_zero"))
        _run(kernel, "design", str(STUDIES / "remus_platoon.yaml"), "--out", str(out / "remus_design"))
        outs.append(_files(out))
    a, b = outs
    assert any(k.endswith("report.pdf") for k in a) and any(k.endswith("design.json") for k in a)
    diff = _differences(a, b)
    assert not diff, f"files differ between OPENBLAS_CORETYPE={kernels[0]} and {kernels[1]}: {diff}"


def test_pendulum_design_prints_the_same_digits_under_every_kernel(kernels, tmp_path):
    """The pendulum's automatic dummy column (and with it the whole design) is the same under
    every usable kernel: same printed table, same design.json."""
    results = []
    for kernel in kernels:
        out = tmp_path / kernel
        text = _run(kernel, "design", str(STUDIES / "inverted_pendulum.yaml"), "--out", str(out))
        results.append((text.replace(str(out), "<out>"), (out / "design.json").read_bytes()))
    for kernel, res in zip(kernels[1:], results[1:]):
        assert res[0] == results[0][0], f"printed design differs under {kernel}"
        assert res[1] == results[0][1], f"design.json differs under {kernel}"


def test_remus_simulate_writes_the_same_bytes_under_two_kernels(kernels, tmp_path):
    """``lqgltr simulate`` of the paper's study (the twelve Table 1 missions, the leader's turning
    radius) writes the same results.json and trajectories.npz under two kernels: the compensators
    reach the missions on the handover quantum (``lqgltr.mission.setup.HANDOVER_DIGITS``).
    Without it the files differed (results.json from its second line: the turning radius
    5.026607940027127 m against ...114 m)."""
    outs = []
    for kernel in kernels[:2]:
        out = tmp_path / kernel
        text = _run(kernel, "simulate", str(STUDIES / "remus_platoon.yaml"), "--out", str(out))
        outs.append((text.replace(str(out), "<out>"), _files(out)))
    (ta, a), (tb, b) = outs
    assert set(a) == {"results.json", "trajectories.npz"}
    assert ta == tb
    diff = _differences(a, b)
    assert not diff, f"files differ between OPENBLAS_CORETYPE={kernels[0]} and {kernels[1]}: {diff}"
