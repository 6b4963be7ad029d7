"""Sampled compensators with anti-windup (Åström & Wittenmark, Computer-Controlled Systems,
sec. 9.4) and the controller hand-over from a design."""

from __future__ import annotations

import types

import control
import numpy as np
import pytest

from lqgltr.mission import MissionControllers, controllers_from_design, discretize_compensator
from lqgltr.mission.reference import reference_controllers


@pytest.fixture(scope="module")
def ctl():
    return reference_controllers()


def test_zoh_matches_python_control(ctl):
    """Ad, Bd equal python-control's ZOH c2d; Cd, Dd are the continuous C, D."""
    d = discretize_compensator(ctl.follower, 0.1)
    ref = control.c2d(ctl.follower, 0.1, method="zoh")
    assert np.allclose(d.Ad, ref.A, atol=1e-10) and np.allclose(d.Bd, ref.B, atol=1e-10)
    assert np.allclose(d.Cd, ctl.follower.C) and np.allclose(d.Dd, ctl.follower.D)


def test_antiwindup_conditioning_is_stable(ctl):
    """While saturated the compensator evolves with A_K + M C_K, which must be Schur-stable."""
    for K in (ctl.leader, ctl.follower):
        d = discretize_compensator(K, 0.1)
        # saturated: u_a constant -> x+ = (Ad - Md Cd) x + ...  (u_c = -Cd x, so -(u_c) -> +Md Cd x)
        Acl = d.Ad + d.Md @ d.Cd
        assert np.max(np.abs(np.linalg.eigvals(Acl))) < 1.0
        off = discretize_compensator(K, 0.1, anti_windup=False)
        assert np.all(off.Md == 0)


def test_dummy_output_dropped_only_if_zero(ctl):
    K = ctl.leader
    A, B, C, D = K.A, K.B, K.C, K.D
    K3 = control.ss(A, B, np.vstack([C, np.zeros((1, A.shape[0]))]), np.vstack([D, np.zeros((1, 3))]))
    assert discretize_compensator(K3, 0.1).Cd.shape == (2, A.shape[0])
    Kbad = control.ss(A, B, np.vstack([C, np.ones((1, A.shape[0]))]), np.vstack([D, np.zeros((1, 3))]))
    with pytest.raises(ValueError, match="^leader: outputs beyond"):
        MissionControllers(leader=Kbad, follower=ctl.follower)
    with pytest.raises(ValueError, match="^follower: must take"):
        MissionControllers(leader=K, follower=control.ss(A, B[:, :2], C, D[:, :2]))


def test_controllers_from_design(ctl):
    ltr_l = types.SimpleNamespace(controller=ctl.leader)
    ltr_f = types.SimpleNamespace(controller=ctl.follower)
    design = types.SimpleNamespace(plants={"leader": types.SimpleNamespace(ltr=ltr_l),
                                           "follower": types.SimpleNamespace(ltr=ltr_f)})
    got = controllers_from_design(design)
    assert got.leader is ctl.leader and got.speed == 1.5 and got.thrust == 8.718
    with pytest.raises(ValueError, match="^follower: plant 'x'"):
        controllers_from_design(design, follower="x")


def test_leader_integral_antiwindup(ctl):
    """At u_ref = 2.5 m/s the thrust needed on (2.1) is 8.718 + 0.372 * 1.0 / 0.032 = 20.34 N,
    above the 20 N limit: the speed error persists. With anti-windup the integral e_x0 (3.6) is
    frozen while saturated; without it, it keeps growing for the whole mission."""
    from lqgltr.mission import MissionSpec, run_mission

    kw = {"speed": 2.5, "field_length": 300.0, "field_width": 90.0, "mine_count": 0}
    on = run_mission(MissionSpec(**kw), ctl, "single", False, 0).trajectories
    off = run_mission(MissionSpec(**kw, anti_windup=False), ctl, "single", False, 0).trajectories
    assert np.mean(on["thrust"][:, 0] >= 20.0 - 1e-9) > 0.9
    assert np.abs(on["e_x"][:, 0]).max() < 4.0
    assert np.abs(off["e_x"][:, 0]).max() > 3 * np.abs(on["e_x"][:, 0]).max()


def test_a_compensator_as_system_data_is_the_statespace_one(ctl):
    """The design hands its compensators over as matrices (``PlantDesign.controller_system``, no
    python-control system built): the sampled compensator is the same, bit for bit, continuous
    or already discrete, and a bad one is refused with the same message."""
    from lqgltr.lti import SystemData

    for K in (ctl.leader, ctl.follower, control.c2d(ctl.follower, 0.1, "zoh")):
        dt = None if K.dt in (0, None) else float(K.dt)
        data = SystemData(*(np.asarray(M, dtype=float) for M in (K.A, K.B, K.C, K.D)), dt)
        a, b = discretize_compensator(K, 0.1), discretize_compensator(data, 0.1)
        for f in ("Ad", "Bd", "Md", "Cd", "Dd", "dt"):
            np.testing.assert_array_equal(getattr(a, f), getattr(b, f))
    A, B, C, D = (np.asarray(M, dtype=float) for M in (ctl.leader.A, ctl.leader.B, ctl.leader.C, ctl.leader.D))
    with pytest.raises(ValueError, match="^follower: must take"):
        MissionControllers(leader=SystemData(A, B, C, D, None), follower=SystemData(A, B[:, :2], C, D[:, :2], None))
    with pytest.raises(ValueError, match="^leader: discrete compensator has dt=0.2 s"):
        discretize_compensator(SystemData(A, B, C, D, 0.2), 0.1, name="leader")
    with pytest.raises(ValueError, match="^leader: expected a control.StateSpace compensator, got tuple"):
        discretize_compensator((A, B, C, D), 0.1, name="leader")


def test_controllers_from_a_study_design_as_matrices_or_systems():
    """``controllers_from_design(..., as_data=True)`` takes ``controller_system`` (matrices, what
    ``lqgltr simulate`` runs); by default ``controller`` (python-control), the same numbers."""
    from pathlib import Path

    from lqgltr.config import load_study
    from lqgltr.lti import SystemData
    from lqgltr.study import design_study

    design = design_study(load_study(Path(__file__).parent.parent / "studies" / "remus_platoon.yaml"), margins=False)
    got = controllers_from_design(design, as_data=True)
    assert isinstance(got.leader, SystemData) and got.leader.dt == 0.1
    assert got.leader is design.plant("leader").controller_system
    ref = controllers_from_design(design)
    assert isinstance(ref.follower, control.StateSpace) and ref.follower is design.plant("follower").controller
    for role in ("leader", "follower"):
        a = discretize_compensator(getattr(got, role), 0.1)
        b = discretize_compensator(getattr(ref, role), 0.1)
        for f in ("Ad", "Bd", "Md", "Cd", "Dd"):
            np.testing.assert_array_equal(getattr(a, f), getattr(b, f))
