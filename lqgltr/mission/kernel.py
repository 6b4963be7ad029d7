"""Compiled fixed-step platoon simulator (numba), batched over Monte Carlo runs and vehicles.

One call advances runs ``r0 .. r1-1`` of a batch of independent runs of ``V`` vehicles: vehicle
0 is the leader (waypoint LOS guidance, eq. 3.1 with a circle of acceptance), vehicles 1..V-1
are followers (range/bearing to their reference vehicle, formation point, forward distance e_x of
eq. 3.2). Each controller period: current -> leader's position fix -> guidance -> own-ship
sensors (heading, speed) -> followers -> compensator (ZOH, fin actuator, anti-windup) -> record
-> side-scan sensor -> ``substeps`` RK4 steps of the plant with the input held -> leader's dead
reckoning. All randomness comes from each run's SplitMix64 streams (:mod:`lqgltr.mission.rng`);
an option that is off draws nothing. Frame convention: NED, docs/mission.md ("Navigation sensors
and actuators" says where the measured and where the true heading is used). The arguments are
the named tuples of :mod:`lqgltr.mission.layout`.

The kernel is serial and releases the GIL (``nogil``): :func:`lqgltr.mission.run` splits a
batch's runs over threads. Runs share nothing, so the split does not change any number.
"""

from __future__ import annotations

import numpy as np

from lqgltr.mission._jit import njit
from lqgltr.mission.layout import COL, N_REC, N_REC_RUN, RUN_COL
from lqgltr.mission.rng import next_normal, next_uniform
from lqgltr.remus.nonlinear import derivatives_kernel

__all__ = ["N_REC", "N_REC_RUN", "ekf_step", "simulate"]

_dk = njit(inline="always")(derivatives_kernel)

# recorded columns (compile-time constants, from the one list in lqgltr.mission.layout)
_X, _Y, _PSI, _U, _R = COL["X"], COL["Y"], COL["psi"], COL["u"], COL["r"]
_THRUST, _RUDDER, _EX, _EY = COL["thrust"], COL["rudder"], COL["eX"], COL["eY"]
_E_X, _PSI_D, _REL_ERR, _RUDDER_CMD = COL["e_x"], COL["psi_d"], COL["rel_err"], COL["rudder_cmd"]
_WP, _CX, _CY = RUN_COL["wp_index"], RUN_COL["current_X"], RUN_COL["current_Y"]


@njit(inline="always")
def _wrap(a: float) -> float:
    return (a + np.pi) % (2.0 * np.pi) - np.pi


@njit(inline="always")
def _deriv(s, c, sn, T, d, mode, lin, nl, tgain, cx, cy, uref, out):
    """State derivative of one vehicle; ``c, sn`` are cos and sin of the heading ``s[3]``."""
    u, v, r = s[0], s[1], s[2]
    if mode == 0:
        out[0] = lin[0] * (u - lin[8]) + lin[1] * (T - lin[9])
        out[1] = lin[2] * v + lin[3] * r + lin[6] * d
        out[2] = lin[4] * v + lin[5] * r + lin[7] * d
    else:
        du, dv, dr = _dk(u, v, r, tgain * T, d, nl)
        out[0] = du
        out[1] = dv
        out[2] = dr
    out[3] = r
    out[4] = u * c - v * sn + cx
    out[5] = u * sn + v * c + cy
    out[6] = uref - u


@njit
def ekf_step(z, P, rho, beta, psi, dt, q, sr, sb):
    """One predict/update of the relative-position EKF (constant-velocity, range/bearing).

    State ``z = (dX, dY, dVX, dVY)`` (reference vehicle minus follower, field frame),
    measurement ``(rho, beta)`` with ``beta`` the bearing relative to the follower's heading
    ``psi``. Same equations as filterpy's ``ExtendedKalmanFilter.predict``/``update`` (Labbe,
    *Kalman and Bayesian Filters in Python*, ch. 11) with a wrapped bearing residual and the
    Joseph-form covariance update, written out for ``F = [[I, dt I], [0, I]]`` and a ``H``
    with two non-zero columns (no BLAS/LAPACK calls: they cost most of the kernel's compile
    time). In place.
    """
    q2 = q * q
    qa, qb, qc = 0.25 * dt ** 4 * q2, 0.5 * dt ** 3 * q2, dt * dt * q2
    zp0, zp1 = z[0] + dt * z[2], z[1] + dt * z[3]
    FP = np.empty((4, 4))
    Pp = np.empty((4, 4))
    for b in range(4):
        FP[0, b] = P[0, b] + dt * P[2, b]
        FP[1, b] = P[1, b] + dt * P[3, b]
        FP[2, b] = P[2, b]
        FP[3, b] = P[3, b]
    for a in range(4):
        Pp[a, 0] = FP[a, 0] + dt * FP[a, 2]
        Pp[a, 1] = FP[a, 1] + dt * FP[a, 3]
        Pp[a, 2] = FP[a, 2]
        Pp[a, 3] = FP[a, 3]
    for k in range(2):
        Pp[k, k] += qa
        Pp[k, k + 2] += qb
        Pp[k + 2, k] += qb
        Pp[k + 2, k + 2] += qc
    dx, dy = zp0, zp1
    r2 = max(dx * dx + dy * dy, 1e-9)
    rr = np.sqrt(r2)
    h00, h01, h10, h11 = dx / rr, dy / rr, -dy / r2, dx / r2
    y0 = rho - rr
    y1 = _wrap(beta - (np.arctan2(dy, dx) - psi))
    PH = np.empty((4, 2))  # Pp H^T
    for a in range(4):
        PH[a, 0] = Pp[a, 0] * h00 + Pp[a, 1] * h01
        PH[a, 1] = Pp[a, 0] * h10 + Pp[a, 1] * h11
    s00 = h00 * PH[0, 0] + h01 * PH[1, 0] + sr * sr
    s01 = h00 * PH[0, 1] + h01 * PH[1, 1]
    s10 = h10 * PH[0, 0] + h11 * PH[1, 0]
    s11 = h10 * PH[0, 1] + h11 * PH[1, 1] + sb * sb
    det = s00 * s11 - s01 * s10
    i00, i01, i10, i11 = s11 / det, -s01 / det, -s10 / det, s00 / det
    K = np.empty((4, 2))
    for a in range(4):
        K[a, 0] = PH[a, 0] * i00 + PH[a, 1] * i10
        K[a, 1] = PH[a, 0] * i01 + PH[a, 1] * i11
    z[0] = zp0 + K[0, 0] * y0 + K[0, 1] * y1
    z[1] = zp1 + K[1, 0] * y0 + K[1, 1] * y1
    z[2] = z[2] + K[2, 0] * y0 + K[2, 1] * y1
    z[3] = z[3] + K[3, 0] * y0 + K[3, 1] * y1
    IKH = np.zeros((4, 4))
    for a in range(4):
        IKH[a, a] = 1.0
        IKH[a, 0] -= K[a, 0] * h00 + K[a, 1] * h10
        IKH[a, 1] -= K[a, 0] * h01 + K[a, 1] * h11
    rr0, rr1 = sr * sr, sb * sb
    # Joseph form P = (I - KH) Pp (I - KH)^T + K R K^T. Columns 2, 3 of I - KH are those of the
    # identity (H has two non-zero columns), so with Pp and A finite the terms 0 * x of the
    # 4-term sums add signed zeros to a sum that started at +0.0 (never -0.0): no-ops, left out;
    # 1.0 * x = x. Non-finite entries take the full sums (the same numbers as before).
    # x * 0.0 is 0 for finite x, NaN otherwise: fin says whether Pp's rows 2, 3 are finite
    probe = 0.0
    for b in range(4):
        probe += Pp[2, b] * 0.0 + Pp[3, b] * 0.0
    fin = probe == 0.0
    A = np.empty((4, 4))
    for a in range(4):
        for b in range(4):
            acc = 0.0
            if fin:
                acc += IKH[a, 0] * Pp[0, b]
                acc += IKH[a, 1] * Pp[1, b]
            else:
                for c in range(4):
                    acc += IKH[a, c] * Pp[c, b]
            A[a, b] = acc
    if fin:
        for b in range(4):
            A[2, b] += Pp[2, b]
            A[3, b] += Pp[3, b]
        probe = 0.0
        for a in range(4):
            probe += A[a, 2] * 0.0 + A[a, 3] * 0.0
        fin = probe == 0.0
    for a in range(4):
        for b in range(4):
            acc = 0.0
            if fin:
                acc += A[a, 0] * IKH[b, 0]
                acc += A[a, 1] * IKH[b, 1]
                if b >= 2:
                    acc += A[a, b]
            else:
                for c in range(4):
                    acc += A[a, c] * IKH[b, c]
            P[a, b] = acc + K[a, 0] * rr0 * K[b, 0] + K[a, 1] * rr1 * K[b, 1]


@njit
def _walk(c, k, cu, state):
    """One bounded random-walk step of current vector ``c[k]`` (paper: |c| <= 1/5 of the speed)."""
    c[k, 0] += cu.c_std * next_normal(state, 0)
    if not cu.cross_only:
        c[k, 1] += cu.c_std * next_normal(state, 0)
    mag = np.sqrt(c[k, 0] ** 2 + c[k, 1] ** 2)
    if mag > cu.c_max:
        c[k, 0] *= cu.c_max / mag
        c[k, 1] *= cu.c_max / mag


@njit
def _field_at(nodes, cu, X, Y, out, j):
    """Current of the spatial field at (X, Y) into ``out[j]``: the node walks of the grid cell
    around the point, bilinear weights normalized to unit norm (the variance of one walk at
    every point), magnitude bounded by ``c_max`` (docs/mission.md, "Ocean current")."""
    fx = min(max((X - cu.origin[0]) / cu.spacing, 0.0), cu.nx - 1.000001)
    fy = min(max((Y - cu.origin[1]) / cu.spacing, 0.0), cu.ny - 1.000001)
    ix, iy = int(fx), int(fy)
    ax, ay = fx - ix, fy - iy
    w00, w10, w01, w11 = (1 - ax) * (1 - ay), ax * (1 - ay), (1 - ax) * ay, ax * ay
    norm = np.sqrt(w00 * w00 + w10 * w10 + w01 * w01 + w11 * w11)
    k00, k10, k01, k11 = ix * cu.ny + iy, (ix + 1) * cu.ny + iy, ix * cu.ny + iy + 1, (ix + 1) * cu.ny + iy + 1
    for a in range(2):
        out[j, a] = (w00 * nodes[k00, a] + w10 * nodes[k10, a] + w01 * nodes[k01, a] + w11 * nodes[k11, a]) / norm
    mag = np.sqrt(out[j, 0] ** 2 + out[j, 1] ** 2)
    if mag > cu.c_max:
        out[j, 0] *= cu.c_max / mag
        out[j, 1] *= cu.c_max / mag


@njit
def _sense(run, j, st, hx, hy, t, tm, se, ri, out, state, hl, nx, ny, M):
    """Side-scan imaging of vehicle ``j`` (heading ``(hx, hy) = (cos, sin) psi``): coverage cells
    and detections abeam within half a swath."""
    pX, pY = st[j, 4], st[j, 5]
    w2 = 0.5 * se.swath
    ext = w2 + hl + se.cell
    i0 = max(int(np.floor((pX - ext - se.origin[0]) / se.cell)), 0)
    i1 = min(int(np.floor((pX + ext - se.origin[0]) / se.cell)) + 1, nx)
    j0 = max(int(np.floor((pY - ext - se.origin[1]) / se.cell)), 0)
    j1 = min(int(np.floor((pY + ext - se.origin[1]) / se.cell)) + 1, ny)
    for ci in range(i0, i1):
        cxp = se.origin[0] + (ci + 0.5) * se.cell - pX
        for cj in range(j0, j1):
            cyp = se.origin[1] + (cj + 0.5) * se.cell - pY
            f = cxp * hx + cyp * hy
            lat = -cxp * hy + cyp * hx
            if abs(f) <= hl + 0.5 * se.cell and abs(lat) <= w2:
                out.cov[run, ci, cj] = True
    for m in range(M):
        if out.det_v[run, m] >= 0:
            continue
        mxp = ri.mines[run, m, 0] - pX
        myp = ri.mines[run, m, 1] - pY
        f = mxp * hx + myp * hy
        lat = -mxp * hy + myp * hx
        if -hl <= f < hl and abs(lat) <= w2 and next_uniform(state, 2) < se.pd:
            out.det_t[run, m] = t
            out.det_v[run, m] = j


@njit(inline="always")
def _rk4(s, c0, s0, T, d, pl, cx, cy, dt, substeps, kk, tmp):
    """``substeps`` RK4 steps of one vehicle's state ``s`` with thrust ``T`` and rudder ``d`` held;
    ``c0, s0`` are cos and sin of the heading ``s[3]`` on entry (the first stage's).

    The four stages share one call site of the (inlined) derivative, so it is compiled once.
    """
    h = 0.5 * dt
    for it in range(substeps):
        for stage in range(4):
            if stage == 0:
                for a in range(7):
                    tmp[a] = s[a]
            else:
                c = dt if stage == 3 else h
                for a in range(7):
                    tmp[a] = s[a] + c * kk[stage - 1, a]
            c, sn = c0, s0
            if it > 0 or stage > 0:
                c, sn = np.cos(tmp[3]), np.sin(tmp[3])
            _deriv(tmp, c, sn, T, d, pl.mode, pl.linear, pl.nonlinear, pl.thrust_gain, cx, cy, pl.uref, kk[stage])
        for a in range(7):
            s[a] += dt / 6.0 * (kk[0, a] + 2.0 * kk[1, a] + 2.0 * kk[2, a] + kk[3, a])


@njit(nogil=True)
def simulate(tm, pl, ck, fm, cu, nv, se, ri, out, r0, r1):
    """Advance runs ``r0 .. r1-1`` for up to ``tm.n_steps`` controller periods (module docstring).

    Arguments are :mod:`lqgltr.mission.layout` tuples: ``tm`` Timing, ``pl`` Plant, ``ck``
    Compensators, ``fm`` Formation, ``cu`` Current, ``nv`` Navigation, ``se`` Sensor, ``ri``
    RunInputs, ``out`` Outputs (written in place).
    """
    V = ri.x0.shape[1]
    nk = ck.A.shape[1]
    wp = fm.waypoints
    nwp = wp.shape[0]
    Tc = tm.dt * tm.substeps
    M = ri.mines.shape[1]
    nx, ny = out.cov.shape[1], out.cov.shape[2]
    sr, sb = nv.range_std, nv.bearing_std
    su, sh, nfix = nv.speed_std, nv.heading_std, nv.fix_every
    t_op, tmin, tmax, dmax = pl.t_op, pl.tmin, pl.tmax, pl.dmax
    rec, rec_run = out.rec, out.rec_run
    for run in range(r0, r1):
        st = ri.x0[run].copy()
        xk = np.zeros((V, nk))
        ua = np.zeros((V, 2))
        dcmd = np.zeros(V)  # the saturated rudder command (the fin actuator's input), recorded
        psid = np.zeros(V)
        ey = np.zeros(V)
        fe = np.zeros((V, 2))
        relerr = np.zeros(V)
        zk = np.zeros((V, 4))
        Pk = np.zeros((V, 4, 4))
        ekf_init = np.zeros(V, dtype=np.bool_)
        kk = np.empty((4, 7))
        tmp = np.empty(7)
        y = np.empty(3)
        uc = np.empty(2)
        xn = np.empty(nk)
        cur = np.zeros((1, 2))
        nodes = np.zeros((cu.nx * cu.ny if cu.spatial else 0, 2))
        cv = np.zeros((V, 2))
        hc = np.zeros(V)
        hs = np.zeros(V)
        psim = np.zeros(V)  # measured heading (compass), its noise, cos and sin
        wh = np.zeros(V)
        mc = np.zeros(V)
        ms = np.zeros(V)
        um = np.zeros(V)  # measured speed (DVL) and its noise
        wu = np.zeros(V)
        xh, yh = 0.0, 0.0  # the leader's position estimate (with position fixes)
        wpi = 0
        msep = np.inf
        out.t_done[run] = np.nan
        state = ri.rng[run]
        for m in range(M):
            out.det_t[run, m] = np.nan
            out.det_v[run, m] = -1
        for step in range(tm.n_steps):
            t = step * Tc
            # -- ocean current: bounded random walk, one for all or one per field node
            if cu.c_std > 0.0 and step > 0 and step % cu.every == 0:
                walks = nodes if cu.spatial else cur
                for k in range(walks.shape[0]):
                    _walk(walks, k, cu, state)
            for j in range(V):
                if cu.spatial:
                    _field_at(nodes, cu, st[j, 4], st[j, 5], cv, j)
                else:
                    cv[j, 0] = cur[0, 0]
                    cv[j, 1] = cur[0, 1]
            # -- leader's position: exact, or a fix every nfix periods and dead reckoning between
            if nfix > 0:
                if step % nfix == 0:
                    xh = st[0, 4]
                    yh = st[0, 5]
                    if nv.fix_std > 0.0:
                        xh = xh + nv.fix_std * next_normal(state, 3)
                        yh = yh + nv.fix_std * next_normal(state, 3)
                X0, Y0 = xh, yh
                relerr[0] = np.sqrt((xh - st[0, 4]) ** 2 + (yh - st[0, 5]) ** 2)
            else:
                X0, Y0 = st[0, 4], st[0, 5]
            # -- leader: waypoint LOS with circle of acceptance (eq. 3.1)
            while wpi < nwp and (wp[wpi, 0] - X0) ** 2 + (wp[wpi, 1] - Y0) ** 2 < fm.racc * fm.racc:
                wpi += 1
            if wpi >= nwp:
                out.t_done[run] = t
                break
            # cos and sin of every heading, once per step: guidance, sensor and the first RK4 stage
            for j in range(V):
                hc[j] = np.cos(st[j, 3])
                hs[j] = np.sin(st[j, 3])
            # -- own-ship sensors: compass heading, then DVL speed, of every vehicle
            for j in range(V):
                if sh > 0.0:
                    wh[j] = sh * next_normal(state, 3)
                    psim[j] = st[j, 3] + wh[j]
                    mc[j] = np.cos(psim[j])
                    ms[j] = np.sin(psim[j])
                else:
                    psim[j] = st[j, 3]
                    mc[j] = hc[j]
                    ms[j] = hs[j]
            for j in range(V):
                if su > 0.0:
                    wu[j] = su * next_normal(state, 3)
                    um[j] = st[j, 0] + wu[j]
                else:
                    um[j] = st[j, 0]
            psid[0] = np.arctan2(wp[wpi, 1] - Y0, wp[wpi, 0] - X0)
            ey[0] = st[0, 6]
            # lateral unit vector of the formation: field-fixed (swap) or attached to the leader
            # (the followers use the leader's compass heading; the true error its true heading)
            if fm.mode == 0:
                nX, nY = fm.lat_dir[0], fm.lat_dir[1]
                tX, tY = nX, nY
            else:
                nX, nY = -fm.attach_sign * ms[0], fm.attach_sign * mc[0]
                tX, tY = -fm.attach_sign * hs[0], fm.attach_sign * hc[0]
            # -- followers: range/bearing to the reference -> formation point -> e_x (3.2), LOS
            for i in range(1, V):
                psi = st[i, 3]
                q = fm.ref[i]
                dX, dY = st[q, 4] - st[i, 4], st[q, 5] - st[i, 5]
                if sr > 0.0 or sb > 0.0 or sh > 0.0:
                    # range and bearing relative to the body (true heading: the geometry), turned
                    # into the field frame with the follower's compass heading pm
                    pm = psim[i]
                    if sr > 0.0 or sb > 0.0:
                        rho = np.sqrt(dX * dX + dY * dY) + sr * next_normal(state, 1)
                        beta = np.arctan2(dY, dX) - psi + sb * next_normal(state, 1)
                    else:
                        rho = np.sqrt(dX * dX + dY * dY)
                        beta = np.arctan2(dY, dX) - psi
                    if nv.use_ekf:
                        if not ekf_init[i]:
                            zk[i, 0] = rho * np.cos(beta + pm)
                            zk[i, 1] = rho * np.sin(beta + pm)
                            zk[i, 2] = 0.0
                            zk[i, 3] = 0.0
                            Pk[i, :, :] = 0.0
                            Pk[i, 0, 0] = sr * sr + (rho * sb) ** 2 + 1e-6
                            Pk[i, 1, 1] = Pk[i, 0, 0]
                            Pk[i, 2, 2] = 1.0
                            Pk[i, 3, 3] = 1.0
                            ekf_init[i] = True
                        else:
                            ekf_step(zk[i], Pk[i], rho, beta, pm, Tc, nv.ekf_q, max(sr, 1e-6), max(sb, 1e-6))
                        hX, hY = zk[i, 0], zk[i, 1]
                    else:
                        hX, hY = rho * np.cos(beta + pm), rho * np.sin(beta + pm)
                else:
                    hX, hY = dX, dY
                relerr[i] = np.sqrt((hX - dX) ** 2 + (hY - dY) ** 2)
                lo, fo = fm.lat_off[i], fm.fwd_off[i]
                PX, PY = hX + lo * nX, hY + lo * nY
                ey[i] = PX * mc[i] + PY * ms[i] - fo - fm.kchase
                psid[i] = np.arctan2(PY, PX)
                # true formation error: desired position (k + x_d0i behind the point) - actual
                c, sn = hc[i], hs[i]
                TX, TY = dX + lo * tX, dY + lo * tY
                fe[i, 0] = TX - (fo + fm.kchase) * c
                fe[i, 1] = TY - (fo + fm.kchase) * sn
            # -- compensators u = -K(z) y on the measured outputs, saturation, fin actuator,
            #    anti-windup on the rudder actually applied
            for j in range(V):
                y[0] = um[j] - pl.u_op
                y[1] = _wrap(psim[j] - psid[j])
                y[2] = ey[j]
                for a in range(2):
                    acc = 0.0
                    for b in range(nk):
                        acc += ck.C[j, a, b] * xk[j, b]
                    for b in range(3):
                        acc += ck.D[j, a, b] * y[b]
                    uc[a] = -acc
                ua[j, 0] = min(max(uc[0], tmin - t_op), tmax - t_op)
                dc = min(max(uc[1], -dmax), dmax)
                dcmd[j] = dc
                if pl.servo or pl.rate_lim:
                    # ua[j, 1] still holds the rudder applied over the last period
                    dprev = ua[j, 1]
                    dn = dc
                    if pl.servo:  # first-order servo, exact over the period, command held
                        dn = dc + (dprev - dc) * pl.servo_a
                    if pl.rate_lim:
                        dn = min(max(dn, dprev - pl.rate_step), dprev + pl.rate_step)
                    ua[j, 1] = dn
                else:
                    ua[j, 1] = dc
                for a in range(nk):
                    acc = 0.0
                    for b in range(nk):
                        acc += ck.A[j, a, b] * xk[j, b]
                    for b in range(3):
                        acc += ck.B[j, a, b] * y[b]
                    acc += ck.M[j, a, 0] * (ua[j, 0] - uc[0]) + ck.M[j, a, 1] * (ua[j, 1] - uc[1])
                    xn[a] = acc
                for a in range(nk):  # (an element loop: slice assignment from an array compiles numba's
                    xk[j, a] = xn[a]  # string-formatting error path, ~25 s of the compile)
            # -- record
            if step % tm.rec_every == 0:
                kr = step // tm.rec_every
                if kr < rec.shape[1]:
                    for j in range(V):
                        rec[run, kr, j, _X] = st[j, 4]
                        rec[run, kr, j, _Y] = st[j, 5]
                        rec[run, kr, j, _PSI] = st[j, 3]
                        rec[run, kr, j, _U] = st[j, 0]
                        rec[run, kr, j, _R] = st[j, 2]
                        rec[run, kr, j, _THRUST] = ua[j, 0] + t_op
                        rec[run, kr, j, _RUDDER] = ua[j, 1]
                        rec[run, kr, j, _EX] = fe[j, 0]
                        rec[run, kr, j, _EY] = fe[j, 1]
                        rec[run, kr, j, _E_X] = ey[j]
                        rec[run, kr, j, _PSI_D] = psid[j]
                        rec[run, kr, j, _REL_ERR] = relerr[j]
                        rec[run, kr, j, _RUDDER_CMD] = dcmd[j]
                    rec_run[run, kr, _WP] = wpi
                    rec_run[run, kr, _CX] = cv[0, 0]
                    rec_run[run, kr, _CY] = cv[0, 1]
            # -- side-scan sensor: coverage and detections while not turning hard
            if step % tm.sens_every == 0:
                for j in range(V):
                    if abs(st[j, 2]) > se.rmax:
                        continue
                    hl = 0.5 * abs(st[j, 0]) * Tc * tm.sens_every
                    _sense(run, j, st, hc[j], hs[j], t, tm, se, ri, out, state, hl, nx, ny, M)
            # -- plant: RK4 with the input held over the controller period
            for j in range(V):
                T = ua[j, 0] + t_op
                d = ua[j, 1]
                s = st[j]
                e_prev = s[6]
                px, py = s[4], s[5]
                _rk4(s, hc[j], hs[j], T, d, pl, cv[j, 0], cv[j, 1], tm.dt, tm.substeps, kk, tmp)
                if j == 0 and su > 0.0:  # the leader integrates its measured speed into e_x0
                    s[6] = s[6] - Tc * wu[0]
                if j == 0 and nfix > 0:
                    # dead reckoning: the period's displacement over ground (bottom-tracking DVL)
                    # in the compass frame, plus the DVL's speed error along the measured heading
                    ddx, ddy = s[4] - px, s[5] - py
                    if sh > 0.0:
                        ce, se_ = np.cos(wh[0]), np.sin(wh[0])  # the sample's compass error
                        ddx, ddy = ce * ddx - se_ * ddy, se_ * ddx + ce * ddy
                    if su > 0.0:
                        ddx = ddx + Tc * wu[0] * mc[0]
                        ddy = ddy + Tc * wu[0] * ms[0]
                    xh = xh + ddx
                    yh = yh + ddy
                # conditional integration of the leader's e_x0 (3.6) while the thrust is
                # saturated in the direction the integral pushes it (anti-windup)
                if pl.aw_int and j == 0 and (
                    (ua[0, 0] >= tmax - t_op and s[6] > e_prev) or (ua[0, 0] <= tmin - t_op and s[6] < e_prev)
                ):
                    s[6] = e_prev
            for i in range(V):
                for j in range(i + 1, V):
                    dd = np.sqrt((st[i, 4] - st[j, 4]) ** 2 + (st[i, 5] - st[j, 5]) ** 2)
                    msep = min(msep, dd)
        out.min_sep[run] = msep




