/* The hand-built pulse fitness (docs/sources.md §9.2, eqs. 2-7 corrected). */
#include "fitness.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#define PI_D 3.14159265358979323846
#define DT_D ((double)FIT_DT_US / 1e6) /* the fitness's sampling period T, s (the paper's T = 0.01;
                                          the build's tick) */

const char *fit_fail_name(fit_fail_t f)
{
    switch (f) {
    case FIT_OK: return "none";
    case FIT_TINY_TIME_CONSTANT: return "tiny_time_constant";
    case FIT_NONFINITE: return "nonfinite";
    case FIT_PEAK_LOW: return "peak_low";
    case FIT_PEAK_HIGH: return "peak_high";
    case FIT_SLOPE: return "slope";
    case FIT_DIRECTION: return "wrong_direction";
    case FIT_NO_CUTOFF: return "no_cutoff";
    case FIT_NO_ZERO_CROSSING: return "no_zero_crossing";
    case FIT_RADIUS: return "radius";
    case FIT_CORR_RATIO: return "corr_ratio";
    }
    return "unknown";
}

/* Gaussian bump with peak 1 and a one-sided stretch r for x < mu. */
static double bump(double x, double mu, double sigma, double r)
{
    if (x < mu) {
        x = mu - r * (x - mu);
    }
    return exp(-(x - mu) * (x - mu) / (2.0 * sigma * sigma));
}

static void result_reset(pulse_result_t *r)
{
    r->fitness = 0.0;
    r->fail = FIT_OK;
    r->peak = 0.0;
    r->peak_step = 0;
    r->tc_s = 0.0;
    r->terminal = 0.0;
    r->cumulated = 0.0;
    r->max_slope = 0.0;
    r->stop_step = 0;
    r->steps = 0;
    r->crossed_zero = false;
    r->f1 = r->f2 = r->f3 = r->f4 = 0.0;
}

static void fail(pulse_result_t *r, fit_fail_t why, double score)
{
    r->fail = why;
    r->fitness = score;
}

fit_fail_t fit_params_check(const cpg_params_t *p)
{
    if (cpg_params_integrable(p)) { /* the reference's rule: negative Tu, Tv are scored */
        return FIT_OK;
    }
    return (isfinite(p->tu_s) && isfinite(p->tv_s) && isfinite(p->s0) && isfinite(p->b) &&
            isfinite(p->wfe)) ? FIT_TINY_TIME_CONSTANT : FIT_NONFINITE;
}

static bool params_integrable(const cpg_params_t *p, pulse_result_t *r)
{
    const fit_fail_t why = fit_params_check(p);
    if (why != FIT_OK) {
        fail(r, why, -10.0);
        return false;
    }
    return true;
}

double fit_pulse_slope_limit(const pulse_options_t *opt)
{
    return opt->slope_factor * 2.0 * PI_D / 3.0;
}

/* ---- Step 3 of docs/sources.md §9.2 as a resumable sample loop -------------------- */

typedef struct {
    /* Monotonic queues (sample indices) for the sliding window's max and min; at most
     * one push per sample, so plain arrays without wrap-around suffice. */
    int qmax[FIT_PULSE_STEPS + 1], qmin[FIT_PULSE_STEPS + 1];
    int hmax, tmax, hmin, tmin;
    int k;           /* last sample consumed */
    int dir;
    double yprev, cum, slope_limit;
    bool stopped, cutoff;
} pass2_t;

static void pass2_init(pass2_t *q, const pulse_options_t *opt)
{
    q->hmax = q->tmax = q->hmin = q->tmin = 0;
    q->k = 0;
    q->dir = 0;
    q->yprev = 0.0;
    q->cum = 0.0;
    q->slope_limit = fit_pulse_slope_limit(opt);
    q->stopped = false;
    q->cutoff = false;
}

/* Consumes samples q->k + 1 .. upto of y (peak r->peak known); stops at the first
 * stopping sample. */
static void pass2_run(pass2_t *q, const float *y, int upto, pulse_result_t *r)
{
    const double peak = r->peak;
    int k;
    for (k = q->k + 1; k <= upto && !q->stopped; k++) {
        const double yk = (double)y[k];
        double slope;
        q->k = k;
        if (yk < 0.0) {
            r->crossed_zero = true;
        }
        q->cum += fabs(yk) / peak;
        slope = fabs(yk - q->yprev) / DT_D / peak;
        if (slope > r->max_slope) {
            r->max_slope = slope;
        }
        if (slope > q->slope_limit) {
            r->stop_step = k;
            fail(r, FIT_SLOPE, -3.1);
            q->stopped = true;
            break;
        }
        if (k <= FIT_WINDOW) {
            /* the sign count of samples 1..100, tested once, at the 100th (docs/sources.md §9.2) */
            q->dir += (yk > 0.0) ? 1 : -1;
            if (k == FIT_WINDOW && q->dir < 0) {
                r->stop_step = k;
                fail(r, FIT_DIRECTION, -1.0);
                q->stopped = true;
                break;
            }
        }
        /* Window of the last FIT_WINDOW samples, k - 99 .. k. */
        while (q->tmax > q->hmax && (double)y[q->qmax[q->tmax - 1]] <= yk) { q->tmax--; }
        q->qmax[q->tmax++] = k;
        while (q->tmin > q->hmin && (double)y[q->qmin[q->tmin - 1]] >= yk) { q->tmin--; }
        q->qmin[q->tmin++] = k;
        if (q->qmax[q->hmax] <= k - FIT_WINDOW) { q->hmax++; }
        if (q->qmin[q->hmin] <= k - FIT_WINDOW) { q->hmin++; }
        if (k >= FIT_WINDOW) {
            const double wmax = (double)y[q->qmax[q->hmax]];
            const double wmin = (double)y[q->qmin[q->hmin]];
            const double wabs = (fabs(wmax) > fabs(wmin)) ? fabs(wmax) : fabs(wmin);
            if (wabs < 0.01 || wmax - wmin < 0.01) {
                q->cutoff = true;
                r->tc_s = (double)(k - 1) * DT_D;  /* t grew only on samples that went on */
                r->terminal = yk;
                r->stop_step = k;
                q->stopped = true;
                break;
            }
        }
        q->yprev = yk;
    }
    r->cumulated = q->cum;
}

/* Steps 4 and 5, once the loop has stopped or consumed all FIT_PULSE_STEPS samples. */
static void pass2_finish(const pass2_t *q, pulse_result_t *r)
{
    if (r->fail != FIT_OK) {
        return;  /* slope or direction */
    }
    if (!q->cutoff) {
        r->stop_step = FIT_PULSE_STEPS;
        r->tc_s = (double)FIT_PULSE_STEPS * DT_D;
        fail(r, FIT_NO_CUTOFF, -1.0);
        return;
    }
    if (!r->crossed_zero) {
        fail(r, FIT_NO_ZERO_CROSSING, -1.0);
        return;
    }
    {
        double n = q->cum * DT_D / r->tc_s;
        if (n > 2.0 / PI_D) {
            n = 2.0 / PI_D;
        }
        r->f1 = bump(r->tc_s, 1.5, 0.6, 2.0);
        r->f2 = exp(-fabs(r->terminal) / 10.0);
        r->f3 = bump(r->peak, 10.0, 1.0, 0.2);
        r->f4 = 0.49 * cos(PI_D * PI_D / 2.0 * n) + 0.5;
        r->fitness = r->f1 * (0.4 * r->f2 + 0.4 * r->f3 + 0.2 * r->f4);
        r->fail = FIT_OK;
    }
}

/* ---- A proof that the rest of the free pulse stays below the peak seen so far -------
 *
 * Step 2 needs max |y| over all 5 s, so read literally every vector costs 500 steps. But
 * the unit is linear: (d, e) = (u2 - u1, v2 - v1) follows its own 2x2 system, and the
 * exact RK4 map of it is the 2x2 matrix Md = P(h A_d), P(z) = 1 + z + z^2/2 + z^3/6 + z^4/24
 * (docs/cpg.md); the common mode c = (u1 + u2 - 2 eq, v1 + v2 - 2 eq) likewise follows
 * Mc = P(h A_c). The float trajectory is the exact affine map plus a rounding error per
 * step, bounded below from the state size (a generous a-priori bound, 32 unit roundoffs
 * of everything a step touches, amplified by P(h L) with L a Lipschitz constant of the
 * derivative). A 2x2 matrix with eigenvalues of modulus rho < 1 has bounded powers
 * (complex pair: M^m = rho^m (cos(m t) I + sin(m t) J); real pair: M^m = l1^m P1 + l2^m P2),
 * so from the current state one gets a bound U on |y| at every later sample, rounding
 * included. If U is below the running max, the running max is the 5 s max, and no later
 * sample can be non-finite: the result of step 2 is known without integrating further.
 * Otherwise (slow decay, unstable or nearly defective matrices) the check fails and the
 * integration simply goes on. fit_pulse with full_horizon = true never uses the proof;
 * tests/host_tools compare both on random and PSO-visited vectors, bit for bit. */

#define UNIT_ROUNDOFF 5.9604644775390625e-8  /* 2^-24, float */

typedef struct {
    bool ok;
    bool complex_d;
    double md[2][2];
    double rho_d, jd[2][2];          /* complex: |eig|, J                    */
    double l1d, l2d, p1d[2][2], p2d[2][2];  /* real: eigenvalues, projectors */
    double kd;                       /* sup_m ||Md^m||_inf                   */
    double nd_row;                   /* sum_m ||e1' Md^m||_1                 */
    double nd_sum;                   /* sum_m ||Md^m||_inf                   */
    double kc, nc;                   /* sup_m ||Mc^m||_inf, sum_m of it      */
    double eq;                       /* equilibrium s0 / (1 + b + wfe)       */
    double lip_h;                    /* P(h L)                               */
    double s0abs, gain, inv_t;       /* |s0|, 2 + |b| + |wfe|, 1/|Tu| + 1/|Tv| */
} bound_t;

static void rk4_matrix(const double a[2][2], double h, double m[2][2])
{
    /* m = I + Z (I + Z/2 (I + Z/3 (I + Z/4))), Z = h a (Horner) */
    double z[2][2], t[2][2], r[2][2];
    int i, j, n;
    for (i = 0; i < 2; i++) {
        for (j = 0; j < 2; j++) {
            z[i][j] = h * a[i][j];
            r[i][j] = (i == j) ? 1.0 : 0.0;
        }
    }
    for (n = 4; n >= 1; n--) {
        for (i = 0; i < 2; i++) {
            for (j = 0; j < 2; j++) {
                t[i][j] = (z[i][0] * r[0][j] + z[i][1] * r[1][j]) / (double)n;
            }
        }
        for (i = 0; i < 2; i++) {
            for (j = 0; j < 2; j++) {
                r[i][j] = ((i == j) ? 1.0 : 0.0) + t[i][j];
            }
        }
    }
    memcpy(m, r, sizeof r);
}

static double norm_inf(const double m[2][2])
{
    const double a = fabs(m[0][0]) + fabs(m[0][1]);
    const double b = fabs(m[1][0]) + fabs(m[1][1]);
    return a > b ? a : b;
}

/* Power bounds of a 2x2 matrix: K >= sup_m ||M^m||_inf, N >= sum_m ||M^m||_inf,
 * row >= sum_m ||e1' M^m||_1, plus the decomposition for the output bound. */
static bool power_bounds(const double m[2][2], bool *is_complex, double *rho, double jm[2][2],
                         double *l1, double *l2, double p1[2][2], double p2[2][2], double *k,
                         double *nsum, double *row)
{
    const double tr = m[0][0] + m[1][1];
    const double det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    const double disc = tr * tr / 4.0 - det;
    int i, j;
    if (!isfinite(tr) || !isfinite(det)) {
        return false;
    }
    if (disc < 0.0) {
        const double re = tr / 2.0, im = sqrt(-disc);
        *is_complex = true;
        *rho = sqrt(det);
        if (!(*rho < 1.0 - 1e-9) || im < 1e-6) {
            return false;
        }
        for (i = 0; i < 2; i++) {
            for (j = 0; j < 2; j++) {
                jm[i][j] = (m[i][j] - ((i == j) ? re : 0.0)) / im;
            }
        }
        *k = 1.0 + norm_inf(jm);
        *nsum = *k / (1.0 - *rho);
        *row = (1.0 + fabs(jm[0][0]) + fabs(jm[0][1])) / (1.0 - *rho);
    } else {
        const double sq = sqrt(disc);
        *is_complex = false;
        *l1 = tr / 2.0 + sq;
        *l2 = tr / 2.0 - sq;
        if (!(fabs(*l1) < 1.0 - 1e-9) || !(fabs(*l2) < 1.0 - 1e-9) || sq < 1e-6) {
            return false;
        }
        for (i = 0; i < 2; i++) {
            for (j = 0; j < 2; j++) {
                const double id = (i == j) ? 1.0 : 0.0;
                p1[i][j] = (m[i][j] - *l2 * id) / (*l1 - *l2);
                p2[i][j] = (m[i][j] - *l1 * id) / (*l2 - *l1);
            }
        }
        *k = norm_inf(p1) + norm_inf(p2);
        *nsum = norm_inf(p1) / (1.0 - fabs(*l1)) + norm_inf(p2) / (1.0 - fabs(*l2));
        *row = (fabs(p1[0][0]) + fabs(p1[0][1])) / (1.0 - fabs(*l1)) +
               (fabs(p2[0][0]) + fabs(p2[0][1])) / (1.0 - fabs(*l2));
    }
    return isfinite(*k) && isfinite(*nsum) && isfinite(*row) && *k < 1e6;
}

static void bound_init(const cpg_params_t *p, bound_t *bd)
{
    const double tu = (double)p->tu_s, tv = (double)p->tv_s, b = (double)p->b;
    const double w = (double)p->wfe, s0 = (double)p->s0, h = (double)FIT_DT_S;
    const double ad[2][2] = { { (w - 1.0) / tu, -b / tu }, { 1.0 / tv, -1.0 / tv } };
    const double ac[2][2] = { { -(1.0 + w) / tu, -b / tu }, { 1.0 / tv, -1.0 / tv } };
    double mc[2][2], jc[2][2], p1c[2][2], p2c[2][2], rc, l1c, l2c, rowc, hl;
    bool cc;

    memset(bd, 0, sizeof *bd);
    if (p->rectified || !(tu > 0.0) || !(tv > 0.0) || fabs(1.0 + b + w) < 1e-6) {
        return;  /* the proof is for the linear unit with positive time constants */
    }
    rk4_matrix(ad, h, bd->md);
    rk4_matrix(ac, h, mc);
    if (!power_bounds(bd->md, &bd->complex_d, &bd->rho_d, bd->jd, &bd->l1d, &bd->l2d, bd->p1d,
                      bd->p2d, &bd->kd, &bd->nd_sum, &bd->nd_row)) {
        return;
    }
    if (!power_bounds(mc, &cc, &rc, jc, &l1c, &l2c, p1c, p2c, &bd->kc, &bd->nc, &rowc)) {
        return;
    }
    bd->eq = s0 / (1.0 + b + w);
    bd->gain = 2.0 + fabs(b) + fabs(w);  /* bounds |s0 - u - b v - w y| / X and |y - v| / X */
    bd->inv_t = 1.0 / tu + 1.0 / tv;
    bd->s0abs = fabs(s0);
    hl = h * (bd->gain / tu + 2.0 / tv);
    bd->lip_h = 1.0 + hl + hl * hl / 2.0 + hl * hl * hl / 6.0 + hl * hl * hl * hl / 24.0;
    bd->ok = isfinite(bd->eq) && isfinite(bd->lip_h) && hl < 3.0;
}

/* Per-step rounding bound of each state component when all states stay within x_abs. */
static double step_noise(const bound_t *bd, double x_abs)
{
    const double h = (double)FIT_DT_S;
    const double stage = x_abs * bd->lip_h;
    return 32.0 * UNIT_ROUNDOFF * (stage + h * (bd->s0abs + bd->gain * stage) * bd->inv_t) *
           bd->lip_h;
}

/* Upper bound on |y| at every sample after state s, or -1 if none can be proven. */
static double future_bound(const bound_t *bd, const cpg_state_t *s)
{
    const double u1 = (double)s->u1, v1 = (double)s->v1, u2 = (double)s->u2, v2 = (double)s->v2;
    const double z0 = u2 - u1, z1 = v2 - v1;                          /* exact in double */
    const double c0 = u1 + u2 - 2.0 * bd->eq, c1 = v1 + v2 - 2.0 * bd->eq;
    const double zn = fmax(fabs(z0), fabs(z1)), cn = fmax(fabs(c0), fabs(c1));
    double x0, x_assumed, eta, x1, free_d;

    /* states stay within |eq| + (|c| + |z|) / 2; assume twice that (+1) and check */
    x0 = fabs(bd->eq) + 0.5 * (bd->kc * cn + bd->kd * zn);
    x_assumed = 2.0 * x0 + 1.0;
    eta = 2.0 * step_noise(bd, x_assumed);  /* a difference of two states */
    x1 = fabs(bd->eq) + 0.5 * (bd->kc * cn + bd->nc * eta + bd->kd * zn + bd->nd_sum * eta);
    if (!(x1 <= x_assumed) || !isfinite(x1)) {
        return -1.0;
    }
    if (bd->complex_d) {
        const double jz = bd->jd[0][0] * z0 + bd->jd[0][1] * z1;
        free_d = bd->rho_d * sqrt(z0 * z0 + jz * jz);
    } else {
        const double a = bd->p1d[0][0] * z0 + bd->p1d[0][1] * z1;
        const double b = bd->p2d[0][0] * z0 + bd->p2d[0][1] * z1;
        free_d = fabs(bd->l1d) * fabs(a) + fabs(bd->l2d) * fabs(b);
    }
    /* the float subtraction y = u2 - u1 rounds once more (4u); 1e-6 relative and 1e-12
     * absolute cover the double arithmetic of the bound itself */
    return (free_d + bd->nd_row * eta) * (1.0 + 4.0 * UNIT_ROUNDOFF + 1e-6) + 1e-12;
}

/* ---- Lanes: FIT_LANES free pulses integrated side by side -------------------------- */

typedef struct {
    const cpg_params_t *p;
    pulse_result_t *r;
    float m[4][4], off[4];  /* matrix step: x <- m x + off                      */
    cpg_state_t s;
    int k;            /* steps integrated = last sample index in y       */
    int scanned;      /* samples 0..scanned included in the running max  */
    bool active;
    bool max_known;   /* r->peak is the 5 s max                          */
    bound_t bd;
    pass2_t q;
    float y[FIT_PULSE_STEPS + FIT_CHUNK + 1];
} lane_t;

/* FIT_CHUNK steps of every lane with the firmware's cpg_step. flatten inlines it (from
 * firmware/cpg.c, link time) so that the lanes' independent chains interleave: the
 * arithmetic is the firmware's, only its scheduling changes. */
__attribute__((flatten)) static void integrate_chunk(lane_t *ln)
{
    int n, l;
    for (n = 0; n < FIT_CHUNK; n++) {
#pragma GCC unroll 8
        for (l = 0; l < FIT_LANES; l++) {
            cpg_step(ln[l].p, &ln[l].s, 0.0f, 0.0f, FIT_DT_S);
            ln[l].y[ln[l].k + n + 1] = cpg_output(ln[l].p, &ln[l].s);
        }
    }
    for (l = 0; l < FIT_LANES; l++) {
        ln[l].k += FIT_CHUNK;
    }
}

/* The matrix step: RK4 applied to the affine x' = A x + c is, exactly, the affine map
 * x <- P(hA) x + h Q(hA) c with P(z) = 1 + z + z^2/2 + z^3/6 + z^4/24 and
 * Q(z) = 1 + z/2 + z^2/6 + z^3/24; computed in double, rounded to float once. */
static void matrix_init(const cpg_params_t *p, lane_t *ln)
{
    const double h = (double)FIT_DT_S, iu = 1.0 / (double)p->tu_s, iv = 1.0 / (double)p->tv_s;
    const double b = (double)p->b, w = (double)p->wfe, s0 = (double)p->s0;
    const double a[4][4] = { { -iu, -b * iu, -w * iu, 0.0 }, { iv, -iv, 0.0, 0.0 },
                             { -w * iu, 0.0, -iu, -b * iu }, { 0.0, 0.0, iv, -iv } };
    const double c[4] = { s0 * iu, 0.0, s0 * iu, 0.0 };
    double pm[4][4], qm[4][4], t[4][4];
    int i, j, k, n;
    /* Horner: P = I + Z (I + Z/2 (I + Z/3 (I + Z/4))), Q = I + Z/2 (I + Z/3 (I + Z/4)) */
    for (i = 0; i < 4; i++) {
        for (j = 0; j < 4; j++) {
            pm[i][j] = (i == j) ? 1.0 : 0.0;
        }
    }
    for (n = 4; n >= 1; n--) {
        for (i = 0; i < 4; i++) {
            for (j = 0; j < 4; j++) {
                double acc = 0.0;
                for (k = 0; k < 4; k++) {
                    acc += h * a[i][k] * pm[k][j];
                }
                t[i][j] = ((i == j) ? 1.0 : 0.0) + acc / (double)n;
            }
        }
        memcpy(pm, t, sizeof t);
        if (n == 2) {
            memcpy(qm, t, sizeof t);  /* I + Z/2 (I + Z/3 (I + Z/4)) */
        }
    }
    for (i = 0; i < 4; i++) {
        double o = 0.0;
        for (j = 0; j < 4; j++) {
            ln->m[i][j] = (float)pm[i][j];
            o += qm[i][j] * c[j];
        }
        ln->off[i] = (float)(h * o);
    }
}

/* FIT_CHUNK matrix steps of every lane (independent 4x4 float mat-vecs). */
static void integrate_chunk_matrix(lane_t *ln)
{
    int n, l;
    for (n = 0; n < FIT_CHUNK; n++) {
#pragma GCC unroll 8
        for (l = 0; l < FIT_LANES; l++) {
            const float x0 = ln[l].s.u1, x1 = ln[l].s.v1, x2 = ln[l].s.u2, x3 = ln[l].s.v2;
            const float (*m)[4] = ln[l].m;
            ln[l].s.u1 = m[0][0] * x0 + m[0][1] * x1 + m[0][2] * x2 + m[0][3] * x3 + ln[l].off[0];
            ln[l].s.v1 = m[1][0] * x0 + m[1][1] * x1 + m[1][2] * x2 + m[1][3] * x3 + ln[l].off[1];
            ln[l].s.u2 = m[2][0] * x0 + m[2][1] * x1 + m[2][2] * x2 + m[2][3] * x3 + ln[l].off[2];
            ln[l].s.v2 = m[3][0] * x0 + m[3][1] * x1 + m[3][2] * x2 + m[3][3] * x3 + ln[l].off[3];
            ln[l].y[ln[l].k + n + 1] = ln[l].s.u2 - ln[l].s.u1;
        }
    }
    for (l = 0; l < FIT_LANES; l++) {
        ln[l].k += FIT_CHUNK;
    }
}

/* Updates lane l after a chunk; true when its result is final. */
static bool lane_update(lane_t *ln, const pulse_options_t *opt)
{
    pulse_result_t *r = ln->r;
    const int last = (ln->k < FIT_PULSE_STEPS) ? ln->k : FIT_PULSE_STEPS;
    int k;

    if (!ln->max_known) {
        for (k = ln->scanned + 1; k <= last; k++) {
            const double a = fabs((double)ln->y[k]);
            if (!isfinite(a)) {
                fail(r, FIT_NONFINITE, -10.0);  /* NaN/Inf anywhere in 5 s: -10 */
                return true;
            }
            if (a > r->peak) {
                r->peak = a;
                r->peak_step = k;
            }
        }
        ln->scanned = last;
        if (last == FIT_PULSE_STEPS) {
            ln->max_known = true;
        } else if (!opt->full_horizon && ln->bd.ok) {
            const double u = future_bound(&ln->bd, &ln->s);
            if (u >= 0.0 && u < r->peak) {
                ln->max_known = true;  /* the 5 s max is the running max, all finite */
            }
        }
        if (!ln->max_known) {
            return false;
        }
        if (r->peak < 0.01) {
            fail(r, FIT_PEAK_LOW, -5.0);
            return true;
        }
        if (r->peak > 100.0) {
            fail(r, FIT_PEAK_HIGH, -2.0);
            return true;
        }
    }
    pass2_run(&ln->q, ln->y, last, r);
    if (ln->q.stopped || last == FIT_PULSE_STEPS) {
        pass2_finish(&ln->q, r);
        return true;
    }
    return false;
}

static void lane_start(lane_t *ln, const cpg_params_t *p, pulse_result_t *r,
                       const pulse_options_t *opt)
{
    ln->p = p;
    ln->r = r;
    ln->k = 0;
    ln->scanned = 0;
    ln->active = true;
    ln->max_known = false;
    cpg_init_free_pulse(&ln->s);
    ln->y[0] = cpg_output(p, &ln->s);
    r->peak = fabs((double)ln->y[0]);  /* t = 0 is a sample of step 2 */
    r->peak_step = 0;
    if (!isfinite(r->peak)) {
        r->peak = 0.0;
    }
    bound_init(p, &ln->bd);
    pass2_init(&ln->q, opt);
    if (opt->matrix_step && !p->rectified) {
        matrix_init(p, ln);
    }
}

void fit_pulse_batch(const cpg_params_t *p, int n, const pulse_options_t *opt,
                     pulse_result_t *r)
{
    lane_t ln[FIT_LANES];
    int next = 0, active = 0, l;
    bool mat = opt->matrix_step;  /* the matrix is the linear unit's: all must be linear */

    for (l = 0; l < n && mat; l++) {
        mat = !p[l].rectified;
    }

    /* Fills a free lane with the next integrable vector; the others are scored at once. */
#define REFILL(L)                                                                    \
    do {                                                                             \
        ln[L].active = false;                                                        \
        while (next < n) {                                                           \
            result_reset(&r[next]);                                                  \
            if (params_integrable(&p[next], &r[next])) {                             \
                lane_start(&ln[L], &p[next], &r[next], opt);                         \
                next++;                                                              \
                break;                                                               \
            }                                                                        \
            next++;                                                                  \
        }                                                                            \
    } while (0)

    for (l = 0; l < FIT_LANES; l++) {
        REFILL(l);
        active += ln[l].active ? 1 : 0;
    }
    if (active == 0) {
        return;
    }
    /* idle lanes integrate a copy of an active one (results ignored) */
    for (l = 0; l < FIT_LANES; l++) {
        if (!ln[l].active) {
            int a = 0;
            while (!ln[a].active) { a++; }
            ln[l].p = ln[a].p;
            ln[l].r = NULL;
            ln[l].k = 0;
            cpg_init_free_pulse(&ln[l].s);
        }
    }
    if (mat) {
        for (l = 0; l < FIT_LANES; l++) {
            if (!ln[l].active) {
                matrix_init(ln[l].p, &ln[l]);  /* idle lanes copy an active vector */
            }
        }
    }
    while (active > 0) {
        if (mat) {
            integrate_chunk_matrix(ln);
        } else {
            integrate_chunk(ln);
        }
        for (l = 0; l < FIT_LANES; l++) {
            if (!ln[l].active) {
                if (ln[l].k >= FIT_PULSE_STEPS) {  /* keep the idle lane in its buffer */
                    ln[l].k = 0;
                }
                continue;
            }
            ln[l].r->steps = ln[l].k;
            if (lane_update(&ln[l], opt)) {
                const cpg_params_t *keep = ln[l].p;
                REFILL(l);
                if (!ln[l].active) {
                    active--;
                    ln[l].p = keep;
                    ln[l].r = NULL;
                    ln[l].k = 0;
                }
            }
        }
    }
#undef REFILL
}

void fit_pulse(const cpg_params_t *p, const pulse_options_t *opt, pulse_result_t *r)
{
    fit_pulse_batch(p, 1, opt, r);
}
