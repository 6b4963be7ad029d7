"""Reference LQG/LTR compensators of the paper's plants, built with the design core.

For tests, benchmarks and scripts that need the platoon's compensators without running a whole
study (:func:`lqgltr.study.design_study` + :func:`controllers_from_design` is the normal route).
Nothing is tuned here: the defaults are the numeric weights of ``studies/remus_platoon.yaml``
(Bryson's rule, see that file), the plants are (3.4)/(3.7) from :func:`lqgltr.augment_follower` /
:func:`lqgltr.augment_leader` on :func:`lqgltr.remus.paper_system` (the matrices of
:func:`~lqgltr.remus.paper_model`), and the compensators come from
:func:`lqgltr.lqr` (target loop) and :func:`lqgltr.ltr` (input-side recovery with squaring-up).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from lqgltr import remus
from lqgltr.augment import augment_follower, augment_leader
from lqgltr.design.ltr import ltr
from lqgltr.design.riccati import lqr
from lqgltr.mission.controller import MissionControllers

__all__ = ["reference_controllers"]


def reference_controllers(
    rho: float = 10.0 ** (-2.0 + 40.0 / 19.0),
    q_leader: Sequence[float] = (0.0, 0.0, 0.0, 32.8, 4.0),
    q_follower: Sequence[float] = (0.0, 0.0, 0.0, 32.8, 1.0),
    r: Sequence[float] = (0.04, 17.75),
    w0: float = 1.0e-6,
    v: Sequence[float] = (1.0e-4, 7.615e-5, 1.0e-2),
) -> MissionControllers:
    """Leader and follower LTR compensators at recovery parameter ``rho``.

    Parameters
    ----------
    rho : float
        LTR parameter (``rho B B^T`` added to the process noise, Doyle & Stein 1979). Default:
        the value the study YAML's recovery tolerance 0.15 selects from its 20-point grid
        ``logspace(-2, 6, 20)``, i.e. ``10**(-2 + 40/19) = 1.2743``.
    q_leader, q_follower, r, w0, v : weights
        LQR state/input weights (diagonals), nominal process noise and sensor noise intensities.

    Returns
    -------
    MissionControllers
    """
    if not (isinstance(rho, (int, float)) and np.isfinite(rho) and rho > 0):
        raise ValueError(f"rho: must be a positive number, got {rho!r}")
    out = {}
    for role, q, aug in (("leader", q_leader, augment_leader), ("follower", q_follower, augment_follower)):
        P = aug(remus.paper_system()).system  # the matrices of paper_model()'s augmentation
        A, B = P.A, P.B
        F = lqr(A, B, np.diag(q), np.diag(r)).K
        res = ltr(P, F, w0 * np.eye(A.shape[0]), np.diag(v), [float(rho)], side="input")
        out[role] = res.controllers[0]
    op = remus.PAPER_OPERATING_POINT
    return MissionControllers(leader=out["leader"], follower=out["follower"], speed=op.speed, thrust=op.thrust)
