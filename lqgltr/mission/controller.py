"""Discrete LQG/LTR compensators of the platoon, with anti-windup.

The mission runs the compensators of the design layer (``u = -K(s) y``, Okamoto et al. 2004,
section III) sampled at the controller rate with a zero-order hold. Under actuator saturation the
compensator state is conditioned on the *applied* input (observer-form anti-windup, Åström &
Wittenmark, *Computer-Controlled Systems*, 3rd ed., sec. 9.4; Kothare et al., Automatica 30(12),
1994): with ``u_c = -(C_K x + D_K y)`` and ``u_a = sat(u_c)``,

.. math:: \\dot x = A_K x + B_K y + M (u_a - u_c).

For an observer-based LQG compensator ``A_K = A - B F - L C`` and ``C_K = F``, the choice
``M = B`` turns the saturated compensator back into the Kalman filter driven by the applied input
(its state stays the plant estimate). The design layer hands over only ``K(s)``, so ``M`` is
computed for any compensator such that ``A_K + M C_K`` is stable: ``M = -L_aw`` with ``L_aw`` the
steady Kalman gain of the pair ``(A_K, C_K)`` (unit weights), i.e. a stable "observer" of the
compensator's own output. Then ``[B_K, M]`` is discretized jointly with a ZOH. (The leader's speed
integral e_x0, eq. 3.6, is integrated conditionally in the step loop, :mod:`lqgltr.mission.kernel`.)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.linalg as sla

from lqgltr._lazy import lazy_module
from lqgltr.errors import InputError
from lqgltr.lti import SystemData, is_statespace, is_system, ss_data, zoh
from lqgltr.mission.config import same_period

if TYPE_CHECKING:
    import control
else:  # loaded on first use: importing it costs about a second (docs/performance.md)
    control = lazy_module("control")

__all__ = ["DiscreteCompensator", "MissionControllers", "controllers_from_design", "discretize_compensator"]

#: Outputs of the augmented plants (3.5)/(3.8): forward speed, heading, e_x.
N_MEAS = 3
#: Real inputs: thrust, rudder.
N_ACT = 2


def _sample_time(K: Any) -> float | None:
    """The period of a discrete compensator, None for a continuous one (python-control's
    ``dt = 0``/``None``); ``dt = True`` is returned as is, to be refused."""
    dt = K.dt
    return None if dt is None or (not isinstance(dt, bool) and dt == 0) else dt


def _compensator(name: str, K: Any) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray], float | None]:
    """Continuous or sampled ``(A, B, C, D)`` of a compensator with 3 inputs and 2 (real) outputs,
    and its period (None: continuous).

    ``K`` is a :class:`control.StateSpace` (or TransferFunction) or a
    :class:`lqgltr.lti.SystemData` (the design's compensator as matrices,
    :attr:`lqgltr.study.PlantDesign.controller_system`: no python-control system is built). A
    compensator from an LTR design that was squared up may carry a third output for the dummy
    input (Okamoto et al. 2004, sec. III: "a zero row to the LQR controller gain"); it is
    accepted, and dropped, only if that row is identically zero.
    """
    if is_system(K) and not isinstance(K, SystemData) and not is_statespace(K):  # a transfer function
        K = control.ss(K)
    if not (isinstance(K, SystemData) or is_statespace(K)):
        raise InputError(name, f"expected a control.StateSpace compensator, got {type(K).__name__}")
    dt = _sample_time(K)
    if dt is not None and (dt is True or not (isinstance(dt, (int, float)) and np.isfinite(dt) and dt > 0)):
        raise InputError(name, f"a discrete compensator needs a numeric sampling period dt (the controller period), got dt={K.dt!r}")
    if dt is not None:  # already sampled: its matrices as they are (ss_data takes continuous only)
        A, B, C, D = (np.array(M, dtype=float, ndmin=2) for M in (K.A, K.B, K.C, K.D))
        if not all(np.all(np.isfinite(M)) for M in (A, B, C, D)):
            raise InputError(name, "compensator matrices must be finite")
    else:
        A, B, C, D = ss_data(name, K)
    if B.shape[1] != N_MEAS:
        raise InputError(name, f"must take the {N_MEAS} measurements (u, psi, e_x) of (3.5)/(3.8), got {B.shape[1]} inputs")
    p = C.shape[0]
    if p < N_ACT:
        raise InputError(name, f"must give {N_ACT} outputs (thrust, rudder), got {p}")
    if p > N_ACT:
        extra = np.abs(np.hstack([C[N_ACT:], D[N_ACT:]])).max()
        scale = max(1.0, np.abs(np.hstack([C, D])).max())
        if extra > 1e-9 * scale:
            raise InputError(name, f"outputs beyond (thrust, rudder) must be identically zero (dummy inputs), got max |entry| {extra:.3g}")
        C, D = C[:N_ACT], D[:N_ACT]
    if dt is None and A.shape[0] and np.max(np.linalg.eigvals(A).real) > 1e6:
        raise InputError(name, "compensator poles are too fast to sample")
    return (A, B, C, D), None if dt is None else float(dt)


@dataclass(frozen=True)
class DiscreteCompensator:
    """ZOH-sampled compensator with its anti-windup input (docstring of this module).

    ``x[k+1] = Ad x + Bd y + Md (u_a - u_c)``, ``u_c = -(Cd x + Dd y)``.
    """

    Ad: np.ndarray
    Bd: np.ndarray
    Md: np.ndarray
    Cd: np.ndarray
    Dd: np.ndarray
    dt: float


_AW_CACHE: dict[bytes, np.ndarray] = {}


def _antiwindup_gain(A: np.ndarray, C: np.ndarray, discrete: bool = False) -> np.ndarray:
    """``M`` with ``A + M C`` stable (Kalman gain of (A, C), unit weights; module docstring).

    Continuous: ``M = -P C^T`` with ``P`` the stabilizing CARE solution, so ``A + M C`` is
    Hurwitz. Discrete (a compensator given already sampled): ``M = -A P C^T (C P C^T + I)^-1``
    with ``P`` the stabilizing DARE solution (the predictor-form Kalman gain), so ``A + M C``
    is Schur (Åström & Wittenmark, *Computer-Controlled Systems*, 3rd ed., sec. 11.3).
    Memoized on the matrices' bytes (batches discretize the same compensators repeatedly).
    """
    n = A.shape[0]
    if n == 0:
        return np.zeros((0, C.shape[0]))
    key = A.tobytes() + b"|" + C.tobytes() + repr((A.shape, C.shape, discrete)).encode()
    M = _AW_CACHE.get(key)
    if M is None:
        if discrete:
            P = sla.solve_discrete_are(A.T, C.T, np.eye(n), np.eye(C.shape[0]))
            M = -(A @ P @ C.T) @ np.linalg.inv(C @ P @ C.T + np.eye(C.shape[0]))
        else:
            P = sla.solve_continuous_are(A.T, C.T, np.eye(n), np.eye(C.shape[0]))
            M = -(P @ C.T)
        if len(_AW_CACHE) > 256:
            _AW_CACHE.clear()
        _AW_CACHE[key] = M
    return M.copy()


def discretize_compensator(K: Any, dt: float, anti_windup: bool = True, name: str = "K") -> DiscreteCompensator:
    """Sample ``u = -K(s) y`` with a zero-order hold at period ``dt`` (plus anti-windup input).

    A compensator that is already discrete (``control.StateSpace`` with ``dt`` equal to the
    controller period ``dt``) is used as it is: its matrices are the sampled ones, and only the
    anti-windup input is added (discrete gain, :func:`_antiwindup_gain`).

    Parameters
    ----------
    K : control.StateSpace or lqgltr.lti.SystemData
        Continuous compensator, or a discrete one sampled at ``dt``; 3 inputs
        ``(u - u_o, psi - psi_d, e_x)``, 2 outputs ``(T - T_o, delta_r)`` (a third, identically
        zero dummy output is dropped).
    dt : float
        Sampling period [s] (the mission's controller period).
    anti_windup : bool
        Add the conditioning input ``M (u_a - u_c)`` (module docstring); ``False`` gives ``M = 0``.
    name : str
        The compensator's name in error messages (``"leader"``, ``"follower"``).

    Returns
    -------
    DiscreteCompensator

    Raises
    ------
    InputError
        Naming ``name`` when a discrete ``K`` has a sampling period other than ``dt``.
    """
    if not (isinstance(dt, (int, float)) and np.isfinite(dt) and dt > 0):
        raise InputError("dt", f"must be a positive number, got {dt!r}")
    (A, B, C, D), dtK = _compensator(name, K)
    n = A.shape[0]
    if dtK is not None:
        if not same_period(dtK, dt):
            raise InputError(name, f"discrete compensator has dt={dtK:g} s, but the controller period is {dt:g} s "
                                   "(mission.controller_rate); sample it at the controller period or pass it continuous")
        M = _antiwindup_gain(A, C, discrete=True) if anti_windup else np.zeros((n, N_ACT))
        if anti_windup and n and np.max(np.abs(np.linalg.eigvals(A + M @ C))) >= 1.0:
            raise InputError(name, "no stable anti-windup conditioning (A_K, C_K not detectable)")
        return DiscreteCompensator(Ad=A.copy(), Bd=B.copy(), Md=M, Cd=C.copy(), Dd=D.copy(), dt=float(dt))
    M = _antiwindup_gain(A, C) if anti_windup else np.zeros((n, N_ACT))
    if anti_windup and n and np.max(np.linalg.eigvals(A + M @ C).real) >= 0:
        raise InputError(name, "no stable anti-windup conditioning (A_K, C_K not detectable)")
    Bt = np.hstack([B, M])
    Ad, Gd, _, _ = zoh(A, Bt, np.zeros((0, n)), np.zeros((0, Bt.shape[1])), dt, name=name)
    return DiscreteCompensator(Ad=Ad, Bd=Gd[:, :N_MEAS], Md=Gd[:, N_MEAS:], Cd=C.copy(), Dd=D.copy(), dt=float(dt))


@dataclass(frozen=True)
class MissionControllers:
    """The continuous compensators of the platoon and the operating point they were designed at.

    Attributes
    ----------
    leader : control.StateSpace or lqgltr.lti.SystemData
        Leader's compensator, designed on (3.7)-(3.8): continuous (sampled with a ZOH at the
        controller rate) or already discrete with ``dt`` equal to the controller period. From
        :func:`controllers_from_design` a :class:`~lqgltr.lti.SystemData` (the design's
        compensator as matrices, no python-control system built).
    follower : control.StateSpace or lqgltr.lti.SystemData
        Followers' compensator, designed on (3.4)-(3.5), continuous or discrete likewise.
    speed, thrust : float
        Operating point of the design plant (paper: 1.5 m/s, 8.718 N).
    """

    leader: control.StateSpace | SystemData
    follower: control.StateSpace | SystemData
    speed: float = 1.5
    thrust: float = 8.718

    def __post_init__(self) -> None:
        _compensator("leader", self.leader)
        _compensator("follower", self.follower)
        for nm in ("speed", "thrust"):
            v = getattr(self, nm)
            if not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
                raise InputError(nm, f"must be a positive number, got {v!r}")


def controllers_from_design(study_design: Any, leader: str = "leader", follower: str = "follower", *,
                            as_data: bool = False) -> MissionControllers:
    """Take the LTR compensators of two plants of a study design (``lqgltr.study``).

    Parameters
    ----------
    study_design : StudyDesign
        Result of :func:`lqgltr.study.design_study`; ``study_design.plants[name].controller``
        (the LTR compensator at the chosen ``rho``) is the compensator of plant ``name``.
    leader, follower : str
        Plant names (MissionSpec.leader_plant / follower_plant).
    as_data : bool
        ``True``: the compensators as :class:`lqgltr.lti.SystemData`
        (``PlantDesign.controller_system``: the same matrices, period and signal names), so no
        python-control system is built (``lqgltr simulate``; the missions read either).
        ``False`` (default): ``PlantDesign.controller``, a :class:`control.StateSpace`.

    Returns
    -------
    MissionControllers
        With the operating point of the design (``study_design.operating_point`` when present,
        else the paper's 1.5 m/s, 8.718 N).
    """
    plants = getattr(study_design, "plants", None)
    if plants is None:
        raise ValueError("study_design: has no 'plants' (expected lqgltr.study.StudyDesign)")
    names = plants.names() if hasattr(plants, "names") else tuple(plants)
    out = {}
    for role, nm in (("leader", leader), ("follower", follower)):
        if not isinstance(nm, str) or nm not in plants:
            raise ValueError(f"{role}: plant {nm!r} not in the design (have {', '.join(names)})")
        entry = plants[nm]
        # PlantDesign.controller is the LTR compensator at the chosen rho (controller_system:
        # its matrices); fall back on an ``ltr`` object carrying a single ``controller``.
        K = getattr(entry, "controller_system", None) if as_data else None
        if K is None:
            K = getattr(entry, "controller", None)
        if K is None:
            K = getattr(getattr(entry, "ltr", None), "controller", None)
        if K is None:
            raise ValueError(f"{role}: plant {nm!r} has no LTR controller")
        out[role] = K
    op = getattr(study_design, "operating_point", None)
    speed = float(getattr(op, "speed", 1.5)) if op is not None else 1.5
    thrust = float(getattr(op, "thrust", 8.718)) if op is not None else 8.718
    return MissionControllers(leader=out["leader"], follower=out["follower"], speed=speed, thrust=thrust)
