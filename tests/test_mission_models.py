"""Mission models: compiled plant vs lqgltr.remus, EKF vs filterpy, nonlinear plant mission.

References: Prestero (2001) 3-DOF REMUS (lqgltr.remus.body_derivatives); filterpy's
ExtendedKalmanFilter (Labbe, Kalman and Bayesian Filters in Python, ch. 11).
"""

from __future__ import annotations

import math

import numpy as np
from filterpy.kalman import ExtendedKalmanFilter

from lqgltr import remus
from lqgltr.mission import MissionSpec, run_mission
from lqgltr.mission.kernel import _deriv, ekf_step
from lqgltr.mission.reference import reference_controllers
from lqgltr.mission.vehicles import plant_parameters


def test_compiled_nonlinear_plant_matches_remus():
    """The kernel's derivative equals lqgltr.remus.body_derivatives plus NED kinematics."""
    p = plant_parameters(MissionSpec(plant="nonlinear"))
    rng = np.random.default_rng(0)
    for _ in range(20):
        s = np.array([rng.uniform(0.5, 2), rng.normal(0, 0.1), rng.normal(0, 0.2), rng.uniform(-3, 3), 0, 0, 0])
        T, d = rng.uniform(0, 20), rng.uniform(-0.2, 0.2)
        out = np.empty(7)
        _deriv(s, math.cos(s[3]), math.sin(s[3]), T, d, 1, p.linear, p.nonlinear, 1.0, 0.1, -0.2, 1.5, out)
        ref = remus.body_derivatives(s[:3], T, d)
        assert np.allclose(out[:3], ref, rtol=1e-12, atol=1e-12)
        assert math.isclose(out[4], s[0] * math.cos(s[3]) - s[1] * math.sin(s[3]) + 0.1)
        assert math.isclose(out[5], s[0] * math.sin(s[3]) + s[1] * math.cos(s[3]) - 0.2)


def test_ekf_matches_filterpy():
    """One predict/update of the compiled EKF equals filterpy's ExtendedKalmanFilter."""
    dt, q, sr, sb, psi = 0.1, 0.3, 0.5, 0.02, 0.4
    z = np.array([30.0, -12.0, 0.2, -0.1])
    P = np.diag([2.0, 3.0, 0.5, 0.4])
    f = ExtendedKalmanFilter(dim_x=4, dim_z=2)
    f.x, f.P = z.copy(), P.copy()
    f.F = np.array([[1, 0, dt, 0], [0, 1, 0, dt], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    G = np.array([[0.5 * dt * dt, 0], [0, 0.5 * dt * dt], [dt, 0], [0, dt]])
    f.Q = q * q * G @ G.T
    f.R = np.diag([sr * sr, sb * sb])
    meas = np.array([32.7, -0.8])
    f.predict()

    def H(x):
        r2 = x[0] ** 2 + x[1] ** 2
        r = math.sqrt(r2)
        return np.array([[x[0] / r, x[1] / r, 0, 0], [-x[1] / r2, x[0] / r2, 0, 0]])

    def hx(x):
        return np.array([math.hypot(x[0], x[1]), math.atan2(x[1], x[0]) - psi])

    def resid(a, b):
        y = a - b
        y[1] = (y[1] + math.pi) % (2 * math.pi) - math.pi
        return y

    f.update(meas, H, hx, residual=resid)
    z2, P2 = z.copy(), P.copy()
    ekf_step(z2, P2, meas[0], meas[1], psi, dt, q, sr, sb)
    assert np.allclose(z2, f.x, rtol=1e-10, atol=1e-12)
    assert np.allclose(P2, f.P, rtol=1e-8, atol=1e-12)


def test_nonlinear_plant_mission_and_noisy_ranges():
    """The (2.1) design flies the Prestero plant, and the EKF keeps the formation under noise."""
    ctl = reference_controllers()
    sp = MissionSpec(plant="nonlinear", field_length=60.0, field_width=270.0, mine_count=0,
                     range_noise_std=1.0, bearing_noise_std_deg=2.0, time_limit=2000.0)
    m = run_mission(sp, ctl, "multi_swap", False, 3).metrics
    assert np.isfinite(m["t_total_min"]) and m["min_separation"] > 15.0
    assert max(m["steady_error_X"] + m["steady_error_Y"]) < 3.0


def _circle(mode: int, p, T: float, delta: float, u0: float, t_end: float = 200.0, dt: float = 0.01):
    s = np.array([u0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    k = [np.empty(7) for _ in range(4)]
    xs = []
    def f(x, out):
        _deriv(x, math.cos(x[3]), math.sin(x[3]), T, delta, mode, p.linear, p.nonlinear, 1.0, 0.0, 0.0, u0, out)

    for _ in range(int(t_end / dt)):
        f(s, k[0])
        f(s + 0.5 * dt * k[0], k[1])
        f(s + 0.5 * dt * k[1], k[2])
        f(s + dt * k[2], k[3])
        s = s + dt / 6 * (k[0] + 2 * k[1] + 2 * k[2] + k[3])
        xs.append(s.copy())
    return np.array(xs)


def test_constant_rudder_circle_matches_steady_turn():
    """Full rudder on (2.1): the track is a circle of radius U / r_ss with
    [v, r]_ss = -A_vr^-1 b delta (paper's A, B), turning towards +psi (NED: to starboard for
    r > 0 since N_uudr < 0 and delta < 0 here)."""
    p = plant_parameters(MissionSpec())
    d = -math.radians(13.6)
    A = np.array([[-2.7815, -0.6315], [-5.0016, -1.9732]])
    vr = -np.linalg.solve(A, np.array([0.2821, -1.5952]) * d)
    x = _circle(0, p, 8.718, d, 1.5)
    late = x[len(x) // 2:]
    assert np.allclose(late[:, 1:3], vr, atol=1e-9)
    speed = math.hypot(1.5, vr[0])
    radius = speed / abs(vr[1])
    # circle fit: centre = mean of the late track over whole revolutions is close to the centre
    c = np.array([late[:, 4].max() + late[:, 4].min(), late[:, 5].max() + late[:, 5].min()]) / 2
    rr = np.hypot(late[:, 4] - c[0], late[:, 5] - c[1])
    assert np.allclose(rr, radius, rtol=2e-3)
    assert vr[1] > 0 and np.all(np.diff(late[:, 3]) > 0)


def test_nonlinear_trim_straight_run():
    """Prestero plant at its trim thrust (-X_u|u| U^2 = 3.645 N at 1.5 m/s) holds 1.5 m/s."""
    sp = MissionSpec(plant="nonlinear")
    p = plant_parameters(sp)
    assert math.isclose(p.trim_thrust, 1.62 * 2.25)
    x = _circle(1, p, p.trim_thrust, 0.0, 1.5, t_end=20.0)
    assert np.allclose(x[:, 0], 1.5, atol=1e-12) and np.allclose(x[:, 5], 0.0, atol=1e-12)
