"""``rudder_saturated_pct`` counts the saturated rudder *command*, not the rudder behind the fin
actuator (issue 23 follow-up).

The saturation acts on the compensator's command; a first-order fin servo
(``MissionSpec.rudder_time_constant``) then only approaches the limit, within 1e-12 rad after
~27 periods at ``tau = T``, and a rate limit reaches it only after its ramp. Counting the applied
rudder therefore read ~0 % with a servo while the command sat at the limit for several % of the
mission. The kernel records the command (``rudder_cmd``); without servo and rate limit it is the
applied rudder, bit for bit, so the paper's numbers do not change. (The metric on synthetic
records: tests/test_mission_metrics.py.)
"""

from __future__ import annotations

import numpy as np
import pytest

from lqgltr.mission import MissionSpec, run_batch, run_mission
from lqgltr.mission.reference import reference_controllers


@pytest.fixture(scope="module")
def ctl():
    return reference_controllers()


def test_without_a_fin_actuator_the_command_is_the_applied_rudder(ctl):
    tr = run_mission(MissionSpec(), ctl, "single", True, 0).trajectories
    assert np.array_equal(tr["rudder_cmd"], tr["rudder"])
    assert np.any(np.abs(tr["rudder"]) >= MissionSpec().rudder_limit - 1e-12)  # the paper's loop saturates


@pytest.mark.parametrize("fin", [{"rudder_time_constant": 0.5}, {"rudder_rate_limit_deg": 10.0}],
                         ids=["servo", "rate-limit"])
def test_a_fin_actuator_does_not_hide_the_saturation(ctl, fin):
    """Behind a servo or a rate limit the loop is slower, so the command saturates at least as
    often as without; the metric must show it (it read 0 % at tau = 0.5 s before)."""
    plain = run_batch(MissionSpec(), ctl, "multi_swap", True, [0]).metrics[0]["rudder_saturated_pct"][0]
    spec = MissionSpec(**fin)
    res = run_mission(spec, ctl, "multi_swap", True, 0)
    lead = res.metrics["rudder_saturated_pct"][0]
    cmd, applied = res.trajectories["rudder_cmd"][:, 0], res.trajectories["rudder"][:, 0]
    assert np.all(np.abs(cmd) <= spec.rudder_limit) and np.all(np.abs(applied) <= spec.rudder_limit + 1e-15)
    at_limit_cmd = 100.0 * np.mean(np.abs(cmd) >= spec.rudder_limit - 1e-12)
    at_limit_applied = 100.0 * np.mean(np.abs(applied) >= spec.rudder_limit - 1e-12)
    assert lead == pytest.approx(at_limit_cmd, abs=1e-9)
    assert plain > 1.0 and lead >= plain and lead > at_limit_applied
