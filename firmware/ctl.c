/* The controller tick (100 Hz by default, CTL_TICK_US); see ctl.h and docs/controller.md. */
#include "ctl.h"

#include <math.h>
#include <stddef.h>

#include "cpg_params_tick.h"
#include "ctl_gains.h"

#if CPG_PARAMS_DT_US != CTL_TICK_US
#error "cpg_params.h was designed for another step than the controller tick CTL_TICK_US"
#endif

/* Free-pulse peak horizon: 5 s, as in the pulse fitness (docs/sources.md §9.2), in ticks
 * (500 at 10 ms, 417 at 12 ms: the host tools' FIT_PULSE_STEPS). */
#define CTL_PEAK_STEPS ((5000000u + CTL_TICK_US / 2u) / CTL_TICK_US)

/* ------------------------------------------------------------------ parameters */

/* The gains a tuning study chose (ctl_gains.h, written by sil-tune --emit: docs/tune.md),
 * applied over the hand-set defaults by name; the list ends with a NULL name. */
typedef struct {
    const char *name;
    float value;
} ctl_gain_t;

static const ctl_gain_t ctl_gains[] = CTL_GAINS;

#define CTL_GAIN_SLOTS ((unsigned)(sizeof ctl_gains / sizeof ctl_gains[0]))

void ctl_params_default(ctl_params_t *p)
{
    const cpg_params_t designed = CPG_PARAMS_DESIGNED;
    int j;
    unsigned g;
    est_params_default(&p->est);
    mod_params_default(&p->mod);
    seq_params_default(&p->seq);
    p->safe.fsr_min_n = 0.0f;
    p->safe.fsr_max_n = 500.0f;
    p->safe.acc_max_m_s2 = 20.0f * 9.81f;
    p->safe.gyro_max_rad_s = 20.0f;
    p->safe.joint_margin_rad = 0.2f;
    p->safe.angle_max_rad = 3.14159265f;
    p->pog_commanded = false;
    p->cpg_enabled = true;
    admit_params_default(&p->admit);
    p->cpg = designed;
    kin_params_default(&p->kin);
    for (j = 0; j < NAO_JOINT_COUNT; j++) {
        p->stance_rad[j] = 0.0f;
    }
    /* docs/sources.md §8 (HULKs READY_POSE arms), head level */
    p->stance_rad[NAO_L_SHOULDER_PITCH] = 1.57f;
    p->stance_rad[NAO_R_SHOULDER_PITCH] = 1.57f;
    p->stance_rad[NAO_L_SHOULDER_ROLL] = 0.1f;
    p->stance_rad[NAO_R_SHOULDER_ROLL] = -0.1f;
    p->stance_rad[NAO_L_ELBOW_YAW] = -1.57f;
    p->stance_rad[NAO_R_ELBOW_YAW] = 1.57f;
    for (g = 0u; g < CTL_GAIN_SLOTS; g++) {
        if (ctl_gains[g].name == (const char *)0) {
            break;
        }
        (void)ctl_params_set(p, ctl_gains[g].name, ctl_gains[g].value);
    }
}

typedef enum { PK_F32 = 0, PK_BOOL, PK_U8 } ctl_param_kind_t;

typedef struct {
    const char *name;
    uint8_t kind;
    size_t offset;
} ctl_param_entry_t;

#define PF(n, m) { n, (uint8_t)PK_F32, offsetof(ctl_params_t, m) }
#define PB(n, m) { n, (uint8_t)PK_BOOL, offsetof(ctl_params_t, m) }
#define PU(n, m) { n, (uint8_t)PK_U8, offsetof(ctl_params_t, m) }

static const ctl_param_entry_t ctl_param_table[] = {
    PB("cpg.enabled", cpg_enabled),
    PF("cpg.tu_s", cpg.tu_s),
    PF("cpg.tv_s", cpg.tv_s),
    PF("cpg.s0", cpg.s0),
    PF("cpg.b", cpg.b),
    PF("cpg.wfe", cpg.wfe),
    PB("cpg.rectified", cpg.rectified),
    PF("cpg.kx_m", mod.kx_m),
    PF("cpg.ky_m", mod.ky_m),
    PF("cpg.kp_rad", mod.kp_rad),
    PF("cpg.kr_rad", mod.kr_rad),
    PF("est.mass_kg", est.mass_kg),
    PF("est.g_m_s2", est.g_m_s2),
    PF("est.h_m", est.h_m),
    PF("est.h_com_m", est.h_com_m),
    PF("est.dz_r_m", est.dz_r_m),
    PF("est.dz_min_ratio", est.dz_min_ratio),
    PF("est.dz_max_ratio", est.dz_max_ratio),
    PB("est.dz_gravity_comp", est.dz_gravity_comp),
    PB("est.dz_subtract", est.dz_subtract),
    PF("est.feed_limit_n", est.feed_limit_n),
    PF("est.zmp_tau_s", est.zmp_tau_s),
    PF("est.min_force_n", est.min_force_n),
    PF("est.detect_s", est.detect_s),
    PB("est.pog_commanded", pog_commanded),
    PF("ctl.admit_swing_max_n", admit.swing_max_n),
    PF("ctl.guard_margin_m", admit.guard_margin_m),
    PB("ctl.guard_capture", admit.guard_capture),
    PB("ctl.feed_until_gone", admit.feed_until_gone),
    PU("mod.feed_mode", mod.feed_mode),
    PF("mod.feed_window_s", mod.feed_window_s),
    PF("mod.kick_ref_n", mod.kick_ref_n),
    PF("mod.flat_window_s", mod.flat_window_s),
    PF("mod.flat_abs", mod.flat_abs),
    PF("mod.flat_range", mod.flat_range),
    PF("mod.return_s", mod.return_s),
    PF("mod.max_pulse_s", mod.max_pulse_s),
    PB("mod.rearm", mod.rearm),
    PF("seq.start_height_m", seq.start_height_m),
    PF("seq.stand_height_m", seq.stand_height_m),
    PF("seq.stand_s", seq.stand_s),
    PF("seq.sole_x_m", seq.sole_x_m),
    PF("seq.sole_y_m", seq.sole_y_m),
    PF("seq.shift_y_m", seq.shift_y_m),
    PF("seq.shift_s", seq.shift_s),
    PF("seq.lift_m", seq.lift_m),
    PF("seq.lift_s", seq.lift_s),
    PF("seq.settle_s", seq.settle_s),
    PF("seq.start_speed_rad_s", seq.start_speed_rad_s),
    PB("seq.linear_ramps", seq.linear_ramps),
    PF("safe.fsr_min_n", safe.fsr_min_n),
    PF("safe.fsr_max_n", safe.fsr_max_n),
    PF("safe.acc_max_m_s2", safe.acc_max_m_s2),
    PF("safe.gyro_max_rad_s", safe.gyro_max_rad_s),
    PF("safe.joint_margin_rad", safe.joint_margin_rad),
    PF("safe.angle_max_rad", safe.angle_max_rad),
};

#define CTL_PARAM_COUNT ((unsigned)(sizeof ctl_param_table / sizeof ctl_param_table[0]))
/* Longest accepted parameter name (bounds the hand-written compare). */
#define CTL_PARAM_NAME_MAX 64u

unsigned ctl_param_count(void)
{
    return CTL_PARAM_COUNT;
}

const char *ctl_param_name(unsigned i)
{
    return (i < CTL_PARAM_COUNT) ? ctl_param_table[i].name : (const char *)0;
}

static bool name_equal(const char *a, const char *b)
{
    unsigned i;
    for (i = 0; i < CTL_PARAM_NAME_MAX; i++) {
        if (a[i] != b[i]) {
            return false;
        }
        if (a[i] == '\0') {
            return true;
        }
    }
    return false;
}

static const ctl_param_entry_t *param_find(const char *name)
{
    unsigned i;
    if (name == (const char *)0) {
        return (const ctl_param_entry_t *)0;
    }
    for (i = 0; i < CTL_PARAM_COUNT; i++) {
        if (name_equal(ctl_param_table[i].name, name)) {
            return &ctl_param_table[i];
        }
    }
    return (const ctl_param_entry_t *)0;
}

int ctl_params_set(ctl_params_t *p, const char *name, float value)
{
    const ctl_param_entry_t *e = param_find(name);
    unsigned char *base = (unsigned char *)p;
    if (e == (const ctl_param_entry_t *)0) {
        return -1;
    }
    if (!isfinite(value)) {
        return -2;
    }
    if (e->kind == (uint8_t)PK_F32) {
        *(float *)(void *)(base + e->offset) = value;
    } else if (e->kind == (uint8_t)PK_BOOL) {
        *(bool *)(void *)(base + e->offset) = (value != 0.0f);
    } else {
        const float r = floorf(value + 0.5f);
        if (r < 0.0f || r > 255.0f) {
            return -2;
        }
        *(uint8_t *)(void *)(base + e->offset) = (uint8_t)r;
    }
    return 0;
}

int ctl_params_get(const ctl_params_t *p, const char *name, float *value)
{
    const ctl_param_entry_t *e = param_find(name);
    const unsigned char *base = (const unsigned char *)p;
    if (e == (const ctl_param_entry_t *)0) {
        return -1;
    }
    if (e->kind == (uint8_t)PK_F32) {
        *value = *(const float *)(const void *)(base + e->offset);
    } else if (e->kind == (uint8_t)PK_BOOL) {
        *value = *(const bool *)(const void *)(base + e->offset) ? 1.0f : 0.0f;
    } else {
        *value = (float)*(const uint8_t *)(const void *)(base + e->offset);
    }
    return 0;
}

/* ------------------------------------------------------------------ validation */

/* kin's own validation, plus the strictly positive leg offsets the controller's
 * ground frame and sole placement need (kin alone accepts zero offsets). */
static bool kin_valid(const kin_params_t *k)
{
    return kin_params_valid(k) && k->hip_offset_y_m > 0.0f && k->hip_offset_z_m > 0.0f &&
           k->foot_height_m > 0.0f;
}

static bool safe_valid(const ctl_safety_t *sf)
{
    return isfinite(sf->fsr_min_n) && isfinite(sf->fsr_max_n) && sf->fsr_max_n > sf->fsr_min_n &&
           isfinite(sf->acc_max_m_s2) && sf->acc_max_m_s2 > 0.0f &&
           isfinite(sf->gyro_max_rad_s) && sf->gyro_max_rad_s > 0.0f &&
           isfinite(sf->joint_margin_rad) && sf->joint_margin_rad >= 0.0f &&
           isfinite(sf->angle_max_rad) && sf->angle_max_rad > 0.0f;
}

/* ------------------------------------------------------------------ posture */

/* Stance head/arm targets, legs from the modulator; R HipYawPitch = L HipYawPitch. */
static uint32_t build_posture(const ctl_params_t *p, const seq_out_t *so, const float y[CTL_AXES],
                              float q[NAO_JOINT_COUNT], float shift_m[CTL_AXES],
                              float hip_off[CTL_AXES])
{
    int j;
    for (j = 0; j < NAO_JOINT_COUNT; j++) {
        q[j] = p->stance_rad[j];
    }
    return mod_posture(&p->mod, &p->kin, so->sole, so->support, y, q, shift_m, hip_off);
}

/* Final guard: non-finite -> held value (or 0), then the joint limits. */
static void finalize(const ctl_params_t *p, const float hold[NAO_JOINT_COUNT],
                     float q[NAO_JOINT_COUNT])
{
    int j;
    for (j = 0; j < NAO_JOINT_COUNT; j++) {
        if (!isfinite(q[j])) {
            q[j] = isfinite(hold[j]) ? hold[j] : 0.0f;
        }
    }
    (void)kin_clamp_joints(&p->kin, q);
    /* One motor drives both HipYawPitch joints, whose limits kin_params_t lets differ: the
     * right one follows the left, within its own limits (every other joint is already
     * finite and within its limits, so this equals clamping all of them again). */
    q[NAO_R_HIP_YAW_PITCH] = q[NAO_L_HIP_YAW_PITCH];
    if (q[NAO_R_HIP_YAW_PITCH] < p->kin.q_min_rad[NAO_R_HIP_YAW_PITCH]) {
        q[NAO_R_HIP_YAW_PITCH] = p->kin.q_min_rad[NAO_R_HIP_YAW_PITCH];
    } else if (q[NAO_R_HIP_YAW_PITCH] > p->kin.q_max_rad[NAO_R_HIP_YAW_PITCH]) {
        q[NAO_R_HIP_YAW_PITCH] = p->kin.q_max_rad[NAO_R_HIP_YAW_PITCH];
    }
}

ctl_status_t ctl_init(const ctl_params_t *p, ctl_state_t *s)
{
    seq_out_t so;
    const float y0[CTL_AXES] = { 0.0f, 0.0f };
    float shift[CTL_AXES];
    float off[CTL_AXES];
    int j;
    int a;

    if (!est_params_valid(&p->est, CTL_TICK_S) || !mod_params_valid(&p->mod, CTL_TICK_S) ||
        !seq_params_valid(&p->seq, CTL_TICK_S) || !safe_valid(&p->safe) ||
        !cpg_params_valid(&p->cpg) || !kin_valid(&p->kin) ||
        !admit_params_valid(&p->admit)) {
        return CTL_ERR_PARAMS;
    }
    for (j = 0; j < NAO_JOINT_COUNT; j++) {
        if (!isfinite(p->stance_rad[j])) {
            return CTL_ERR_PARAMS;
        }
    }
    s->free_pulse_peak = cpg_free_pulse_peak(&p->cpg, CTL_TICK_S, CTL_PEAK_STEPS);
    if (!isfinite(s->free_pulse_peak) || !(s->free_pulse_peak > 1e-6f)) {
        return CTL_ERR_PARAMS;
    }
    est_init(&p->est, CTL_TICK_S, &s->est);
    mod_init(&p->mod, &p->cpg, s->free_pulse_peak, CTL_TICK_S, &s->mod);
    seq_init(&p->seq, CTL_TICK_S, &s->seq);
    /* the stand-up's start posture, from which the safe start measures its offset
       (computed here, off the tick's stack) */
    seq_start_targets(&p->seq, &p->kin, &so);
    (void)build_posture(p, &so, y0, s->seq.start_offset_rad, shift, off);
    finalize(p, s->seq.start_offset_rad, s->seq.start_offset_rad);
    s->have_seq = false;
    s->last_seq = 0u;
    s->request = (uint8_t)CTL_MODE_DOUBLE;
    s->ticks = 0u;
    admit_init(&p->admit, CTL_TICK_S, &s->admit);

    /* Safe posture before any good frame: the neutral stance. */
    seq_stance(&p->seq, &p->kin, &so);
    for (j = 0; j < NAO_JOINT_COUNT; j++) {
        s->hold_rad[j] = 0.0f;
    }
    (void)build_posture(p, &so, y0, s->hold_rad, shift, off);
    finalize(p, s->hold_rad, s->hold_rad);

    /* Telemetry before the first tick: zeros, stance support. */
    for (a = 0; a < CTL_AXES; a++) {
        s->tel.zmp_m[a] = 0.0f;
        s->tel.pog_m[a] = 0.0f;
        s->tel.dead_zone_m[a] = est_dead_zone_m(&p->est, 0.0f);
        s->tel.contact_force_raw_n[a] = 0.0f;
        s->tel.contact_force_n[a] = 0.0f;
        s->tel.feed[a] = 0.0f;
        s->tel.cpg_state[a][0] = s->mod.cpg[a].u1;
        s->tel.cpg_state[a][1] = s->mod.cpg[a].v1;
        s->tel.cpg_state[a][2] = s->mod.cpg[a].u2;
        s->tel.cpg_state[a][3] = s->mod.cpg[a].v2;
        s->tel.cpg_out[a] = 0.0f;
        s->tel.pelvis_shift_m[a] = 0.0f;
        s->tel.hip_offset_rad[a] = 0.0f;
        s->tel.pulse_phase[a] = (uint8_t)MOD_REST;
    }
    s->tel.com_m[0] = 0.0f;
    s->tel.com_m[1] = 0.0f;
    s->tel.com_m[2] = 0.0f;
    s->tel.posture_phase = s->seq.phase;
    s->tel.support = (uint8_t)CTL_MODE_DOUBLE;
    return CTL_OK;
}

/* ------------------------------------------------------------------ sensor checks */

static bool all_finite(const float *v, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        if (!isfinite(v[i])) {
            return false;
        }
    }
    return true;
}

/* The measured joints are finite and within the limits (plus the margin). */
static bool joints_plausible(const ctl_params_t *p, const ctl_sensors_t *in)
{
    int i;
    if (!all_finite(in->joint_rad, NAO_JOINT_COUNT)) {
        return false;
    }
    for (i = 0; i < NAO_JOINT_COUNT; i++) {
        if (in->joint_rad[i] < p->kin.q_min_rad[i] - p->safe.joint_margin_rad ||
            in->joint_rad[i] > p->kin.q_max_rad[i] + p->safe.joint_margin_rad) {
            return false;
        }
    }
    return true;
}

/* Where the robot is, as a command: the measured joints within the limits, R HipYawPitch =
 * L HipYawPitch (one motor). */
static void measured_posture(const ctl_params_t *p, const ctl_sensors_t *in,
                             float q[NAO_JOINT_COUNT])
{
    int j;
    for (j = 0; j < NAO_JOINT_COUNT; j++) {
        q[j] = in->joint_rad[j];
    }
    (void)kin_clamp_joints(&p->kin, q);
    q[NAO_R_HIP_YAW_PITCH] = q[NAO_L_HIP_YAW_PITCH];
}

static ctl_status_t check_frame(const ctl_params_t *p, const ctl_sensors_t *in)
{
    const ctl_safety_t *sf = &p->safe;
    int i;
    if (!all_finite(in->joint_rad, NAO_JOINT_COUNT) || !all_finite(in->fsr_n, NAO_FSR_COUNT) ||
        !all_finite(in->acc_m_s2, 3) || !all_finite(in->gyro_rad_s, 3) ||
        !all_finite(in->torso_angle_rad, 2)) {
        return CTL_ERR_SENSOR_NONFINITE;
    }
    for (i = 0; i < NAO_FSR_COUNT; i++) {
        if (in->fsr_n[i] < sf->fsr_min_n || in->fsr_n[i] > sf->fsr_max_n) {
            return CTL_ERR_SENSOR_RANGE;
        }
    }
    for (i = 0; i < 3; i++) {
        if (fabsf(in->acc_m_s2[i]) > sf->acc_max_m_s2 ||
            fabsf(in->gyro_rad_s[i]) > sf->gyro_max_rad_s) {
            return CTL_ERR_SENSOR_RANGE;
        }
    }
    for (i = 0; i < 2; i++) {
        if (fabsf(in->torso_angle_rad[i]) > sf->angle_max_rad) {
            return CTL_ERR_SENSOR_RANGE;
        }
    }
    for (i = 0; i < NAO_JOINT_COUNT; i++) {
        if (in->joint_rad[i] < p->kin.q_min_rad[i] - sf->joint_margin_rad ||
            in->joint_rad[i] > p->kin.q_max_rad[i] + sf->joint_margin_rad) {
            return CTL_ERR_SENSOR_RANGE;
        }
    }
    return CTL_OK;
}

/* ------------------------------------------------------------------ the tick */

/* Stage check frame: the sequence number (the first frame sets the base; a gap is reported
 * but the fresh frame is used; a repeat or a step back is stale data and is not used), then
 * the sensor ranges. */
static ctl_status_t check_sequence(ctl_state_t *s, const ctl_sensors_t *in)
{
    ctl_status_t status = CTL_OK;
    if (!s->have_seq) {
        s->have_seq = true;
        s->last_seq = in->seq;
    } else {
        const int32_t d = (int32_t)(in->seq - s->last_seq);
        if (d <= 0) {
            status = CTL_ERR_SEQ_REPEAT;
        } else {
            if (d > 1) {
                status = CTL_ERR_SEQ_SKIP;
            }
            s->last_seq = in->seq;
        }
    }
    return status;
}

static bool frame_unusable(ctl_status_t status)
{
    return status == CTL_ERR_SENSOR_NONFINITE || status == CTL_ERR_SENSOR_RANGE ||
           status == CTL_ERR_SEQ_REPEAT;
}

/* An unusable frame: hold the last command (before the start: where the robot is, not
 * the stance, if its joints are plausible). */
static ctl_status_t emit_hold(const ctl_params_t *p, ctl_state_t *s, const ctl_sensors_t *in,
                              ctl_status_t status, ctl_command_t *out, ctl_telemetry_t *tel)
{
    int j;
    if (!s->seq.started && joints_plausible(p, in)) {
        measured_posture(p, in, s->hold_rad);
    }
    for (j = 0; j < NAO_JOINT_COUNT; j++) {
        out->joint_target_rad[j] = s->hold_rad[j];
    }
    if (tel != (ctl_telemetry_t *)0) {
        *tel = s->tel;
    }
    out->status = (int32_t)status;
    return status;
}

/* The mode request to serve: an unknown one is reported and the last valid one kept. */
static uint8_t serve_request(ctl_state_t *s, const ctl_sensors_t *in, ctl_status_t *status)
{
    if (in->mode_request >= (uint8_t)CTL_MODE_COUNT) {
        if (*status == CTL_OK) {
            *status = CTL_ERR_MODE;
        }
    } else {
        s->request = in->mode_request;
    }
    return s->request;
}

/* Stage pose: stance arms/head, legs from the modulator's output (eq. 11 or 12), the safe
 * start (docs/controller.md §6: from the measured joints, at a bounded speed), every
 * target finite and within the limits; the result becomes the held posture. */
static ctl_status_t pose(const ctl_params_t *p, ctl_state_t *s, const ctl_sensors_t *in,
                         const seq_out_t *so, const float y[CTL_AXES], ctl_status_t status,
                         float q[NAO_JOINT_COUNT])
{
    const uint32_t flags = build_posture(p, so, y, q, s->tel.pelvis_shift_m,
                                         s->tel.hip_offset_rad);
    int j;
    if ((flags & KIN_UNREACHABLE) != 0u && status == CTL_OK) {
        status = CTL_ERR_IK_UNREACHABLE;
    }
    finalize(p, s->hold_rad, q);
    if (!s->seq.started) {
        /* the offset is taken from the stand-up's own start posture (straight legs, put
           in start_offset_rad by ctl_init), so that from the straight start it is 0 and
           the stand-up is the nominal one */
        measured_posture(p, in, s->hold_rad);
        seq_start_capture(&p->seq, CTL_TICK_S, &s->seq, s->hold_rad, s->seq.start_offset_rad);
    }
    if (!s->seq.start_done) {
        seq_start_shape(&p->seq, CTL_TICK_S, &s->seq, s->hold_rad, q);
        finalize(p, s->hold_rad, q);
    }
    for (j = 0; j < NAO_JOINT_COUNT; j++) {
        s->hold_rad[j] = q[j];
    }
    return status;
}

/* Stage publish: the command and the telemetry of this tick. */
static void publish(ctl_state_t *s, const est_out_t *eo, const seq_out_t *so,
                    const float y[CTL_AXES], const float q[NAO_JOINT_COUNT],
                    ctl_command_t *out, ctl_telemetry_t *tel)
{
    int a;
    int j;
    for (j = 0; j < NAO_JOINT_COUNT; j++) {
        out->joint_target_rad[j] = q[j];
    }
    if (s->ticks < UINT32_MAX) {
        s->ticks++;
    }
    for (a = 0; a < CTL_AXES; a++) {
        s->tel.zmp_m[a] = eo->zmp_m[a];
        s->tel.pog_m[a] = eo->pog_m[a];
        s->tel.dead_zone_m[a] = eo->dead_zone_m[a];
        s->tel.contact_force_raw_n[a] = eo->force_raw_n[a];
        s->tel.contact_force_n[a] = eo->force_n[a];
        s->tel.feed[a] = s->mod.feed_n[a];
        s->tel.cpg_state[a][0] = s->mod.cpg[a].u1;
        s->tel.cpg_state[a][1] = s->mod.cpg[a].v1;
        s->tel.cpg_state[a][2] = s->mod.cpg[a].u2;
        s->tel.cpg_state[a][3] = s->mod.cpg[a].v2;
        s->tel.cpg_out[a] = y[a];
        s->tel.pulse_phase[a] = s->mod.phase[a];
    }
    s->tel.com_m[0] = eo->com_m[0];
    s->tel.com_m[1] = eo->com_m[1];
    s->tel.com_m[2] = eo->com_m[2];
    s->tel.posture_phase = s->seq.phase;
    s->tel.support = so->support;
    if (tel != (ctl_telemetry_t *)0) {
        *tel = s->tel;
    }
}

/* The tick: the stages of ctl.h in order, each with its own state. */
ctl_status_t ctl_step(const ctl_params_t *p, ctl_state_t *s, const ctl_sensors_t *in,
                      ctl_command_t *out, ctl_telemetry_t *tel)
{
    ctl_status_t status;
    ctl_status_t sensor;
    est_out_t eo;
    seq_out_t so;
    float y[CTL_AXES];
    float q[NAO_JOINT_COUNT];
    uint8_t request;
    bool may_start;

    out->seq = in->seq;
    /* check frame */
    status = check_sequence(s, in);
    sensor = check_frame(p, in);
    if (sensor != CTL_OK) {
        status = sensor;
    }
    if (frame_unusable(status)) {
        return emit_hold(p, s, in, status, out, tel);
    }
    request = serve_request(s, in, &status);
    /* estimate, sequence */
    est_step(&p->est, &p->kin, &s->est, in, p->pog_commanded ? s->hold_rad : in->joint_rad,
             &eo);
    seq_step(&p->seq, &p->kin, &s->seq, request, mod_at_rest(&s->mod), &so);
    /* admit (R13, R15; R13 for a new pulse) */
    may_start = admit_step(&p->admit, &s->admit, in, so.support, so.admit, &eo,
                           p->est.dz_r_m * p->est.dz_min_ratio, &s->mod);
    /* modulate */
    mod_step(&p->mod, &p->cpg, &s->mod, eo.detected, eo.force_n, may_start, CTL_TICK_S, y);
    if (!p->cpg_enabled) {
        y[0] = 0.0f;
        y[1] = 0.0f;
    }
    /* guard (R14), pose, publish */
    admit_guard(&p->admit, &s->admit, &eo, so.support, &s->mod, p->est.g_m_s2, p->est.h_com_m,
                y);
    status = pose(p, s, in, &so, y, status, q);
    publish(s, &eo, &so, y, q, out, tel);
    out->status = (int32_t)status;
    return status;
}
