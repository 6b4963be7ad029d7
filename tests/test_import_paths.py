"""python-control, scipy.signal and matplotlib stay off the paths that do not draw or need them.

Importing python-control costs about a second of CPU in every process (it loads scipy.signal and
matplotlib.pyplot), so reading a study and importing the design, analysis and mission layers must
not load it (issue 23; ``docs/performance.md``). Neither do running ``lqgltr simulate`` and
designing the paper's study: the design layer computes on :class:`lqgltr.lti.SystemData` and a
design builds its python-control systems (``PlantDesign.plant``, ``.controller``) only when a
user reads them. Each case runs in a fresh interpreter (:func:`test_layers._loaded`).

What still loads python-control, and why: the ``library:`` plants of the other shipped studies
are python-control systems (``lqgltr.library``), and ``lqgltr report`` reads the compensators
of the missions and some figures as python-control systems.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from test_layers import STUDIES, _cli, _loaded

#: Loaded by python-control's import; what these paths must not pay for.
HEAVY = ("control", "scipy.signal", "matplotlib")
#: Not needed by ``simulate`` either: no search of the design runs scipy.optimize (0.2 s of
#: import), and scipy.stats comes only with scipy.signal.
SIMULATE_FREE = (*HEAVY, "scipy.optimize", "scipy.stats")
PAPER = str(STUDIES / "remus_platoon.yaml")


@pytest.mark.parametrize("study", ["remus_platoon"])
def test_reading_a_study_loads_no_python_control(study):
    """The paper's study: its REMUS models are built from arrays (the other shipped studies use
    `library:` plants, which are control.StateSpace)."""
    body = f"import lqgltr.config\nlqgltr.config.load_study({str(STUDIES / f'{study}.yaml')!r})"
    assert _loaded(body, HEAVY) == []


def test_the_design_analysis_and_mission_layers_import_without_python_control():
    body = "import lqgltr.study, lqgltr.design, lqgltr.analysis, lqgltr.mission.run, lqgltr.campaign.execute"
    assert _loaded(body, HEAVY) == []


def test_the_probe_sees_python_control():
    """Not blind: the public REMUS model is a control.StateSpace, and building it loads python-control."""
    body = "import lqgltr.remus\nassert type(lqgltr.remus.paper_model()).__name__ == 'StateSpace'"
    assert _loaded(body, HEAVY) == ["control", "matplotlib", "scipy.signal"]


@pytest.mark.parametrize("name, augment", [("remus", None), ("remus_leader", "augment_leader"),
                                           ("remus_follower", "augment_follower")])
def test_the_registered_remus_models_equal_the_python_control_route(name, augment):
    """Built from arrays (``paper_system``), the study's plants are those of ``paper_model``."""
    import numpy as np

    import lqgltr.augment
    from lqgltr.models import ModelPlant, build_model
    from lqgltr.remus import paper_model

    sys = paper_model() if augment is None else getattr(lqgltr.augment, augment)(paper_model()).plant
    ref, got = ModelPlant.from_system(sys, ""), build_model(name)
    for k in "ABCD":
        np.testing.assert_array_equal(getattr(got, k), getattr(ref, k))
    assert got.labels == ref.labels


def test_simulate_loads_no_python_control_scipy_signal_optimize_or_matplotlib(tmp_path):
    """``lqgltr simulate`` of the paper's study, start to end: the designs (with the disk-margin
    choice of rho), the twelve missions and the files, without any of them."""
    body = _cli(["simulate", PAPER, "--out", str(tmp_path / "sim")])
    assert _loaded(body, SIMULATE_FREE, cwd=tmp_path) == []
    assert json.loads((tmp_path / "sim" / "results.json").read_text())["study"] == "remus_platoon"
    assert (tmp_path / "sim" / "trajectories.npz").is_file()


def test_the_design_command_loads_no_python_control_or_scipy_signal(tmp_path, monkeypatch):
    """``lqgltr design`` of the paper's study with its figures drawn in the process
    (``LQGLTR_FIGURE_WORKERS=1``): the margins tables, the robust stability margin over the
    uncertainty box and the recovery plots read matrices (``LTRResult.loop_system``,
    ``target_system``); matplotlib is what the plots need, python-control is not."""
    monkeypatch.setenv("LQGLTR_FIGURE_WORKERS", "1")
    body = _cli(["design", PAPER, "--out", str(tmp_path / "d")])
    assert _loaded(body, ("control", "scipy.signal"), cwd=tmp_path) == []
    assert (tmp_path / "d" / "rho_family_leader.svg").is_file()


@pytest.mark.parametrize("margins", [False, True])
def test_designing_the_paper_study_loads_no_python_control(margins):
    """``design_study`` with and without the margins tables (disk, classical and guaranteed
    margins read the loops as matrices)."""
    body = ("import lqgltr.config, lqgltr.study\n"
            f"d = lqgltr.study.design_study(lqgltr.config.load_study({PAPER!r}), margins={margins})\n"
            "assert (d.plants[0].margins is not None) == " + str(margins))
    assert _loaded(body, HEAVY) == []


def test_reading_a_designs_systems_builds_them():
    """Not blind, and the public API unchanged: the plant and the compensator of a design are
    python-control systems when read, and their matrices are the design's arrays."""
    body = ("import lqgltr.config, lqgltr.study\n"
            f"pd = lqgltr.study.design_study(lqgltr.config.load_study({PAPER!r}), margins=False).plants[0]\n"
            "assert type(pd.plant).__name__ == 'StateSpace' and type(pd.controller).__name__ == 'StateSpace'")
    assert _loaded(body, HEAVY) == ["control", "matplotlib", "scipy.signal"]


def test_a_designs_systems_equal_its_matrices():
    """``PlantDesign.plant`` / ``.controller`` (python-control, built on first read) carry the
    matrices, sample time and signal names of ``.system`` / ``.controller_system`` (what the
    design and the mission compute with), for the discrete paper study and a continuous one."""
    from lqgltr.config import load_study
    from lqgltr.study import design_study

    for study in ("remus_platoon", "inverted_pendulum"):
        for pd in design_study(load_study(STUDIES / f"{study}.yaml"), margins=False).plants:
            for ss, data in ((pd.plant, pd.system), (pd.controller, pd.controller_system)):
                for k in "ABCD":
                    np.testing.assert_array_equal(np.asarray(getattr(ss, k)), getattr(data, k))
                assert (None if ss.dt in (0, None) else ss.dt) == data.dt == pd.dt
                assert tuple(ss.input_labels) == data.input_labels
                assert tuple(ss.output_labels) == data.output_labels
            assert tuple(pd.plant.state_labels) == pd.system.state_labels
            assert pd.controller is pd.ltr.controllers[pd.choice.index]
            assert pd.plant is pd.plant  # built once
