"""Vehicle models of the mission simulator: parameter vectors for the compiled step loop.

Two plants (MissionSpec.plant):

* ``"linear"`` — the paper's model (2.1) about its operating point ``(u_o, T_o) = (1.5 m/s,
  8.718 N)`` (:func:`lqgltr.remus.paper_system`, the matrices of :func:`~lqgltr.remus.paper_model`,
  resolved ``B``), i.e.
  ``u_dot = a_uu (u - u_o) + b_uT (T - T_o)``, ``[v_dot, r_dot] = A_vr [v, r] + b_d delta``;
* ``"nonlinear"`` — Prestero's (2001) 3-DOF REMUS (:func:`lqgltr.remus.derivatives_kernel`,
  compiled with numba), with the coefficient set chosen by MissionSpec.coefficients.

Both add ``psi_dot = r`` and the kinematics in the NED convention of docs/mission.md
(Fossen 1994, eq. 2.19 reduced to the plane):
``X_dot = u cos psi - v sin psi + c_X``, ``Y_dot = u sin psi + v cos psi + c_Y``.

Perturbation factors of MissionSpec (damping, rudder, thrust, mass) act on both plants in the
same way, so robustness sweeps mean the same thing on either.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lqgltr import remus
from lqgltr.mission.config import MissionSpec

__all__ = ["N_LINEAR", "PlantParameters", "plant_parameters"]

#: Length of the linear parameter vector:
#: ``[a_uu, b_uT, a_vv, a_vr, a_rv, a_rr, b_vd, b_rd, u_o, T_o]``.
N_LINEAR = 10


@dataclass(frozen=True)
class PlantParameters:
    """Flat parameters of the plant for the step kernel.

    Attributes
    ----------
    mode : int
        0 = linear (2.1), 1 = nonlinear Prestero.
    linear : ndarray, shape (10,)
        Linear parameters (used when ``mode == 0``).
    nonlinear : ndarray, shape (18,)
        :func:`lqgltr.remus.packed_parameters` (used when ``mode == 1``; the thrust factor is
        applied separately).
    thrust_gain : float
        Multiplier of the thrust in the nonlinear surge equation (MissionSpec.thrust_factor).
    trim_thrust : float
        Thrust holding ``spec.speed`` straight and level on this plant [N].
    """

    mode: int
    linear: np.ndarray
    nonlinear: np.ndarray
    thrust_gain: float
    trim_thrust: float


def plant_parameters(spec: MissionSpec) -> PlantParameters:
    """Build the plant parameters of ``spec`` (MissionSpec.plant and the perturbation factors).

    Parameters
    ----------
    spec : MissionSpec

    Returns
    -------
    PlantParameters
    """
    if not isinstance(spec, MissionSpec):
        raise ValueError(f"spec: expected MissionSpec, got {type(spec).__name__}")
    kd, kr, kt, km = spec.damping_factor, spec.rudder_factor, spec.thrust_factor, spec.mass_factor
    sys = remus.paper_system()  # the matrices of paper_model(), without python-control
    A, B = sys.A, sys.B
    op = remus.PAPER_OPERATING_POINT
    lin = np.array(
        [
            kd * A[0, 0] / km, kt * B[0, 0] / km,
            kd * A[1, 1] / km, kd * A[1, 2] / km, kd * A[2, 1] / km, kd * A[2, 2] / km,
            kr * B[1, 1] / km, kr * B[2, 1] / km,
            op.speed, op.thrust,
        ]
    )
    if spec.plant == "linear":
        # Straight run at spec.speed: a_uu (U - u_o) + b_uT (T - T_o) = 0.
        trim_T = op.thrust - lin[0] * (spec.speed - op.speed) / lin[1]
        return PlantParameters(mode=0, linear=lin, nonlinear=np.zeros(remus.nonlinear.N_PACKED), thrust_gain=kt, trim_thrust=float(trim_T))
    base = remus.PRESTERO if spec.coefficients == "prestero" else remus.PAPER_CONSISTENT
    damp = ("x_uu", "y_vv", "y_rr", "n_vv", "n_rr", "y_uv", "y_ur", "n_uv", "n_ur")
    inertia = ("mass", "izz", "x_udot", "y_vdot", "y_rdot", "n_vdot", "n_rdot", "x_vr", "x_rr")
    factors: dict[str, float] = {}
    if kd != 1.0:
        factors.update({f: kd for f in damp if getattr(base, f) != 0.0})
    if kr != 1.0:
        factors.update({"y_uudr": kr, "n_uudr": kr})
    if km != 1.0:
        factors.update({f: km for f in inertia if getattr(base, f) != 0.0})
    coeffs = base.perturbed(factors) if factors else base
    if spec.coefficient_factors:
        coeffs = coeffs.perturbed(dict(spec.coefficient_factors))
    p = remus.packed_parameters(coeffs)
    trim_T = -coeffs.x_uu * spec.speed * spec.speed / kt
    return PlantParameters(mode=1, linear=lin, nonlinear=p, thrust_gain=kt, trim_thrust=float(trim_T))
