/* Contact-force estimator; see estimator.h and docs/controller.md §3. */
#include "estimator.h"

#include <math.h>

/* docs/sources.md §4.2 (ALD-FSR), foot (AnkleRoll) frame, mm -> m; z = -45.11 mm. */
#define EST_FSR_Z_M (-0.04511f)
static const float est_fsr_xy_mm[NAO_FSR_COUNT][2] = {
    { 70.25f, 29.90f }, { 70.25f, -23.10f }, { -30.25f, 29.90f }, { -29.65f, -19.10f },
    { 70.25f, 23.10f }, { 70.25f, -29.90f }, { -30.25f, 19.10f }, { -29.65f, -29.90f },
};

void est_params_default(est_params_t *p)
{
    int i;
    p->mass_kg = 5.30539f;
    p->g_m_s2 = 9.81f;
    p->h_m = 0.230f;
    p->h_com_m = 0.2628f;
    p->dz_r_m = 0.080f;
    p->dz_min_ratio = 0.1f;
    p->dz_max_ratio = 1.0f;
    p->dz_gravity_comp = false;
    p->dz_subtract = false;
    p->feed_limit_n = 1.0f; /* R1: a saturated 0.5 s feed peaks at y = 1.96 (39 mm, 0.171 rad) */
    p->zmp_tau_s = 0.02f;
    p->min_force_n = 5.0f;
    p->detect_s = 0.1f;
    for (i = 0; i < NAO_FSR_COUNT; i++) {
        p->fsr_pos_m[i][0] = 0.001f * est_fsr_xy_mm[i][0];
        p->fsr_pos_m[i][1] = 0.001f * est_fsr_xy_mm[i][1];
        p->fsr_pos_m[i][2] = EST_FSR_Z_M;
    }
    p->sole_front_m = 0.1025f;
    p->sole_back_m = 0.0575f;
    p->sole_outer_m = 0.0525f;
    p->sole_inner_m = 0.0375f;
}

static bool pos_finite(float x) { return isfinite(x) && x > 0.0f; }

bool est_params_valid(const est_params_t *p, float dt_s)
{
    int i;
    int k;
    if (!pos_finite(p->mass_kg) || !pos_finite(p->g_m_s2) || !pos_finite(p->h_m) ||
        !pos_finite(p->h_com_m) || !pos_finite(p->dz_r_m) || !pos_finite(dt_s)) {
        return false;
    }
    if (!isfinite(p->dz_min_ratio) || !isfinite(p->dz_max_ratio) || p->dz_min_ratio < 0.0f ||
        p->dz_max_ratio < p->dz_min_ratio) {
        return false;
    }
    if (!isfinite(p->feed_limit_n) || p->feed_limit_n < 0.0f || !isfinite(p->zmp_tau_s) ||
        p->zmp_tau_s < 0.0f || !isfinite(p->min_force_n) || p->min_force_n <= 0.0f ||
        !isfinite(p->detect_s) || p->detect_s < 0.0f || p->detect_s > 10.0f) {
        return false;
    }
    for (i = 0; i < NAO_FSR_COUNT; i++) {
        for (k = 0; k < 3; k++) {
            if (!isfinite(p->fsr_pos_m[i][k]) || fabsf(p->fsr_pos_m[i][k]) > 0.5f) {
                return false;
            }
        }
    }
    if (!pos_finite(p->sole_front_m) || !pos_finite(p->sole_back_m) ||
        !pos_finite(p->sole_outer_m) || !pos_finite(p->sole_inner_m) ||
        p->sole_front_m > 0.5f || p->sole_back_m > 0.5f || p->sole_outer_m > 0.5f ||
        p->sole_inner_m > 0.5f) {
        return false;
    }
    return true;
}

void est_init(const est_params_t *p, float dt_s, est_state_t *s)
{
    int a;
    s->zmp.valid = false;
    for (a = 0; a < CTL_AXES; a++) {
        s->zmp.m[a] = 0.0f;
        s->detect.seen_ticks[a] = 0u;
        s->detect.seen_sign[a] = 0;
        s->pog.prev_m[a] = 0.0f;
        s->pog.rate_m_s[a] = 0.0f;
    }
    s->pog.prev_valid = false;
    s->inv_dt = 1.0f / dt_s;
    /* detect_s <= 10 s (validated), so this fits easily. */
    s->detect_ticks = (uint32_t)(p->detect_s / dt_s + 0.5f);
    s->lpf_alpha = dt_s / (p->zmp_tau_s + dt_s);
}

float est_dead_zone_m(const est_params_t *p, float a_m_s2)
{
    float ratio = fabsf(a_m_s2) * p->h_com_m / (p->g_m_s2 * p->dz_r_m);
    if (!(ratio >= p->dz_min_ratio)) { /* also catches NaN */
        ratio = p->dz_min_ratio;
    }
    if (ratio > p->dz_max_ratio) {
        ratio = p->dz_max_ratio;
    }
    return p->dz_r_m * ratio;
}

float est_contact_force_n(const est_params_t *p, float deviation_m, float dead_zone_m)
{
    float dev = deviation_m;
    float fc;
    if (!(fabsf(dev) > dead_zone_m)) {
        return 0.0f;
    }
    if (p->dz_subtract) {
        dev = (dev > 0.0f) ? dev - dead_zone_m : dev + dead_zone_m;
    }
    fc = p->mass_kg * p->g_m_s2 * dev / p->h_m;
    if (fc > p->feed_limit_n) {
        fc = p->feed_limit_n;
    } else if (fc < -p->feed_limit_n) {
        fc = -p->feed_limit_n;
    }
    return fc;
}


/* A rotation matrix as one value (so it passes as const wherever it is read). */
typedef struct {
    float r[3][3];
} est_rot_t;

/* Torso-to-ground rotation (yaw removed): r = Ry(pitch) Rx(roll). */
static void ground_rotation(float roll_rad, float pitch_rad, est_rot_t *g)
{
    /* kin's own sin/cos: no libm on the tick path (libm's cosf argument reduction was the
     * deepest stack frame of ctl_step) and the same bits on host and target. */
    float cr, sr, cp, sp;
    kin_sincos(roll_rad, &sr, &cr);
    kin_sincos(pitch_rad, &sp, &cp);
    /* Ry(p) * Rx(r) */
    g->r[0][0] = cp;  g->r[0][1] = sp * sr; g->r[0][2] = sp * cr;
    g->r[1][0] = 0.0f; g->r[1][1] = cr;     g->r[1][2] = -sr;
    g->r[2][0] = -sp; g->r[2][1] = cp * sr; g->r[2][2] = cp * cr;
}

void est_ground_rotation(float roll_rad, float pitch_rad, float r[3][3])
{
    est_rot_t g;
    int i;
    int k;
    ground_rotation(roll_rad, pitch_rad, &g);
    for (i = 0; i < 3; i++) {
        for (k = 0; k < 3; k++) {
            r[i][k] = g.r[i][k];
        }
    }
}

static void rot_apply(const est_rot_t *rot, const float v[3], float out[3])
{
    int i;
    for (i = 0; i < 3; i++) {
        out[i] = rot->r[i][0] * v[0] + rot->r[i][1] * v[1] + rot->r[i][2] * v[2];
    }
}

/* What this tick's feet give: the torso->ground rotation, the ground frame's origin, each
 * sole's pose (torso frame) and the force-weighted sum of the placed CoPs. */
typedef struct {
    est_rot_t rg;
    float origin_m[3];
    kin_pose_t soles[NAO_SIDE_COUNT];
    float moment[2];    /* sum of f * (x, y) of the placed sensors, ground frame */
    float fz_n;         /* total FSR force                                       */
} est_frame_t;

/* One foot's four sensors: their force and local CoP (foot frame); false without force. */
static bool foot_cop(const est_params_t *p, const ctl_sensors_t *in, int side, float *ff_n,
                     float c[3])
{
    const int f0 = side * NAO_FSR_PER_FOOT;
    float ff = 0.0f;
    int k;
    c[0] = 0.0f;
    c[1] = 0.0f;
    c[2] = 0.0f;
    for (k = 0; k < NAO_FSR_PER_FOOT; k++) {
        const float f = (in->fsr_n[f0 + k] > 0.0f) ? in->fsr_n[f0 + k] : 0.0f;
        ff += f;
        c[0] += f * p->fsr_pos_m[f0 + k][0];
        c[1] += f * p->fsr_pos_m[f0 + k][1];
        c[2] += f * p->fsr_pos_m[f0 + k][2];
    }
    *ff_n = ff;
    if (!(ff > 0.0f)) {
        return false;
    }
    for (k = 0; k < 3; k++) {
        c[k] /= ff;
    }
    return true;
}

/* The torso->ground rotation; per foot: local CoP of its four sensors, placed by FK and
 * rotated to the ground frame.
 * The map is affine, so the weighted mean of the placed CoPs equals the weighted mean of
 * the placed sensors. */
static void place_feet(const est_params_t *p, const kin_params_t *kin, const ctl_sensors_t *in,
                       est_frame_t *fr)
{
    int side;
    int k;
    ground_rotation(in->torso_angle_rad[0], in->torso_angle_rad[1], &fr->rg);
    for (k = 0; k < 3; k++) {
        fr->origin_m[k] = 0.0f;
    }
    fr->moment[0] = 0.0f;
    fr->moment[1] = 0.0f;
    fr->fz_n = 0.0f;
    for (side = 0; side < NAO_SIDE_COUNT; side++) {
        kin_pose_t ankle;
        float ff;
        float c[3];
        float pg[3];
        kin_leg_fk(kin, (nao_side_t)side,
                   &in->joint_rad[NAO_LEG_FIRST_JOINT((nao_side_t)side)], &ankle,
                   &fr->soles[side]);
        rot_apply(&fr->rg, fr->soles[side].p_m, pg);
        for (k = 0; k < 3; k++) {
            fr->origin_m[k] += 0.5f * pg[k];
        }
        if (foot_cop(p, in, side, &ff, c)) {
            float pt[3];
            for (k = 0; k < 3; k++) {
                pt[k] = ankle.p_m[k] + ankle.r[k][0] * c[0] + ankle.r[k][1] * c[1] +
                        ankle.r[k][2] * c[2];
            }
            rot_apply(&fr->rg, pt, pg);
            fr->moment[0] += ff * pg[0];
            fr->moment[1] += ff * pg[1];
            fr->fz_n += ff;
        }
    }
}

/* Step 1, ZMP: the CoP of both feet about the origin, first-order low-pass (held without
 * contact). */
static void zmp_filter(const est_params_t *p, est_state_t *s, const est_frame_t *fr,
                       est_out_t *out)
{
    const float lpf_alpha = s->lpf_alpha;
    est_zmp_state_t *z = &s->zmp;
    const float fz = fr->fz_n;
    out->fz_n = fz;
    out->contact = (fz >= p->min_force_n);
    if (out->contact) {
        const float zx = fr->moment[0] / fz - fr->origin_m[0];
        const float zy = fr->moment[1] / fz - fr->origin_m[1];
        if (!z->valid) {
            z->m[0] = zx;
            z->m[1] = zy;
            z->valid = true;
        } else {
            z->m[0] += lpf_alpha * (zx - z->m[0]);
            z->m[1] += lpf_alpha * (zy - z->m[1]);
        }
        out->zmp_raw_m[0] = zx;
        out->zmp_raw_m[1] = zy;
    } else {
        out->zmp_raw_m[0] = z->m[0];
        out->zmp_raw_m[1] = z->m[1];
    }
}

/* Step 2, PoG: CoM of the chosen joint vector, same rotation and origin, and its
 * low-passed finite-difference velocity. */
static void pog_track(const kin_params_t *kin, est_state_t *s,
                      const float pog_joints_rad[NAO_JOINT_COUNT], const est_frame_t *fr,
                      est_out_t *out)
{
    est_pog_state_t *g = &s->pog;
    float com_t[3];
    float com_g[3];
    int a;
    int k;
    kin_com(kin, pog_joints_rad, com_t, (float *)0);
    rot_apply(&fr->rg, com_t, com_g);
    for (k = 0; k < 3; k++) {
        out->com_m[k] = com_g[k] - fr->origin_m[k];
    }
    for (a = 0; a < CTL_AXES; a++) {
        if (g->prev_valid) {
            const float v = (out->com_m[a] - g->prev_m[a]) * s->inv_dt;
            g->rate_m_s[a] += s->lpf_alpha * (v - g->rate_m_s[a]);
        }
        g->prev_m[a] = out->com_m[a];
        out->pog_rate_m_s[a] = g->rate_m_s[a];
    }
    g->prev_valid = true;
}

/* R14: each sole's outline (4 corners of its sole frame), ground frame. */
static void sole_outlines(const est_params_t *p, const est_frame_t *fr, est_out_t *out)
{
    int side;
    int a;
    int k;
    for (side = 0; side < NAO_SIDE_COUNT; side++) {
        const kin_pose_t *sole = &fr->soles[side];
        const float ys = (side == (int)NAO_SIDE_LEFT) ? 1.0f : -1.0f;
        const float cx[4] = { p->sole_front_m, p->sole_front_m, -p->sole_back_m, -p->sole_back_m };
        const float cy[4] = { ys * p->sole_outer_m, -ys * p->sole_inner_m, ys * p->sole_outer_m,
                              -ys * p->sole_inner_m };
        for (k = 0; k < 4; k++) {
            float ct[3];
            float cg[3];
            int i;
            for (i = 0; i < 3; i++) {
                ct[i] = sole->p_m[i] + sole->r[i][0] * cx[k] + sole->r[i][1] * cy[k];
            }
            rot_apply(&fr->rg, ct, cg);
            for (a = 0; a < CTL_AXES; a++) {
                const float v = cg[a] - fr->origin_m[a];
                if (k == 0 || v < out->sole_lo_m[side][a]) {
                    out->sole_lo_m[side][a] = v;
                }
                if (k == 0 || v > out->sole_hi_m[side][a]) {
                    out->sole_hi_m[side][a] = v;
                }
            }
        }
    }
}

/* Step 3, dead zone (eq. 14) from the accelerometer per axis: the raw reading (paper) or
 * with gravity removed. */
static void dead_zones(const est_params_t *p, const ctl_sensors_t *in, const est_frame_t *fr,
                       est_out_t *out)
{
    float acc[CTL_AXES];
    int a;
    acc[0] = in->acc_m_s2[0];
    acc[1] = in->acc_m_s2[1];
    if (p->dz_gravity_comp) {
        /* specific force at rest = R^T (0, 0, g): row 2 of R as a torso vector */
        acc[0] -= p->g_m_s2 * fr->rg.r[2][0];
        acc[1] -= p->g_m_s2 * fr->rg.r[2][1];
    }
    for (a = 0; a < CTL_AXES; a++) {
        out->dead_zone_m[a] = est_dead_zone_m(p, acc[a]);
    }
}

/* Step 4, contact force (eq. 13) per axis, from the filtered ZMP and the PoG. */
static void contact_forces(const est_params_t *p, const est_zmp_state_t *z, est_out_t *out)
{
    int a;
    for (a = 0; a < CTL_AXES; a++) {
        float fc = 0.0f, fc_raw = 0.0f;
        out->zmp_m[a] = z->m[a];
        out->pog_m[a] = out->com_m[a];
        if (out->contact && z->valid) {
            fc = est_contact_force_n(p, z->m[a] - out->pog_m[a], out->dead_zone_m[a]);
            fc_raw = p->mass_kg * p->g_m_s2 * (z->m[a] - out->pog_m[a]) / p->h_m;
        }
        out->force_raw_n[a] = fc_raw;
        out->force_n[a] = fc;
    }
}

/* Step 5, detection (R4): the force must stay non-zero with one sign for more than
 * detect_ticks. */
static void detect(uint32_t detect_ticks, est_detect_state_t *d, est_out_t *out)
{
    int a;
    for (a = 0; a < CTL_AXES; a++) {
        const float fc = out->force_n[a];
        const int8_t sign = (fc > 0.0f) ? (int8_t)1 : ((fc < 0.0f) ? (int8_t)-1 : (int8_t)0);
        if (sign == 0) {
            d->seen_ticks[a] = 0u;
        } else if (sign == d->seen_sign[a]) {
            if (d->seen_ticks[a] < UINT32_MAX) {
                d->seen_ticks[a]++;
            }
        } else {
            d->seen_ticks[a] = 1u;
        }
        d->seen_sign[a] = sign;
        /* first seen at tick k0 (count 1): detected at k0 + detect_ticks, i.e. once the
         * force has lasted detect_s */
        out->detected[a] = (d->seen_ticks[a] > detect_ticks);
    }
}

/* The tick: the steps of estimator.h in order, each with its own state. */
void est_step(const est_params_t *p, const kin_params_t *kin, est_state_t *s,
              const ctl_sensors_t *in, const float pog_joints_rad[NAO_JOINT_COUNT],
              est_out_t *out)
{
    est_frame_t fr;
    place_feet(p, kin, in, &fr);
    zmp_filter(p, s, &fr, out);
    pog_track(kin, s, pog_joints_rad, &fr, out);
    sole_outlines(p, &fr, out);
    dead_zones(p, in, &fr, out);
    contact_forces(p, &s->zmp, out);
    detect(s->detect_ticks, &s->detect, out);
}
