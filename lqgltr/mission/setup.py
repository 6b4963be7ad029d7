"""What a mission fixes before its runs: the checked inputs, the vehicles' set-up, the discrete
compensators, the initial state and the kernel's run-independent arguments.

The first stage of the mission pipeline :mod:`setup <lqgltr.mission.setup>` ->
:mod:`simulate <lqgltr.mission.simulate>` (the kernel call) -> :mod:`batch <lqgltr.mission.batch>`
(runs through reused output slots) -> :mod:`run <lqgltr.mission.run>` (the public API).
See docs/mission.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from pydantic import ValidationError

from lqgltr.errors import InputError, ResourceLimitError
from lqgltr.mission import layout as L
from lqgltr.mission.config import RESOURCE_ERROR_TYPE, MissionSpec
from lqgltr.mission.controller import MissionControllers, discretize_compensator
from lqgltr.mission.guidance import SCENARIOS, MissionPath
from lqgltr.mission.vehicles import PlantParameters

__all__ = ["MissionSetup", "check_inputs", "compensators", "initial_state", "kernel_args"]


def check_inputs(spec: Any, controllers: Any, scenario: Any, current: Any) -> MissionSpec:
    if isinstance(spec, MissionSpec):
        data = spec.model_dump()
    elif isinstance(spec, dict):
        data = spec
    else:
        raise InputError("spec", f"expected MissionSpec, got {type(spec).__name__}")
    try:
        spec = MissionSpec.model_validate(data)
    except ValidationError as exc:
        err = exc.errors(include_url=False)[0]
        loc = ".".join(str(p) for p in err.get("loc", ()))
        msg = " ".join(str(err.get("msg", exc)).split()).removeprefix("Value error, ")
        if err.get("type") == RESOURCE_ERROR_TYPE:
            raise ResourceLimitError("spec", msg) from None
        if not loc and ": " in msg and msg.split(": ", 1)[0].isidentifier():
            loc, msg = msg.split(": ", 1)  # a model check names its own field first
        raise InputError(f"spec.{loc}" if loc else "spec", msg) from None
    if not isinstance(controllers, MissionControllers):
        raise InputError("controllers", f"expected MissionControllers, got {type(controllers).__name__}")
    if scenario not in SCENARIOS:
        raise InputError("scenario", f"must be one of {', '.join(SCENARIOS)}, got {scenario!r}")
    if not isinstance(current, (bool, np.bool_)):
        raise InputError("current", f"must be True or False, got {current!r}")
    return spec


#: Significant digits of the compensator matrices the vehicles run, each matrix rounded on the
#: quantum of its largest entry (:func:`handover_matrix`). The design's last bits follow the BLAS
#: kernel (the REMUS study's compensators differ by up to 1.5e-13 of each matrix's largest entry
#: between ``OPENBLAS_CORETYPE=Haswell`` and ``Sandybridge``), and a mission can amplify that: on
#: the nonlinear plant a 1e-9 change of the compensator moves a follower's sigma_tr by 6 %
#: (docs/reliability.md). On this quantum every kernel hands the missions the same numbers, so
#: ``lqgltr simulate`` writes the same ``results.json`` and ``trajectories.npz`` bytes on any CPU.
HANDOVER_DIGITS = 9


def handover_matrix(X: np.ndarray, digits: int = HANDOVER_DIGITS) -> np.ndarray:
    """``X`` rounded to ``digits`` significant digits of its largest entry (entries below that
    quantum become 0): the compensator as the vehicle runs it (:data:`HANDOVER_DIGITS`).

    Elementwise IEEE arithmetic only (no BLAS), so equal inputs give equal outputs on any CPU, and
    inputs that differ by far less than the quantum give equal outputs unless an entry lies
    within that difference of a rounding boundary.

    >>> handover_matrix(np.array([[1.0 + 3e-13, 2e-11], [0.5, -0.25]]))
    array([[ 1.  ,  0.  ],
           [ 0.5 , -0.25]])
    """
    X = np.asarray(X, dtype=float)
    m = float(np.max(np.abs(X))) if X.size else 0.0
    if m == 0.0 or not math.isfinite(m):
        return X.copy()
    q = 10.0 ** (math.floor(math.log10(m)) - (digits - 1))
    return np.round(X / q) * q


def compensators(spec: MissionSpec, ctl: MissionControllers, V: int) -> L.Compensators:
    """The per-vehicle compensators of the kernel (leader first, then the follower's for every
    follower), zero-padded to the largest order, each matrix on the handover quantum
    (:func:`handover_matrix`)."""
    Tc = spec.controller_period
    comps = [discretize_compensator(ctl.leader, Tc, spec.anti_windup, "leader")]
    if V > 1:
        comps.append(discretize_compensator(ctl.follower, Tc, spec.anti_windup, "follower"))
    nk = max(c.Ad.shape[0] for c in comps)
    AK, BK, MK = np.zeros((V, nk, nk)), np.zeros((V, nk, 3)), np.zeros((V, nk, 2))
    CK, DK = np.zeros((V, 2, nk)), np.zeros((V, 2, 3))
    for j in range(V):
        c = comps[min(j, 1)]
        n = c.Ad.shape[0]
        AK[j, :n, :n], BK[j, :n], MK[j, :n], CK[j, :, :n], DK[j] = (handover_matrix(X) for X in (c.Ad, c.Bd, c.Md, c.Cd, c.Dd))
    return L.Compensators(A=AK, B=BK, M=MK, C=CK, D=DK)


@dataclass(frozen=True)
class MissionSetup:
    """Everything a scenario fixes before the runs: the leader's path, the formation, the
    acceptance radius, the plant and the horizon.

    Attributes
    ----------
    path : MissionPath
    V : int
        Vehicles (1 for ``single``).
    lat_off, fwd_off : ndarray, shape (V,)
        Each vehicle's lateral / forward offset X_d0i, x_d0i from the leader [m] (leader: 0).
    ref : ndarray of int, shape (V,)
        Reference vehicle of each follower (``MissionSpec.follower_reference``; leader: -1).
    depth : ndarray of int, shape (V,)
        Links from each vehicle to the leader through ``ref`` (leader: 0).
    form_mode : int
        0 = field-fixed formation (``multi_swap``), 1 = attached to the leader (``multi``).
    attach_sign : float
        Sign of the attached formation's lateral axis (starboard normal times this = +X on pass 0).
    racc : float
        Leader's circle of acceptance [m].
    plant : PlantParameters
    n_steps : int
        Controller periods of the horizon.
    """

    path: MissionPath
    V: int
    lat_off: np.ndarray
    fwd_off: np.ndarray
    ref: np.ndarray
    depth: np.ndarray
    form_mode: int
    attach_sign: float
    racc: float
    plant: PlantParameters
    n_steps: int

    def formation(self, spec: MissionSpec) -> L.Formation:
        """The kernel's Formation: offsets of each follower from its reference vehicle."""
        ref = np.maximum(self.ref, 0)
        return L.Formation(
            waypoints=np.ascontiguousarray(self.path.waypoints, dtype=float), racc=float(self.racc),
            ref=ref.astype(np.int64), lat_off=self.lat_off - self.lat_off[ref], fwd_off=self.fwd_off - self.fwd_off[ref],
            kchase=float(spec.chase_offset), mode=int(self.form_mode), lat_dir=np.array([1.0, 0.0]),
            attach_sign=float(self.attach_sign),
        )


def kernel_args(spec: MissionSpec, ctl: MissionControllers, su: MissionSetup, current: bool,
                 n_steps: int, rec_every: int) -> tuple:
    """The run-independent kernel arguments (Timing, Plant, Formation, Current, Navigation, Sensor)."""
    Tc = spec.controller_period
    pl = su.plant
    sr, sb = spec.range_noise_std, math.radians(spec.bearing_noise_std_deg)
    gx0, gy0, gnx, gny = spec.current_grid() if spec.current_field == "spatial" else (0.0, 0.0, 1, 1)
    timing = L.Timing(n_steps=int(n_steps), substeps=int(spec.substeps), dt=float(spec.dt), rec_every=int(rec_every),
                      sens_every=int(round(spec.sensor_dt / Tc)))
    plant = L.Plant(mode=int(pl.mode), linear=pl.linear, nonlinear=pl.nonlinear, thrust_gain=float(pl.thrust_gain),
                    t_op=float(ctl.thrust), u_op=float(ctl.speed), tmin=float(spec.thrust_min), tmax=float(spec.thrust_max),
                    dmax=float(spec.rudder_limit), uref=float(spec.speed), aw_int=bool(spec.anti_windup),
                    servo=spec.rudder_time_constant > 0,
                    servo_a=float(math.exp(-Tc / spec.rudder_time_constant) if spec.rudder_time_constant > 0 else 0.0),
                    rate_lim=spec.rudder_rate_limit_deg is not None,
                    rate_step=float(math.radians(spec.rudder_rate_limit_deg) * Tc if spec.rudder_rate_limit_deg else 0.0))
    cur = L.Current(c_max=float(spec.current_max if current else 0.0), c_std=float(spec.current_step_std if current else 0.0),
                    every=int(max(1, round(spec.current_dt / Tc))), cross_only=spec.current_components == "cross",
                    spatial=spec.current_field == "spatial", origin=np.array([gx0, gy0]),
                    spacing=float(spec.current_correlation_length), nx=int(gnx), ny=int(gny))
    nav = L.Navigation(range_std=float(sr), bearing_std=float(sb), ekf_q=float(spec.ekf_accel_std),
                       use_ekf=bool(spec.estimator == "ekf" or (spec.estimator == "auto" and (sr > 0 or sb > 0))),
                       speed_std=float(spec.speed_noise_std), heading_std=float(math.radians(spec.heading_noise_std_deg)),
                       fix_every=int(spec.fix_every), fix_std=float(spec.position_fix_std))
    sensor = L.Sensor(origin=np.array([0.0, 0.0]), cell=float(spec.coverage_cell), swath=float(spec.swath),
                      rmax=float(math.radians(spec.max_turn_rate_deg)), pd=float(spec.detection_probability))
    return timing, plant, su.formation(spec), cur, nav, sensor


def initial_state(spec: MissionSpec, su: MissionSetup, side0: float) -> np.ndarray:
    """Vehicles at speed on the start heading, each follower at its formation place (its
    offsets plus one chase constant k per link to the leader)."""
    path = su.path
    psi = path.start_heading
    h = np.array([math.cos(psi), math.sin(psi)])
    x0 = np.zeros((su.V, 7))
    x0[:, 0] = spec.speed
    x0[:, 3] = psi
    x0[0, 4:6] = path.start
    for i in range(1, su.V):
        p = path.start + np.array([side0 * su.lat_off[i], 0.0]) - (su.fwd_off[i] + su.depth[i] * spec.chase_offset) * h
        x0[i, 4:6] = p
    return x0


