/*
 * Ahead-of-time compiled platoon simulator: the same step loop as lqgltr/mission/kernel.py
 * (numba), written in C so that a fresh install does not spend ~20 s compiling it on the first
 * run. Built by `pip install .` (setup.py, ext_modules) and called through ctypes from
 * lqgltr/mission/native.py (ctypes releases the GIL for the call).
 *
 * Every floating-point expression is written in the order kernel.py evaluates it (left to
 * right, numba's `x ** n` as its unrolled square-and-multiply, Python's float `%` and
 * min/max), and the file is compiled with -ffp-contract=off and without -ffast-math, so the
 * numbers are bitwise those of the numba kernel (tests/test_kernel_equivalence.py). Change
 * the two files together.
 *
 * The module has no Python-level functions: PyInit__ckernel only makes the shared object
 * importable, so that the import system finds the file built for this interpreter.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* integer parameters (ip[]), in the order of lqgltr/mission/native.py:INT_FIELDS */
enum {
    I_N_STEPS, I_SUBSTEPS, I_REC_EVERY, I_SENS_EVERY, I_MODE, I_AW_INT, I_FM_MODE, I_CU_EVERY,
    I_CROSS_ONLY, I_SPATIAL, I_CU_NX, I_CU_NY, I_USE_EKF, I_V, I_NK, I_NWP, I_M, I_NX, I_NY,
    I_NREC, I_NCOL, I_NCOL_RUN, I_R0, I_R1,
    I_C_X, I_C_Y, I_C_PSI, I_C_U, I_C_R, I_C_THRUST, I_C_RUDDER, I_C_EX, I_C_EY, I_C_E_X,
    I_C_PSI_D, I_C_REL_ERR, I_C_RUDDER_CMD, I_C_WP, I_C_CX, I_C_CY, I_FIX_EVERY, I_SERVO, I_RATE_LIM,
    I_COUNT
};

/* float parameters (fp[]), in the order of lqgltr/mission/native.py:FLOAT_FIELDS */
enum {
    F_DT, F_TGAIN, F_T_OP, F_U_OP, F_TMIN, F_TMAX, F_DMAX, F_UREF, F_RACC, F_KCHASE, F_ATTACH,
    F_LAT_DIR0, F_LAT_DIR1, F_C_MAX, F_C_STD, F_CU_OX, F_CU_OY, F_SPACING, F_RANGE_STD,
    F_BEARING_STD, F_EKF_Q, F_SE_OX, F_SE_OY, F_CELL, F_SWATH, F_RMAX, F_PD, F_SPEED_STD,
    F_HEADING_STD, F_FIX_STD, F_SERVO_A, F_RATE_STEP,
    F_COUNT
};

/* random streams per run (lqgltr/mission/streams.py:N_STREAMS) */
#define N_STREAMS 4

int lqgltr_kernel_abi(void) { return 100000 * N_STREAMS + 1000 * I_COUNT + F_COUNT; }

static const double PI = 3.141592653589793; /* numpy.pi */

/* ---- Python semantics ---------------------------------------------------------------- */
static inline double pymax(double a, double b) { return b > a ? b : a; }
static inline double pymin(double a, double b) { return b < a ? b : a; }
static inline int64_t imax(int64_t a, int64_t b) { return b > a ? b : a; }
static inline int64_t imin(int64_t a, int64_t b) { return b < a ? b : a; }

static inline double pymod(double vx, double wx) /* Python float %, Objects/floatobject.c */
{
    double mod = fmod(vx, wx);
    if (mod) {
        if ((wx < 0) != (mod < 0)) mod += wx;
    } else {
        mod = copysign(0.0, wx);
    }
    return mod;
}

static inline double wrap(double a) { return pymod(a + PI, 2.0 * PI) - PI; }

/* ---- SplitMix64 streams (lqgltr/mission/rng.py) -------------------------------------- */
static inline uint64_t sm_next(uint64_t *state, int k)
{
    state[k] = state[k] + 0x9E3779B97F4A7C15ULL;
    uint64_t z = state[k];
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

static inline double next_uniform(uint64_t *state, int k)
{
    return (double)(sm_next(state, k) >> 11) * (1.0 / 9007199254740992.0);
}

static inline double next_normal(uint64_t *state, int k)
{
    double u1 = 1.0 - next_uniform(state, k);
    double u2 = next_uniform(state, k);
    return sqrt(-2.0 * log(u1)) * cos(2.0 * PI * u2);
}

/* ---- plant ---------------------------------------------------------------------------- */
/* c, sn: cos and sin of the heading s[3] */
static inline void deriv(const double *s, double c, double sn, double T, double d, int64_t mode,
                         const double *lin, const double *p, double tgain, double cx, double cy,
                         double uref, double *out)
{
    double u = s[0], v = s[1], r = s[2];
    if (mode == 0) {
        out[0] = lin[0] * (u - lin[8]) + lin[1] * (T - lin[9]);
        out[1] = lin[2] * v + lin[3] * r + lin[6] * d;
        out[2] = lin[4] * v + lin[5] * r + lin[7] * d;
    } else { /* lqgltr.remus.nonlinear.derivatives_kernel */
        double thrust = tgain * T;
        double uu = u * u;
        double X = p[5] * u * fabs(u) + p[6] * v * r + p[7] * r * r + thrust;
        double Y = p[8] * v * fabs(v) + p[9] * r * fabs(r) + p[10] * u * v + p[11] * u * r
                   + p[12] * uu * d;
        double N = p[13] * v * fabs(v) + p[14] * r * fabs(r) + p[15] * u * v + p[16] * u * r
                   + p[17] * uu * d;
        out[0] = p[0] * X;
        out[1] = p[1] * Y + p[2] * N;
        out[2] = p[3] * Y + p[4] * N;
    }
    out[3] = r;
    out[4] = u * c - v * sn + cx;
    out[5] = u * sn + v * c + cy;
    out[6] = uref - u;
}

/* c0, s0: cos and sin of the heading s[3] on entry (the first stage's; computed once per step) */
static void rk4(double *s, double c0, double s0, double T, double d, int64_t mode, const double *lin,
                const double *nl, double tgain, double uref, double cx, double cy, double dt,
                int64_t substeps)
{
    double kk[4][7], tmp[7];
    double h = 0.5 * dt;
    for (int64_t it = 0; it < substeps; it++) {
        for (int stage = 0; stage < 4; stage++) {
            if (stage == 0) {
                for (int a = 0; a < 7; a++) tmp[a] = s[a];
            } else {
                double c = stage == 3 ? dt : h;
                for (int a = 0; a < 7; a++) tmp[a] = s[a] + c * kk[stage - 1][a];
            }
            double c = c0, sn = s0;
            if (it > 0 || stage > 0) {
                c = cos(tmp[3]);
                sn = sin(tmp[3]);
            }
            deriv(tmp, c, sn, T, d, mode, lin, nl, tgain, cx, cy, uref, kk[stage]);
        }
        for (int a = 0; a < 7; a++)
            s[a] += dt / 6.0 * (kk[0][a] + 2.0 * kk[1][a] + 2.0 * kk[2][a] + kk[3][a]);
    }
}

/* ---- relative-position EKF (kernel.ekf_step) ------------------------------------------ */
static void ekf_step(double *z, double *P, double rho, double beta, double psi, double dt,
                     double q, double sr, double sb)
{
    double q2 = q * q;
    double dt2 = dt * dt;
    double dt4 = dt2 * dt2;          /* numba: dt ** 4 */
    double dt3 = dt * dt2;           /* numba: dt ** 3 */
    double qa = 0.25 * dt4 * q2, qb = 0.5 * dt3 * q2, qc = dt * dt * q2;
    double zp0 = z[0] + dt * z[2], zp1 = z[1] + dt * z[3];
    double FP[4][4], Pp[4][4], PH[4][2], K[4][2], IKH[4][4], A[4][4];
    for (int b = 0; b < 4; b++) {
        FP[0][b] = P[0 * 4 + b] + dt * P[2 * 4 + b];
        FP[1][b] = P[1 * 4 + b] + dt * P[3 * 4 + b];
        FP[2][b] = P[2 * 4 + b];
        FP[3][b] = P[3 * 4 + b];
    }
    for (int a = 0; a < 4; a++) {
        Pp[a][0] = FP[a][0] + dt * FP[a][2];
        Pp[a][1] = FP[a][1] + dt * FP[a][3];
        Pp[a][2] = FP[a][2];
        Pp[a][3] = FP[a][3];
    }
    for (int k = 0; k < 2; k++) {
        Pp[k][k] += qa;
        Pp[k][k + 2] += qb;
        Pp[k + 2][k] += qb;
        Pp[k + 2][k + 2] += qc;
    }
    double dx = zp0, dy = zp1;
    double r2 = pymax(dx * dx + dy * dy, 1e-9);
    double rr = sqrt(r2);
    double h00 = dx / rr, h01 = dy / rr, h10 = -dy / r2, h11 = dx / r2;
    double y0 = rho - rr;
    double y1 = wrap(beta - (atan2(dy, dx) - psi));
    for (int a = 0; a < 4; a++) {
        PH[a][0] = Pp[a][0] * h00 + Pp[a][1] * h01;
        PH[a][1] = Pp[a][0] * h10 + Pp[a][1] * h11;
    }
    double s00 = h00 * PH[0][0] + h01 * PH[1][0] + sr * sr;
    double s01 = h00 * PH[0][1] + h01 * PH[1][1];
    double s10 = h10 * PH[0][0] + h11 * PH[1][0];
    double s11 = h10 * PH[0][1] + h11 * PH[1][1] + sb * sb;
    double det = s00 * s11 - s01 * s10;
    double i00 = s11 / det, i01 = -s01 / det, i10 = -s10 / det, i11 = s00 / det;
    for (int a = 0; a < 4; a++) {
        K[a][0] = PH[a][0] * i00 + PH[a][1] * i10;
        K[a][1] = PH[a][0] * i01 + PH[a][1] * i11;
    }
    z[0] = zp0 + K[0][0] * y0 + K[0][1] * y1;
    z[1] = zp1 + K[1][0] * y0 + K[1][1] * y1;
    z[2] = z[2] + K[2][0] * y0 + K[2][1] * y1;
    z[3] = z[3] + K[3][0] * y0 + K[3][1] * y1;
    memset(IKH, 0, sizeof IKH);
    for (int a = 0; a < 4; a++) {
        IKH[a][a] = 1.0;
        IKH[a][0] -= K[a][0] * h00 + K[a][1] * h10;
        IKH[a][1] -= K[a][0] * h01 + K[a][1] * h11;
    }
    double rr0 = sr * sr, rr1 = sb * sb;
    /* Joseph form P = (I - KH) Pp (I - KH)^T + K R K^T. Columns 2, 3 of I - KH are those of the
     * identity (H has two non-zero columns), so with Pp and A finite the terms 0 * x of the
     * 4-term sums add signed zeros to a sum that started at +0.0 (never -0.0): no-ops, left
     * out; 1.0 * x = x. Non-finite entries take the full sums (kernel.ekf_step, same order). */
    /* x * 0.0 is 0 for finite x, NaN otherwise: fin says whether Pp's rows 2, 3 are finite */
    double probe = 0.0;
    for (int b = 0; b < 4; b++) probe += Pp[2][b] * 0.0 + Pp[3][b] * 0.0;
    int fin = probe == 0.0;
    if (fin) {
        for (int a = 0; a < 4; a++)
            for (int b = 0; b < 4; b++) {
                double acc = 0.0;
                acc += IKH[a][0] * Pp[0][b];
                acc += IKH[a][1] * Pp[1][b];
                A[a][b] = acc;
            }
        for (int b = 0; b < 4; b++) {
            A[2][b] += Pp[2][b];
            A[3][b] += Pp[3][b];
        }
        probe = 0.0;
        for (int a = 0; a < 4; a++) probe += A[a][2] * 0.0 + A[a][3] * 0.0;
        fin = probe == 0.0;
    } else {
        for (int a = 0; a < 4; a++)
            for (int b = 0; b < 4; b++) {
                double acc = 0.0;
                for (int c = 0; c < 4; c++) acc += IKH[a][c] * Pp[c][b];
                A[a][b] = acc;
            }
    }
    double AI[4][4];
    if (fin) {
        for (int a = 0; a < 4; a++) {
            for (int b = 0; b < 4; b++) {
                double acc = 0.0;
                acc += A[a][0] * IKH[b][0];
                acc += A[a][1] * IKH[b][1];
                AI[a][b] = acc;
            }
            AI[a][2] += A[a][2];
            AI[a][3] += A[a][3];
        }
    } else {
        for (int a = 0; a < 4; a++)
            for (int b = 0; b < 4; b++) {
                double acc = 0.0;
                for (int c = 0; c < 4; c++) acc += A[a][c] * IKH[b][c];
                AI[a][b] = acc;
            }
    }
    for (int a = 0; a < 4; a++)
        for (int b = 0; b < 4; b++) {
            double acc = AI[a][b];
            P[a * 4 + b] = acc + K[a][0] * rr0 * K[b][0] + K[a][1] * rr1 * K[b][1];
        }
}

void lqgltr_ekf_step(double *z, double *P, const double *args)
{
    ekf_step(z, P, args[0], args[1], args[2], args[3], args[4], args[5], args[6]);
}

/* ---- ocean current -------------------------------------------------------------------- */
static void walk(double *c, int64_t k, const double *fp, int64_t cross_only, uint64_t *state)
{
    double c_std = fp[F_C_STD], c_max = fp[F_C_MAX];
    c[2 * k] += c_std * next_normal(state, 0);
    if (!cross_only) c[2 * k + 1] += c_std * next_normal(state, 0);
    double mag = sqrt(c[2 * k] * c[2 * k] + c[2 * k + 1] * c[2 * k + 1]);
    if (mag > c_max) {
        c[2 * k] *= c_max / mag;
        c[2 * k + 1] *= c_max / mag;
    }
}

static void field_at(const double *nodes, const double *fp, int64_t gnx, int64_t gny, double X,
                     double Y, double *out)
{
    double fx = pymin(pymax((X - fp[F_CU_OX]) / fp[F_SPACING], 0.0), (double)gnx - 1.000001);
    double fy = pymin(pymax((Y - fp[F_CU_OY]) / fp[F_SPACING], 0.0), (double)gny - 1.000001);
    int64_t ix = (int64_t)fx, iy = (int64_t)fy;
    double ax = fx - (double)ix, ay = fy - (double)iy;
    double w00 = (1 - ax) * (1 - ay), w10 = ax * (1 - ay), w01 = (1 - ax) * ay, w11 = ax * ay;
    double norm = sqrt(w00 * w00 + w10 * w10 + w01 * w01 + w11 * w11);
    int64_t k00 = ix * gny + iy, k10 = (ix + 1) * gny + iy, k01 = ix * gny + iy + 1,
            k11 = (ix + 1) * gny + iy + 1;
    for (int a = 0; a < 2; a++)
        out[a] = (w00 * nodes[2 * k00 + a] + w10 * nodes[2 * k10 + a] + w01 * nodes[2 * k01 + a]
                  + w11 * nodes[2 * k11 + a]) / norm;
    double c_max = fp[F_C_MAX];
    double mag = sqrt(out[0] * out[0] + out[1] * out[1]);
    if (mag > c_max) {
        out[0] *= c_max / mag;
        out[1] *= c_max / mag;
    }
}

/* ---- compensator ---------------------------------------------------------------------- */
/* One period of a compensator of order nk (kernel.simulate, same sums in the same order):
 * u_c = -(C x + D y), u_a = u_c saturated, x <- A x + B y + M (u_a - u_c); *dcmd the saturated
 * rudder command (the fin actuator's input). */
/* Fin actuator (kernel.simulate): the saturated command dc, the rudder applied over the last
 * period dprev; servo: first-order, exact over the period with dc held (a = exp(-T/tau));
 * rate limit: at most rs per period. */
typedef struct {
    int64_t servo, rate_lim;
    double a, rs;
} Fin;

static inline double fin_apply(const Fin *fin, double dc, double dprev)
{
    double dn = dc;
    if (fin->servo) dn = dc + (dprev - dc) * fin->a;
    if (fin->rate_lim) dn = pymin(pymax(dn, dprev - fin->rs), dprev + fin->rs);
    return dn;
}

static inline void compensate_n(const double *A, const double *B, const double *Mm, const double *C,
                                const double *D, double *x, const double *y, int64_t nk,
                                double tlo, double thi, double dmax, const Fin *fin, double *ua,
                                double *xn, double *dcmd)
{
    double uc[2];
    for (int a = 0; a < 2; a++) {
        double acc = 0.0;
        for (int64_t b = 0; b < nk; b++) acc += C[a * nk + b] * x[b];
        for (int b = 0; b < 3; b++) acc += D[a * 3 + b] * y[b];
        uc[a] = -acc;
    }
    ua[0] = pymin(pymax(uc[0], tlo), thi);
    double dc = pymin(pymax(uc[1], -dmax), dmax);
    *dcmd = dc;
    /* ua[1] still holds the rudder applied over the last period */
    ua[1] = (fin->servo || fin->rate_lim) ? fin_apply(fin, dc, ua[1]) : dc;
    for (int64_t a = 0; a < nk; a++) {
        double acc = 0.0;
        for (int64_t b = 0; b < nk; b++) acc += A[a * nk + b] * x[b];
        for (int b = 0; b < 3; b++) acc += B[a * 3 + b] * y[b];
        acc += Mm[a * 2] * (ua[0] - uc[0]) + Mm[a * 2 + 1] * (ua[1] - uc[1]);
        xn[a] = acc;
    }
    for (int64_t a = 0; a < nk; a++) x[a] = xn[a];
}

/* The common orders with nk a compile-time constant (unrolled loops; the same operations). */
static void compensate(const double *A, const double *B, const double *Mm, const double *C,
                       const double *D, double *x, const double *y, int64_t nk, double tlo,
                       double thi, double dmax, const Fin *fin, double *ua, double *xn, double *dcmd)
{
    switch (nk) {
    case 4: compensate_n(A, B, Mm, C, D, x, y, 4, tlo, thi, dmax, fin, ua, xn, dcmd); break;
    case 5: compensate_n(A, B, Mm, C, D, x, y, 5, tlo, thi, dmax, fin, ua, xn, dcmd); break;
    case 6: compensate_n(A, B, Mm, C, D, x, y, 6, tlo, thi, dmax, fin, ua, xn, dcmd); break;
    default: compensate_n(A, B, Mm, C, D, x, y, nk, tlo, thi, dmax, fin, ua, xn, dcmd); break;
    }
}

/* ---- the batch ------------------------------------------------------------------------ */
typedef struct {
    const double *lin, *nl, *ckA, *ckB, *ckM, *ckC, *ckD, *wp;
    const int64_t *ref;
    const double *lat_off, *fwd_off, *x0;
    uint64_t *rng;
    const double *mines;
    double *rec, *rec_run;
    uint8_t *cov;
    double *det_t;
    int64_t *det_v;
    double *t_done, *min_sep;
} Arrays;

/* Side-scan imaging of vehicle j, heading (hx, hy) = (cos, sin) psi (kernel._sense). */
static void sense(int64_t run, int64_t j, const double *st, double hx, double hy, double t,
                  const int64_t *ip, const double *fp, const Arrays *ar, uint64_t *state, double hl)
{
    int64_t nx = ip[I_NX], ny = ip[I_NY], M = ip[I_M];
    double cell = fp[F_CELL], ox = fp[F_SE_OX], oy = fp[F_SE_OY];
    double pX = st[j * 7 + 4], pY = st[j * 7 + 5];
    double w2 = 0.5 * fp[F_SWATH];
    double ext = w2 + hl + cell;
    int64_t i0 = imax((int64_t)floor((pX - ext - ox) / cell), 0);
    int64_t i1 = imin((int64_t)floor((pX + ext - ox) / cell) + 1, nx);
    int64_t j0 = imax((int64_t)floor((pY - ext - oy) / cell), 0);
    int64_t j1 = imin((int64_t)floor((pY + ext - oy) / cell) + 1, ny);
    uint8_t *cov = ar->cov + run * nx * ny;
    for (int64_t ci = i0; ci < i1; ci++) {
        double cxp = ox + ((double)ci + 0.5) * cell - pX;
        for (int64_t cj = j0; cj < j1; cj++) {
            double cyp = oy + ((double)cj + 0.5) * cell - pY;
            double f = cxp * hx + cyp * hy;
            double lat = -cxp * hy + cyp * hx;
            if (fabs(f) <= hl + 0.5 * cell && fabs(lat) <= w2) cov[ci * ny + cj] = 1;
        }
    }
    const double *mines = ar->mines + run * M * 2;
    for (int64_t m = 0; m < M; m++) {
        if (ar->det_v[run * M + m] >= 0) continue;
        double mxp = mines[2 * m] - pX;
        double myp = mines[2 * m + 1] - pY;
        double f = mxp * hx + myp * hy;
        double lat = -mxp * hy + myp * hx;
        if (-hl <= f && f < hl && fabs(lat) <= w2 && next_uniform(state, 2) < fp[F_PD]) {
            ar->det_t[run * M + m] = t;
            ar->det_v[run * M + m] = j;
        }
    }
}

/* Advance runs ip[I_R0] .. ip[I_R1]-1 (kernel.simulate). Returns 0, or -1 when out of memory. */
int lqgltr_simulate(const int64_t *ip, const double *fp, void *const *arrays)
{
    Arrays ar = {
        arrays[0], arrays[1], arrays[2], arrays[3], arrays[4], arrays[5], arrays[6], arrays[7],
        arrays[8], arrays[9], arrays[10], arrays[11], arrays[12], arrays[13], arrays[14],
        arrays[15], arrays[16], arrays[17], arrays[18], arrays[19], arrays[20],
    };
    const int64_t V = ip[I_V], nk = ip[I_NK], nwp = ip[I_NWP], M = ip[I_M];
    const int64_t n_rec = ip[I_NREC], NC = ip[I_NCOL], NCR = ip[I_NCOL_RUN];
    const int64_t n_steps = ip[I_N_STEPS], substeps = ip[I_SUBSTEPS], rec_every = ip[I_REC_EVERY];
    const int64_t sens_every = ip[I_SENS_EVERY], mode = ip[I_MODE], cu_every = ip[I_CU_EVERY];
    const int64_t spatial = ip[I_SPATIAL], gnx = ip[I_CU_NX], gny = ip[I_CU_NY];
    const double dt = fp[F_DT];
    const double Tc = dt * (double)substeps;
    const double sr = fp[F_RANGE_STD], sb = fp[F_BEARING_STD];
    const double t_op = fp[F_T_OP], tmin = fp[F_TMIN], tmax = fp[F_TMAX], dmax = fp[F_DMAX];
    const double racc = fp[F_RACC], kchase = fp[F_KCHASE];
    const double su = fp[F_SPEED_STD], sh = fp[F_HEADING_STD], fix_std = fp[F_FIX_STD];
    const int64_t nfix = ip[I_FIX_EVERY];
    const Fin fin = {ip[I_SERVO], ip[I_RATE_LIM], fp[F_SERVO_A], fp[F_RATE_STEP]};
    const double *wp = ar.wp;
    const int64_t n_nodes = spatial ? gnx * gny : 0;

    /* per-run work arrays: st | xk | ua | psid | ey | relerr | fe | zk | Pk | xn | nodes | cur | cv | hc | hs
     * | psim | wh | mc | ms | um | wu */
    size_t nd = (size_t)(7 * V + V * nk + 2 * V + 3 * V + 2 * V + 4 * V + 16 * V + nk + 2 * n_nodes + 2 + 2 * V
                         + 2 * V + 6 * V + V);
    double *work = malloc(nd * sizeof(double));
    uint8_t *ekf_init = malloc((size_t)V);
    if (!work || !ekf_init) {
        free(work);
        free(ekf_init);
        return -1;
    }
    double *st = work, *xk = st + 7 * V, *ua = xk + V * nk, *psid = ua + 2 * V, *ey = psid + V;
    double *relerr = ey + V, *fe = relerr + V, *zk = fe + 2 * V, *Pk = zk + 4 * V;
    double *xn = Pk + 16 * V, *nodes = xn + nk, *cur = nodes + 2 * n_nodes, *cv = cur + 2;
    double *hc = cv + 2 * V, *hs = hc + V;
    double *psim = hs + V, *wh = psim + V, *mc = wh + V, *ms = mc + V, *um = ms + V, *wu = um + V;
    double *dcmd = wu + V; /* the saturated rudder command of each vehicle, recorded */
    double y[3];

    for (int64_t run = ip[I_R0]; run < ip[I_R1]; run++) {
        memcpy(st, ar.x0 + run * V * 7, (size_t)(V * 7) * sizeof(double));
        memset(xk, 0, (size_t)(V * nk) * sizeof(double));
        memset(ua, 0, (size_t)(V * 2) * sizeof(double));
        memset(dcmd, 0, (size_t)V * sizeof(double));
        memset(psid, 0, (size_t)V * sizeof(double));
        memset(ey, 0, (size_t)V * sizeof(double));
        memset(fe, 0, (size_t)(V * 2) * sizeof(double));
        memset(relerr, 0, (size_t)V * sizeof(double));
        memset(zk, 0, (size_t)(V * 4) * sizeof(double));
        memset(Pk, 0, (size_t)(V * 16) * sizeof(double));
        memset(ekf_init, 0, (size_t)V);
        memset(nodes, 0, (size_t)(2 * n_nodes) * sizeof(double));
        cur[0] = cur[1] = 0.0;
        memset(cv, 0, (size_t)(V * 2) * sizeof(double));
        memset(psim, 0, (size_t)(6 * V) * sizeof(double));
        double xh = 0.0, yh = 0.0; /* the leader's position estimate (with position fixes) */
        int64_t wpi = 0;
        double msep = INFINITY;
        ar.t_done[run] = NAN;
        uint64_t *state = ar.rng + run * N_STREAMS;
        for (int64_t m = 0; m < M; m++) {
            ar.det_t[run * M + m] = NAN;
            ar.det_v[run * M + m] = -1;
        }
        for (int64_t step = 0; step < n_steps; step++) {
            double t = (double)step * Tc;
            /* ocean current: bounded random walk, one for all or one per field node */
            if (fp[F_C_STD] > 0.0 && step > 0 && step % cu_every == 0) {
                double *walks = spatial ? nodes : cur;
                int64_t nw = spatial ? n_nodes : 1;
                for (int64_t k = 0; k < nw; k++) walk(walks, k, fp, ip[I_CROSS_ONLY], state);
            }
            for (int64_t j = 0; j < V; j++) {
                if (spatial) {
                    field_at(nodes, fp, gnx, gny, st[j * 7 + 4], st[j * 7 + 5], cv + 2 * j);
                } else {
                    cv[2 * j] = cur[0];
                    cv[2 * j + 1] = cur[1];
                }
            }
            /* leader's position: exact, or a fix every nfix periods and dead reckoning between */
            double X0, Y0;
            if (nfix > 0) {
                if (step % nfix == 0) {
                    xh = st[4];
                    yh = st[5];
                    if (fix_std > 0.0) {
                        xh = xh + fix_std * next_normal(state, 3);
                        yh = yh + fix_std * next_normal(state, 3);
                    }
                }
                X0 = xh;
                Y0 = yh;
                double ex0 = xh - st[4], ey0 = yh - st[5];
                relerr[0] = sqrt(ex0 * ex0 + ey0 * ey0);
            } else {
                X0 = st[4];
                Y0 = st[5];
            }
            /* leader: waypoint LOS with circle of acceptance (eq. 3.1) */
            while (wpi < nwp) {
                double ddx = wp[2 * wpi] - X0, ddy = wp[2 * wpi + 1] - Y0;
                if (!(ddx * ddx + ddy * ddy < racc * racc)) break;
                wpi++;
            }
            if (wpi >= nwp) {
                ar.t_done[run] = t;
                break;
            }
            /* cos and sin of every heading, once per step: guidance, sensor and the first RK4 stage */
            for (int64_t j = 0; j < V; j++) {
                double psi = st[j * 7 + 3]; /* one load: gcc pairs the two calls into one sincos */
                hc[j] = cos(psi);
                hs[j] = sin(psi);
            }
            /* own-ship sensors: compass heading, then DVL speed, of every vehicle */
            for (int64_t j = 0; j < V; j++) {
                if (sh > 0.0) {
                    wh[j] = sh * next_normal(state, 3);
                    psim[j] = st[j * 7 + 3] + wh[j];
                    double pm = psim[j];
                    mc[j] = cos(pm);
                    ms[j] = sin(pm);
                } else {
                    psim[j] = st[j * 7 + 3];
                    mc[j] = hc[j];
                    ms[j] = hs[j];
                }
            }
            for (int64_t j = 0; j < V; j++) {
                if (su > 0.0) {
                    wu[j] = su * next_normal(state, 3);
                    um[j] = st[j * 7 + 0] + wu[j];
                } else {
                    um[j] = st[j * 7 + 0];
                }
            }
            psid[0] = atan2(wp[2 * wpi + 1] - Y0, wp[2 * wpi] - X0);
            ey[0] = st[6];
            double nX, nY, tX, tY;
            if (ip[I_FM_MODE] == 0) {
                nX = fp[F_LAT_DIR0];
                nY = fp[F_LAT_DIR1];
                tX = nX;
                tY = nY;
            } else {
                nX = -fp[F_ATTACH] * ms[0];
                nY = fp[F_ATTACH] * mc[0];
                tX = -fp[F_ATTACH] * hs[0];
                tY = fp[F_ATTACH] * hc[0];
            }
            /* followers: range/bearing to the reference -> formation point -> e_x (3.2), LOS */
            for (int64_t i = 1; i < V; i++) {
                double psi = st[i * 7 + 3];
                int64_t q = ar.ref[i];
                double dX = st[q * 7 + 4] - st[i * 7 + 4], dY = st[q * 7 + 5] - st[i * 7 + 5];
                double hX, hY;
                if (sr > 0.0 || sb > 0.0 || sh > 0.0) {
                    double pm = psim[i];
                    double rho = sqrt(dX * dX + dY * dY);
                    double beta;
                    if (sr > 0.0 || sb > 0.0) {
                        rho = rho + sr * next_normal(state, 1);
                        beta = atan2(dY, dX) - psi;
                        beta = beta + sb * next_normal(state, 1);
                    } else {
                        beta = atan2(dY, dX) - psi;
                    }
                    if (ip[I_USE_EKF]) {
                        double *z = zk + 4 * i, *P = Pk + 16 * i;
                        if (!ekf_init[i]) {
                            z[0] = rho * cos(beta + pm);
                            z[1] = rho * sin(beta + pm);
                            z[2] = 0.0;
                            z[3] = 0.0;
                            memset(P, 0, 16 * sizeof(double));
                            double rs = rho * sb;
                            P[0] = sr * sr + rs * rs + 1e-6;
                            P[5] = P[0];
                            P[10] = 1.0;
                            P[15] = 1.0;
                            ekf_init[i] = 1;
                        } else {
                            ekf_step(z, P, rho, beta, pm, Tc, fp[F_EKF_Q], pymax(sr, 1e-6),
                                     pymax(sb, 1e-6));
                        }
                        hX = z[0];
                        hY = z[1];
                    } else {
                        hX = rho * cos(beta + pm);
                        hY = rho * sin(beta + pm);
                    }
                } else {
                    hX = dX;
                    hY = dY;
                }
                double ex = hX - dX, eyy = hY - dY;
                relerr[i] = sqrt(ex * ex + eyy * eyy);
                double lo = ar.lat_off[i], fo = ar.fwd_off[i];
                double PX = hX + lo * nX, PY = hY + lo * nY;
                ey[i] = PX * mc[i] + PY * ms[i] - fo - kchase;
                psid[i] = atan2(PY, PX);
                double c = hc[i], sn = hs[i];
                double TX = dX + lo * tX, TY = dY + lo * tY;
                fe[2 * i] = TX - (fo + kchase) * c;
                fe[2 * i + 1] = TY - (fo + kchase) * sn;
            }
            /* compensators u = -K(z) y, saturation, anti-windup */
            for (int64_t j = 0; j < V; j++) {
                const double *A = ar.ckA + j * nk * nk, *B = ar.ckB + j * nk * 3;
                const double *Mm = ar.ckM + j * nk * 2, *C = ar.ckC + j * 2 * nk, *D = ar.ckD + j * 6;
                double *x = xk + j * nk;
                y[0] = um[j] - fp[F_U_OP];
                y[1] = wrap(psim[j] - psid[j]);
                y[2] = ey[j];
                compensate(A, B, Mm, C, D, x, y, nk, tmin - t_op, tmax - t_op, dmax, &fin, ua + 2 * j, xn,
                           dcmd + j);
            }
            /* record */
            if (step % rec_every == 0) {
                int64_t kr = step / rec_every;
                if (kr < n_rec) {
                    double *row = ar.rec + (run * n_rec + kr) * V * NC;
                    for (int64_t j = 0; j < V; j++) {
                        double *rj = row + j * NC;
                        const double *s = st + j * 7;
                        rj[ip[I_C_X]] = s[4];
                        rj[ip[I_C_Y]] = s[5];
                        rj[ip[I_C_PSI]] = s[3];
                        rj[ip[I_C_U]] = s[0];
                        rj[ip[I_C_R]] = s[2];
                        rj[ip[I_C_THRUST]] = ua[2 * j] + t_op;
                        rj[ip[I_C_RUDDER]] = ua[2 * j + 1];
                        rj[ip[I_C_EX]] = fe[2 * j];
                        rj[ip[I_C_EY]] = fe[2 * j + 1];
                        rj[ip[I_C_E_X]] = ey[j];
                        rj[ip[I_C_PSI_D]] = psid[j];
                        rj[ip[I_C_REL_ERR]] = relerr[j];
                        rj[ip[I_C_RUDDER_CMD]] = dcmd[j];
                    }
                    double *rr = ar.rec_run + (run * n_rec + kr) * NCR;
                    rr[ip[I_C_WP]] = (double)wpi;
                    rr[ip[I_C_CX]] = cv[0];
                    rr[ip[I_C_CY]] = cv[1];
                }
            }
            /* side-scan sensor: coverage and detections while not turning hard */
            if (step % sens_every == 0) {
                for (int64_t j = 0; j < V; j++) {
                    if (fabs(st[j * 7 + 2]) > fp[F_RMAX]) continue;
                    double hl = 0.5 * fabs(st[j * 7 + 0]) * Tc * (double)sens_every;
                    sense(run, j, st, hc[j], hs[j], t, ip, fp, &ar, state, hl);
                }
            }
            /* plant: RK4 with the input held over the controller period */
            for (int64_t j = 0; j < V; j++) {
                double T = ua[2 * j] + t_op;
                double d = ua[2 * j + 1];
                double *s = st + j * 7;
                double e_prev = s[6];
                double px = s[4], py = s[5];
                rk4(s, hc[j], hs[j], T, d, mode, ar.lin, ar.nl, fp[F_TGAIN], fp[F_UREF], cv[2 * j],
                    cv[2 * j + 1], dt, substeps);
                if (j == 0 && su > 0.0) s[6] = s[6] - Tc * wu[0];
                if (j == 0 && nfix > 0) { /* dead reckoning (kernel.simulate) */
                    double ddx = s[4] - px, ddy = s[5] - py;
                    if (sh > 0.0) {
                        double w = wh[0];
                        double ce = cos(w), se = sin(w);
                        double rx = ce * ddx - se * ddy, ry = se * ddx + ce * ddy;
                        ddx = rx;
                        ddy = ry;
                    }
                    if (su > 0.0) {
                        ddx = ddx + Tc * wu[0] * mc[0];
                        ddy = ddy + Tc * wu[0] * ms[0];
                    }
                    xh = xh + ddx;
                    yh = yh + ddy;
                }
                if (ip[I_AW_INT] && j == 0
                    && ((ua[0] >= tmax - t_op && s[6] > e_prev) || (ua[0] <= tmin - t_op && s[6] < e_prev)))
                    s[6] = e_prev;
            }
            for (int64_t i = 0; i < V; i++)
                for (int64_t j = i + 1; j < V; j++) {
                    double ddx = st[i * 7 + 4] - st[j * 7 + 4], ddy = st[i * 7 + 5] - st[j * 7 + 5];
                    double dd = sqrt(ddx * ddx + ddy * ddy);
                    msep = pymin(msep, dd);
                }
        }
        ar.min_sep[run] = msep;
    }
    free(work);
    free(ekf_init);
    return 0;
}

static struct PyModuleDef ckernel_module = {
    PyModuleDef_HEAD_INIT, "_ckernel",
    "Compiled mission kernel; loaded through ctypes by lqgltr.mission.native.", -1, NULL,
};

PyMODINIT_FUNC PyInit__ckernel(void) { return PyModule_Create(&ckernel_module); }
