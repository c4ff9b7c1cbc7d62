/* ctl_step: parameter validation and the named-parameter table, bad sensor frames (NaN,
 * Inf, out of range) and sequence errors giving an error status and a finite held
 * posture, unknown modes, and a closed-loop double-support pulse whose pelvis shift is
 * verified by forward kinematics of the commanded joints (Kx y within 0.1 mm, soles put);
 * the CPG-off baseline commands the stance throughout. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>

#include <cmocka.h>

#include "ctl.h"
#include "ctl_gains.h"
#include "kin.h"

typedef struct {
    ctl_params_t p;
    ctl_state_t s;
    ctl_sensors_t in;
    ctl_command_t out;
    ctl_telemetry_t tel;
} fixture_t;

/* Each foot's local CoP x = t_m on its outer FSR pair, equal totals (feet flat); t_m is
 * kept inside the sensors' span (-29.65 .. 70.25 mm). */
static void set_cop_x(ctl_sensors_t *in, double t_in_m, double total_n)
{
    const double t_m = (t_in_m > 0.070) ? 0.070 : ((t_in_m < -0.0295) ? -0.0295 : t_in_m);
    const double a = (t_m * 1000.0 + 30.25) / (70.25 + 30.25);
    const double b = (t_m * 1000.0 + 29.65) / (70.25 + 29.65);
    const double h = 0.5 * total_n;
    int i;
    for (i = 0; i < NAO_FSR_COUNT; i++) {
        in->fsr_n[i] = 0.0f;
    }
    in->fsr_n[NAO_FSR_L_FL] = (float)(h * a);
    in->fsr_n[NAO_FSR_L_RL] = (float)(h * (1.0 - a));
    in->fsr_n[NAO_FSR_R_FR] = (float)(h * b);
    in->fsr_n[NAO_FSR_R_RR] = (float)(h * (1.0 - b));
}

/* All the load on the left foot with its local CoP at (cx, cy) (m, foot frame): front /
 * rear pairs split for y exactly, then front vs rear for x. */
static void set_cop_left(ctl_sensors_t *in, double cx, double cy, double total_n)
{
    const double bf = (cy * 1000.0 + 23.10) / (29.90 + 23.10); /* FL share of the front */
    const double br = (cy * 1000.0 + 19.10) / (29.90 + 19.10); /* RL share of the rear  */
    const double xr = br * -30.25 + (1.0 - br) * -29.65;
    const double a = (cx * 1000.0 - xr) / (70.25 - xr);         /* front share          */
    int i;
    for (i = 0; i < NAO_FSR_COUNT; i++) {
        in->fsr_n[i] = 0.0f;
    }
    in->fsr_n[NAO_FSR_L_FL] = (float)(total_n * a * bf);
    in->fsr_n[NAO_FSR_L_FR] = (float)(total_n * a * (1.0 - bf));
    in->fsr_n[NAO_FSR_L_RL] = (float)(total_n * (1.0 - a) * br);
    in->fsr_n[NAO_FSR_L_RR] = (float)(total_n * (1.0 - a) * (1.0 - br));
}

/* Left single support, perfect servos: the CoP under the PoG (of the last telemetry). */
static ctl_status_t step_left(fixture_t *f)
{
    kin_pose_t a, sl, sr;
    ctl_status_t st;
    double ox, oy;
    kin_leg_fk(&f->p.kin, NAO_SIDE_LEFT, &f->in.joint_rad[NAO_L_HIP_YAW_PITCH], &a, &sl);
    kin_leg_fk(&f->p.kin, NAO_SIDE_RIGHT, &f->in.joint_rad[NAO_R_HIP_YAW_PITCH], &a, &sr);
    ox = 0.5 * (sl.p_m[0] + sr.p_m[0]);
    oy = 0.5 * (sl.p_m[1] + sr.p_m[1]);
    set_cop_left(&f->in, f->tel.pog_m[0] - (sl.p_m[0] - ox), f->tel.pog_m[1] - (sl.p_m[1] - oy),
                 52.0);
    st = ctl_step(&f->p, &f->s, &f->in, &f->out, &f->tel);
    memcpy(f->in.joint_rad, f->out.joint_target_rad, sizeof f->in.joint_rad);
    f->in.seq++;
    return st;
}

/* step_left with the CoP dy_m off the PoG laterally and, if swing_n > 0, that load on
 * the lifted right foot's FSRs (a touchdown). */
static ctl_status_t step_left_off(fixture_t *f, double dy_m, float swing_n)
{
    kin_pose_t a, sl, sr;
    ctl_status_t st;
    double ox, oy;
    int i;
    kin_leg_fk(&f->p.kin, NAO_SIDE_LEFT, &f->in.joint_rad[NAO_L_HIP_YAW_PITCH], &a, &sl);
    kin_leg_fk(&f->p.kin, NAO_SIDE_RIGHT, &f->in.joint_rad[NAO_R_HIP_YAW_PITCH], &a, &sr);
    ox = 0.5 * (sl.p_m[0] + sr.p_m[0]);
    oy = 0.5 * (sl.p_m[1] + sr.p_m[1]);
    {
        /* kept inside the sensors' span (the hip-roll pulse tilts the torso frame the
         * target is computed in, so the CoP under the PoG can fall outside it) */
        double cx = f->tel.pog_m[0] - (sl.p_m[0] - ox);
        double cy = f->tel.pog_m[1] + dy_m - (sl.p_m[1] - oy);
        cx = (cx > 0.070) ? 0.070 : ((cx < -0.0295) ? -0.0295 : cx);
        cy = (cy > 0.0295) ? 0.0295 : ((cy < -0.0190) ? -0.0190 : cy);
        set_cop_left(&f->in, cx, cy, 52.0);
    }
    for (i = NAO_FSR_R_FL; i <= NAO_FSR_R_RR; i++) {
        f->in.fsr_n[i] = 0.25f * swing_n;
    }
    st = ctl_step(&f->p, &f->s, &f->in, &f->out, &f->tel);
    memcpy(f->in.joint_rad, f->out.joint_target_rad, sizeof f->in.joint_rad);
    f->in.seq++;
    return st;
}

/* The model's "straight" start: straight legs, the stance's arms and head, within limits. */
static void straight_joints(const ctl_params_t *p, float q[NAO_JOINT_COUNT])
{
    int j;
    for (j = 0; j < NAO_JOINT_COUNT; j++) {
        q[j] = p->stance_rad[j];
    }
    (void)kin_clamp_joints(&p->kin, q);
}

static void fx_init(fixture_t *f)
{
    ctl_params_default(&f->p);
    assert_int_equal(ctl_init(&f->p, &f->s), CTL_OK);
    memset(&f->in, 0, sizeof f->in);
    straight_joints(&f->p, f->in.joint_rad);
    f->in.acc_m_s2[2] = 9.81f;
    set_cop_x(&f->in, 0.0, 52.0);
    f->in.seq = 100u;
}

/* A perfect-servo frame: joints = the last command; CoP at cop_x (ground frame). */
static ctl_status_t step(fixture_t *f, double cop_x)
{
    ctl_status_t st;
    set_cop_x(&f->in, cop_x, 52.0);
    st = ctl_step(&f->p, &f->s, &f->in, &f->out, &f->tel);
    assert_int_equal(f->out.status, st);
    assert_int_equal(f->out.seq, f->in.seq);
    memcpy(f->in.joint_rad, f->out.joint_target_rad, sizeof f->in.joint_rad);
    f->in.seq++;
    return st;
}

/* A perfect-servo frame with the CoP on the PoG. */
static ctl_status_t step_cop(fixture_t *f)
{
    return step(f, f->tel.pog_m[0]);
}

static void assert_command_safe(const fixture_t *f)
{
    int j;
    for (j = 0; j < NAO_JOINT_COUNT; j++) {
        assert_true(isfinite(f->out.joint_target_rad[j]));
        assert_true(f->out.joint_target_rad[j] >= f->p.kin.q_min_rad[j]);
        assert_true(f->out.joint_target_rad[j] <= f->p.kin.q_max_rad[j]);
    }
    assert_float_equal(f->out.joint_target_rad[NAO_R_HIP_YAW_PITCH],
                       f->out.joint_target_rad[NAO_L_HIP_YAW_PITCH], 0.0);
}

static double hip_height_fk(const fixture_t *f, int side)
{
    kin_pose_t a, so;
    kin_leg_fk(&f->p.kin, (nao_side_t)side,
               &f->out.joint_target_rad[NAO_LEG_FIRST_JOINT((nao_side_t)side)], &a, &so);
    return -0.085 - so.p_m[2];
}

/* The gains of firmware/ctl_gains.h (written by sil-tune --emit): each names a parameter of
 * the table, ctl_params_default() applies it, the list ends with a NULL name, and the result
 * is a parameter set ctl_init() accepts. */
static void test_gains(void **state)
{
    static const struct {
        const char *name;
        float value;
    } gains[] = CTL_GAINS;
    static fixture_t f;
    int i;
    (void)state;
    ctl_params_default(&f.p);
    assert_int_equal(CTL_GAINS_COUNT + 1, sizeof gains / sizeof gains[0]);
    for (i = 0; i < CTL_GAINS_COUNT; i++) {
        float v = NAN;
        assert_non_null(gains[i].name);
        assert_int_equal(ctl_params_get(&f.p, gains[i].name, &v), 0);
        assert_float_equal(v, gains[i].value, 0.0);
    }
    assert_null(gains[CTL_GAINS_COUNT].name);
    assert_int_equal(ctl_init(&f.p, &f.s), CTL_OK);
}

static void test_params(void **state)
{
    static fixture_t f;
    float v;
    unsigned i, k;
    (void)state;
    ctl_params_default(&f.p);
    assert_int_equal(ctl_init(&f.p, &f.s), CTL_OK);
    assert_float_equal(f.s.free_pulse_peak, 0.0964398, 1e-6);
    /* invalid values are refused */
    f.p.cpg.tu_s = 0.0f;
    assert_int_equal(ctl_init(&f.p, &f.s), CTL_ERR_PARAMS);
    ctl_params_default(&f.p);
    f.p.est.feed_limit_n = NAN;
    assert_int_equal(ctl_init(&f.p, &f.s), CTL_ERR_PARAMS);
    ctl_params_default(&f.p);
    f.p.mod.flat_window_s = 5.0f;
    assert_int_equal(ctl_init(&f.p, &f.s), CTL_ERR_PARAMS);
    ctl_params_default(&f.p);
    f.p.kin.q_min_rad[3] = 2.0f;
    assert_int_equal(ctl_init(&f.p, &f.s), CTL_ERR_PARAMS);
    ctl_params_default(&f.p);
    f.p.cpg.s0 = 0.0f; f.p.cpg.b = 0.0f; f.p.cpg.wfe = 0.0f; /* no pulse at all */
    assert_int_equal(ctl_init(&f.p, &f.s), CTL_ERR_PARAMS);
    /* the named table */
    ctl_params_default(&f.p);
    assert_int_equal(ctl_params_set(&f.p, "cpg.kx_m", 0.012f), 0);
    assert_float_equal(f.p.mod.kx_m, 0.012, 0.0);
    assert_int_equal(ctl_params_set(&f.p, "est.feed_limit_n", 3.5f), 0);
    assert_float_equal(f.p.est.feed_limit_n, 3.5, 0.0);
    assert_int_equal(ctl_params_set(&f.p, "cpg.enabled", 0.0f), 0);
    assert_false(f.p.cpg_enabled);
    assert_int_equal(ctl_params_set(&f.p, "cpg.tu_s", 2.0f), 0);
    assert_float_equal(f.p.cpg.tu_s, 2.0, 0.0);
    assert_int_equal(ctl_params_set(&f.p, "mod.feed_mode", 1.0f), 0);
    assert_int_equal(f.p.mod.feed_mode, MOD_FEED_CONTINUOUS);
    assert_int_equal(ctl_params_set(&f.p, "mod.feed_mode", 300.0f), -2);
    assert_int_equal(ctl_params_set(&f.p, "cpg.kx", 1.0f), -1);
    assert_int_equal(ctl_params_set(&f.p, "cpg.kx_m_", 1.0f), -1);
    assert_int_equal(ctl_params_set(&f.p, "", 1.0f), -1);
    assert_int_equal(ctl_params_set(&f.p, NULL, 1.0f), -1);
    assert_int_equal(ctl_params_set(&f.p, "cpg.kx_m", NAN), -2);
    assert_null(ctl_param_name(ctl_param_count()));
    /* every name is unique and round-trips through set/get */
    for (i = 0; i < ctl_param_count(); i++) {
        const char *n = ctl_param_name(i);
        assert_non_null(n);
        for (k = 0; k < i; k++) {
            assert_string_not_equal(n, ctl_param_name(k));
        }
        assert_int_equal(ctl_params_get(&f.p, n, &v), 0);
        assert_int_equal(ctl_params_set(&f.p, n, 1.0f), 0);
        assert_int_equal(ctl_params_get(&f.p, n, &v), 0);
        assert_float_equal(v, 1.0, 0.0);
    }
    assert_int_equal(ctl_params_get(&f.p, "nope", &v), -1);
}

/* Before any good frame the held posture is the neutral stance (hip 230 mm). */
static void test_bad_first_frame(void **state)
{
    static fixture_t f;
    int j;
    (void)state;
    /* plausible joints but a bad FSR: hold where the robot is (no snap to the stance) */
    fx_init(&f);
    f.in.fsr_n[2] = NAN;
    f.in.joint_rad[NAO_L_KNEE_PITCH] = 1.2f;
    f.in.joint_rad[NAO_R_KNEE_PITCH] = 1.2f;
    assert_int_equal(ctl_step(&f.p, &f.s, &f.in, &f.out, &f.tel), CTL_ERR_SENSOR_NONFINITE);
    assert_command_safe(&f);
    for (j = 0; j < NAO_JOINT_COUNT; j++) {
        assert_float_equal(f.out.joint_target_rad[j], f.in.joint_rad[j], 1e-6);
    }
    /* joints unusable too: the neutral stance */
    fx_init(&f);
    f.in.fsr_n[2] = NAN;
    f.in.joint_rad[NAO_L_KNEE_PITCH] = NAN;
    assert_int_equal(ctl_step(&f.p, &f.s, &f.in, &f.out, &f.tel), CTL_ERR_SENSOR_NONFINITE);
    assert_command_safe(&f);
    assert_float_equal(hip_height_fk(&f, 0), 0.230, 1e-5);
    assert_float_equal(hip_height_fk(&f, 1), 0.230, 1e-5);
    assert_float_equal(f.out.joint_target_rad[NAO_L_SHOULDER_PITCH], 1.57, 1e-6);
    assert_float_equal(f.out.joint_target_rad[NAO_R_ELBOW_YAW], 1.57, 1e-6);
}

/* Each bad frame: error status, command = the last good one, state not advanced. */
static void test_bad_frames_hold(void **state)
{
    static fixture_t f;
    static const struct {
        int what;
        ctl_status_t expect;
    } cases[] = {
        { 0, CTL_ERR_SENSOR_NONFINITE }, { 1, CTL_ERR_SENSOR_NONFINITE },
        { 2, CTL_ERR_SENSOR_NONFINITE }, { 3, CTL_ERR_SENSOR_NONFINITE },
        { 4, CTL_ERR_SENSOR_RANGE },     { 5, CTL_ERR_SENSOR_RANGE },
        { 6, CTL_ERR_SENSOR_RANGE },     { 7, CTL_ERR_SENSOR_RANGE },
        { 8, CTL_ERR_SENSOR_RANGE },     { 9, CTL_ERR_SENSOR_RANGE },
        { 10, CTL_ERR_SENSOR_NONFINITE },
    };
    float good[NAO_JOINT_COUNT];
    unsigned c;
    int k;
    (void)state;
    fx_init(&f);
    for (k = 0; k < 120; k++) {
        assert_int_equal(step(&f, 0.0212), CTL_OK);
    }
    for (c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        ctl_sensors_t bad = f.in;
        const uint8_t phase = f.s.seq.phase;
        const uint32_t ticks = f.s.seq.ticks;
        memcpy(good, f.out.joint_target_rad, sizeof good);
        switch (cases[c].what) {
        case 0: bad.joint_rad[NAO_L_KNEE_PITCH] = NAN; break;
        case 1: bad.gyro_rad_s[1] = INFINITY; break;
        case 2: bad.acc_m_s2[0] = -INFINITY; break;
        case 3: bad.torso_angle_rad[0] = NAN; break;
        case 4: bad.fsr_n[5] = -0.5f; break;
        case 5: bad.fsr_n[0] = 600.0f; break; /* > 500 N: impossible for a 5.3 kg NAO */
        case 6: bad.acc_m_s2[2] = 25.0f * 9.81f; break;
        case 7: bad.gyro_rad_s[0] = -25.0f; break;
        case 8: bad.joint_rad[NAO_R_KNEE_PITCH] = 3.0f; break;
        case 9: bad.torso_angle_rad[1] = 4.0f; break;
        default: bad.fsr_n[7] = NAN; bad.fsr_n[0] = 99.0f; break; /* NaN wins */
        }
        assert_int_equal(ctl_step(&f.p, &f.s, &bad, &f.out, &f.tel), cases[c].expect);
        assert_int_equal(f.out.status, cases[c].expect);
        assert_command_safe(&f);
        assert_memory_equal(good, f.out.joint_target_rad, sizeof good);
        assert_int_equal(f.s.seq.phase, phase); /* no state advance */
        assert_int_equal(f.s.seq.ticks, ticks);
        f.in.seq++; /* the bad frame consumed its number */
        assert_int_equal(step(&f, 0.0212), CTL_OK);
    }
    /* the range limits are inclusive of the physical values */
    f.in.fsr_n[0] = 0.0f;
    assert_int_equal(step(&f, 0.0212), CTL_OK);
    /* a landing spike above the 25 N measuring range (the bench's ideal sensors read
     * up to ~75 N per sensor when a tipped foot slaps down) is data, not a fault */
    {
        ctl_sensors_t spike = f.in;
        spike.fsr_n[0] = 80.0f;
        spike.seq = f.in.seq;
        f.in.seq++;
        assert_int_equal(ctl_step(&f.p, &f.s, &spike, &f.out, &f.tel), CTL_OK);
    }
}

/* In single support: R13 a touchdown ends the running pulse (return to neutral) and no new
 * pulse starts while the lifted foot is loaded; lifted again, a fresh force is answered
 * (R11's 1 s hold-off was removed: docs/balance.md §5). */
static void test_touchdown_rules(void **state)
{
    static fixture_t f;
    int k;
    (void)state;
    fx_init(&f);
    f.in.mode_request = CTL_MODE_LEFT_SUPPORT;
    for (k = 0; k < 450; k++) {
        assert_int_equal(step(&f, (k == 0) ? 0.0212 : f.tel.pog_m[0]), CTL_OK);
    }
    for (k = 0; k < 100; k++) {
        (void)step_left_off(&f, 0.0, 0.0f);
    }
    assert_int_equal(f.tel.posture_phase, SEQ_SINGLE);
    assert_int_equal(f.tel.pulse_phase[1], MOD_REST);
    /* a lateral force (CoP 30 mm outward): detected after 0.1 s, a pulse starts */
    for (k = 0; k < 30 && f.tel.pulse_phase[1] != MOD_PULSE; k++) {
        (void)step_left_off(&f, 0.030, 0.0f);
    }
    assert_int_equal(f.tel.pulse_phase[1], MOD_PULSE);
    for (k = 0; k < 10; k++) {
        (void)step_left_off(&f, 0.030, 0.0f);
    }
    assert_true(f.tel.cpg_out[1] > 0.1f);
    /* touchdown: 8 N on the right foot -> RETURN at once */
    (void)step_left_off(&f, 0.030, 8.0f);
    assert_int_equal(f.tel.pulse_phase[1], MOD_RETURN);
    for (k = 0; k < 120; k++) {
        (void)step_left_off(&f, 0.0, 8.0f); /* still down: returns, no new pulse */
        assert_true(f.tel.pulse_phase[1] != MOD_PULSE);
    }
    assert_int_equal(f.tel.pulse_phase[1], MOD_REST);
    /* lifted again: a fresh force is answered (through the dead zone first, R12) */
    for (k = 0; k < 20; k++) {
        (void)step_left_off(&f, 0.0, 0.0f);
    }
    for (k = 0; k < 30 && f.tel.pulse_phase[1] != MOD_PULSE; k++) {
        (void)step_left_off(&f, 0.030, 0.0f);
    }
    assert_int_equal(f.tel.pulse_phase[1], MOD_PULSE);
    assert_command_safe(&f);
}

static void test_seq_errors(void **state)
{
    static fixture_t f;
    float good[NAO_JOINT_COUNT];
    uint32_t ticks;
    int k;
    (void)state;
    fx_init(&f);
    f.in.seq = 4294967000u; /* any first value sets the base; wraps below */
    for (k = 0; k < 50; k++) {
        assert_int_equal(step(&f, 0.0212), CTL_OK);
    }
    /* repeat: stale, held, not used */
    memcpy(good, f.out.joint_target_rad, sizeof good);
    ticks = f.s.seq.ticks;
    f.in.seq--;
    assert_int_equal(ctl_step(&f.p, &f.s, &f.in, &f.out, &f.tel), CTL_ERR_SEQ_REPEAT);
    assert_memory_equal(good, f.out.joint_target_rad, sizeof good);
    assert_int_equal(f.s.seq.ticks, ticks);
    /* backwards */
    f.in.seq -= 5u;
    assert_int_equal(ctl_step(&f.p, &f.s, &f.in, &f.out, &f.tel), CTL_ERR_SEQ_REPEAT);
    assert_memory_equal(good, f.out.joint_target_rad, sizeof good);
    /* next in sequence again */
    f.in.seq += 6u;
    assert_int_equal(step(&f, 0.0212), CTL_OK);
    /* skip: reported, the fresh frame is used (the stand-up advances) */
    ticks = f.s.seq.ticks;
    f.in.seq += 1u; /* one frame lost */
    assert_int_equal(step(&f, 0.0212), CTL_ERR_SEQ_SKIP);
    assert_command_safe(&f);
    assert_int_equal(f.s.seq.ticks, ticks + 1u);
    ticks = f.s.seq.ticks;
    f.in.seq += 50u;
    assert_int_equal(step(&f, 0.0212), CTL_ERR_SEQ_SKIP);
    assert_command_safe(&f);
    assert_int_equal(f.s.seq.ticks, ticks + 1u);
    assert_int_equal(step(&f, 0.0212), CTL_OK);
    /* wrap-around of the 32-bit counter is a normal step */
    for (k = 0; k < 400; k++) {
        assert_int_equal(step(&f, 0.0212), CTL_OK);
    }
}

static void test_unknown_mode(void **state)
{
    static fixture_t f;
    int k;
    (void)state;
    fx_init(&f);
    f.in.mode_request = CTL_MODE_LEFT_SUPPORT;
    for (k = 0; k < 450; k++) { /* stand up 2 s, shift 1 s, lift 1 s */
        const double cop = (k == 0) ? 0.0212 : f.tel.pog_m[0];
        assert_int_equal(step(&f, cop), CTL_OK);
    }
    assert_int_equal(f.tel.posture_phase, SEQ_SINGLE);
    /* settle on the left foot only (the two-foot load above reads as a lateral force;
     * R11/R12 keep it from starting a pulse, and the filtered ZMP needs a few ticks to
     * follow the load onto one foot); a pulse, had one started, lasts about 5 s */
    for (k = 0; k < 700 && (k < 20 || !(f.tel.pulse_phase[0] == MOD_REST &&
                                        f.tel.pulse_phase[1] == MOD_REST)); k++) {
        (void)step_left(&f);
    }
    for (k = 0; k < 100; k++) {
        assert_int_equal(step_left(&f), CTL_OK);
        assert_int_equal(f.tel.pulse_phase[1], MOD_REST);
        assert_float_equal(f.tel.contact_force_n[1], 0.0, 0.0);
    }
    /* an unknown request is reported and the last valid one (left) is kept */
    f.in.mode_request = CTL_MODE_COUNT;
    assert_int_equal(step_left(&f), CTL_ERR_MODE);
    assert_command_safe(&f);
    f.in.mode_request = 200;
    for (k = 0; k < 300; k++) {
        assert_int_equal(step_left(&f), CTL_ERR_MODE);
        assert_command_safe(&f);
    }
    assert_int_equal(f.tel.posture_phase, SEQ_SINGLE);
    assert_int_equal(f.tel.support, CTL_MODE_LEFT_SUPPORT);
    /* a valid request is served again at once */
    f.in.mode_request = CTL_MODE_DOUBLE;
    assert_int_equal(step_left(&f), CTL_OK);
    assert_int_equal(f.tel.posture_phase, SEQ_LOWER);
    /* telemetry is optional */
    assert_int_equal(ctl_step(&f.p, &f.s, &f.in, &f.out, NULL), CTL_OK);
    assert_command_safe(&f);
}

/* PoG source: measured joints (default) or the previous command (est.pog_commanded).
 * With the knees sagging 0.05 rad against the command, the PoG is the CoM of exactly the
 * chosen joint vector, placed over the measured feet. */
static void test_pog_source(void **state)
{
    static fixture_t f;
    int opt;
    (void)state;
    for (opt = 0; opt < 2; opt++) {
        float cmd[NAO_JOINT_COUNT];
        float com[3];
        kin_pose_t a, sl, sr;
        int k;
        ctl_params_default(&f.p);
        f.p.pog_commanded = (opt == 1);
        assert_int_equal(ctl_init(&f.p, &f.s), CTL_OK);
        memset(&f.in, 0, sizeof f.in);
        f.in.acc_m_s2[2] = 9.81f;
        for (k = 0; k < 250; k++) {
            assert_int_equal(step(&f, 0.0212), CTL_OK);
        }
        memcpy(cmd, f.out.joint_target_rad, sizeof cmd);
        f.in.joint_rad[NAO_L_KNEE_PITCH] += 0.05f;
        f.in.joint_rad[NAO_R_KNEE_PITCH] += 0.05f;
        set_cop_x(&f.in, 0.0212, 52.0);
        assert_int_equal(ctl_step(&f.p, &f.s, &f.in, &f.out, &f.tel), CTL_OK);
        kin_com(&f.p.kin, (opt == 1) ? cmd : f.in.joint_rad, com, NULL);
        kin_leg_fk(&f.p.kin, NAO_SIDE_LEFT, &f.in.joint_rad[NAO_L_HIP_YAW_PITCH], &a, &sl);
        kin_leg_fk(&f.p.kin, NAO_SIDE_RIGHT, &f.in.joint_rad[NAO_R_HIP_YAW_PITCH], &a, &sr);
        assert_float_equal(f.tel.pog_m[0], com[0] - 0.5f * (sl.p_m[0] + sr.p_m[0]), 1e-6);
        assert_float_equal(f.tel.com_m[2], com[2] - 0.5f * (sl.p_m[2] + sr.p_m[2]), 1e-6);
    }
}

/* Closed loop, perfect servos: stand up, settle, then a CoP 25 mm ahead of the PoG for
 * 0.3 s (a forward push). The pulse starts 0.1 s after the force is first seen; each tick
 * the FK of the commanded legs puts both soles at the stance minus (Kx y, 0) in the torso
 * frame, i.e. the pelvis moved by Kx y over fixed feet, within 0.1 mm. The CPG-off run
 * sees the same force and commands the stance throughout. */
static void run_push(fixture_t *f, bool cpg_on, float *y_peak, int *start_tick, int *n_feed)
{
    int k;
    int first_seen = -1;
    *y_peak = 0.0f;
    *start_tick = -1;
    *n_feed = 0;
    ctl_params_default(&f->p);
    f->p.cpg_enabled = cpg_on;
    assert_int_equal(ctl_init(&f->p, &f->s), CTL_OK);
    memset(&f->in, 0, sizeof f->in);
    straight_joints(&f->p, f->in.joint_rad);
    f->in.acc_m_s2[2] = 9.81f;
    for (k = 0; k < 1000; k++) {
        /* before t = 3 s the CoP sits on the PoG; then 0.3 s ahead; then back */
        const bool push = (k >= 300 && k < 330);
        const double cop = f->tel.pog_m[0] + (push ? 0.025 : 0.0);
        const ctl_status_t st = step(f, (k == 0) ? 0.0212 : cop);
        int s;
        assert_int_equal(st, CTL_OK);
        assert_command_safe(f);
        if (k >= 250) {
            assert_int_equal(f->tel.posture_phase, SEQ_DOUBLE);
        }
        if (k >= 250 && first_seen < 0 && f->tel.contact_force_n[0] > 0.0f) {
            first_seen = k;
        }
        if (*start_tick < 0 && f->tel.pulse_phase[0] == MOD_PULSE) {
            *start_tick = k - first_seen;
        }
        if (!cpg_on) {
            assert_float_equal(f->tel.cpg_out[0], 0.0, 0.0);
            assert_float_equal(f->tel.cpg_out[1], 0.0, 0.0);
        }
        *y_peak = fmaxf(*y_peak, f->tel.cpg_out[0]);
        if (f->tel.feed[0] != 0.0f) {
            assert_float_equal(f->tel.feed[0], f->p.est.feed_limit_n, 0.0); /* latched */
            (*n_feed)++;
        }
        assert_float_equal(f->tel.pelvis_shift_m[0], f->p.mod.kx_m * f->tel.cpg_out[0], 1e-7);
        if (k >= 200) {
            for (s = 0; s < 2; s++) {
                kin_pose_t a, so;
                kin_leg_fk(&f->p.kin, (nao_side_t)s,
                           &f->out.joint_target_rad[NAO_LEG_FIRST_JOINT((nao_side_t)s)], &a, &so);
                assert_float_equal(so.p_m[0], -0.020 - f->p.mod.kx_m * f->tel.cpg_out[0], 1e-4);
                assert_float_equal(so.p_m[1], ((s == 0) ? 0.05 : -0.05) -
                                              f->p.mod.ky_m * f->tel.cpg_out[1], 1e-4);
                assert_float_equal(so.p_m[2], -0.315, 1e-4);
                assert_float_equal(so.r[2][2], 1.0, 1e-6);
            }
        }
    }
    /* the pulse and its return are over, the robot back in the stance */
    assert_int_equal(f->tel.pulse_phase[0], MOD_REST);
    assert_float_equal(f->tel.cpg_out[0], 0.0, 0.0);
}

/* Safe start (issue 10): from any posture within the limits the command starts at the
 * measured joints, never moves a joint faster than seq.start_speed_rad_s, stays within
 * the limits, and reaches the stance the straight start reaches; from the straight start
 * the stance is reached at 2.0 s exactly as before. Perfect servos, standing FSR loads. */
static int run_start(fixture_t *f, const float start[NAO_JOINT_COUNT], float stance[NAO_JOINT_COUNT],
                     int max_ticks)
{
    const float step = f->p.seq.start_speed_rad_s * CTL_TICK_S;
    float prev[NAO_JOINT_COUNT];
    int k;
    int j;
    int double_at = -1;
    fx_init(f);
    memcpy(f->in.joint_rad, start, sizeof f->in.joint_rad);
    memcpy(prev, start, sizeof prev);
    for (k = 0; k < max_ticks; k++) {
        assert_int_equal(step_cop(f), CTL_OK);
        assert_command_safe(f);
        for (j = 0; j < NAO_JOINT_COUNT; j++) {
            const float d = fabsf(f->out.joint_target_rad[j] - prev[j]);
            if (d > step + 1e-6f) {
                print_error("tick %d joint %d moves %.5f rad (bound %.5f)\n", k, j, (double)d,
                            (double)step);
                fail();
            }
        }
        memcpy(prev, f->out.joint_target_rad, sizeof prev);
        if (double_at < 0 && f->tel.posture_phase == SEQ_DOUBLE) {
            double_at = k;
        }
        if (double_at >= 0 && k >= double_at + 10) {
            break;
        }
    }
    memcpy(stance, f->out.joint_target_rad, sizeof prev);
    return double_at;
}

static void test_safe_start(void **state)
{
    static fixture_t f;
    float straight[NAO_JOINT_COUNT], crouch[NAO_JOINT_COUNT], rnd[NAO_JOINT_COUNT];
    float stance[NAO_JOINT_COUNT], got[NAO_JOINT_COUNT];
    uint32_t lcg = 12345u;
    int j;
    int n;
    int at;
    (void)state;
    fx_init(&f);
    straight_joints(&f.p, straight);
    /* the straight start: the stance by t = 2.0 s (tick 199 answers t = 1.99 s), as the
       sequencer alone does */
    at = run_start(&f, straight, stance, 400);
    assert_int_equal(at, (int)f.s.seq.stand_ticks - 1);
    assert_float_equal(hip_height_fk(&f, 0), 0.230, 1e-5);
    /* a deep crouch with the arms down: the first command is where the robot is */
    memcpy(crouch, straight, sizeof crouch);
    for (j = 0; j < 2; j++) {
        const int l = NAO_LEG_FIRST_JOINT((nao_side_t)j);
        crouch[l + 2] = -1.2f; /* hip pitch */
        crouch[l + 3] = 2.0f;  /* knee */
        crouch[l + 4] = -1.1f; /* ankle pitch */
    }
    crouch[NAO_L_SHOULDER_PITCH] = crouch[NAO_R_SHOULDER_PITCH] = 0.0f;
    fx_init(&f);
    memcpy(f.in.joint_rad, crouch, sizeof crouch);
    assert_int_equal(step_cop(&f), CTL_OK);
    for (j = 0; j < NAO_JOINT_COUNT; j++) {
        assert_float_equal(f.out.joint_target_rad[j], crouch[j], f.p.seq.start_speed_rad_s * CTL_TICK_S);
    }
    at = run_start(&f, crouch, got, 1000);
    /* the fade lasts 3 * 2.0 rad / 1.5 rad/s = 4 s */
    assert_true(at >= 390 && at <= 420);
    for (j = 0; j < NAO_JOINT_COUNT; j++) {
        assert_float_equal(got[j], stance[j], 1e-5);
    }
    /* random postures within the limits (one HipYawPitch motor) */
    for (n = 0; n < 40; n++) {
        for (j = 0; j < NAO_JOINT_COUNT; j++) {
            lcg = lcg * 1664525u + 1013904223u;
            rnd[j] = f.p.kin.q_min_rad[j] +
                     (f.p.kin.q_max_rad[j] - f.p.kin.q_min_rad[j]) * (float)(lcg >> 8) / 16777216.0f;
        }
        rnd[NAO_R_HIP_YAW_PITCH] = rnd[NAO_L_HIP_YAW_PITCH];
        at = run_start(&f, rnd, got, 1200);
        assert_true(at > 0);
        for (j = 0; j < NAO_JOINT_COUNT; j++) {
            assert_float_equal(got[j], stance[j], 1e-5);
        }
    }
}

static void test_double_support_pulse(void **state)
{
    static fixture_t on, off;
    float peak_on, peak_off;
    int start_on, start_off;
    (void)state;
    int feed_on, feed_off;
    run_push(&on, true, &peak_on, &start_on, &feed_on);
    run_push(&off, false, &peak_off, &start_off, &feed_off);
    assert_int_equal(start_on, 10); /* 0.1 s after the force is first seen */
    assert_int_equal(start_off, 10); /* same state machine, output forced to 0 */
    /* R15: the latched feed lasts as long as the push is seen: the CoP is off for 30
     * ticks, the pulse starts 10 ticks in, and the filtered ZMP (tau 0.02 s) is back
     * within 8 mm of the PoG 3 ticks after the CoP returns: 23 ticks, far below the 1 s
     * cap, with and without the CPG (its own shift moves ZMP and PoG together). The pelvis
     * moved forward with the push, as an independent CPG run fed that long peaks. */
    assert_int_equal(feed_on, feed_off);
    assert_true(feed_on >= 21 && feed_on <= 25);
    {
        cpg_state_t ref;
        float ref_peak = 0.0f;
        int k;
        cpg_init_rest(&on.p.cpg, &ref);
        for (k = 0; k < 400; k++) {
            const float fr = (k < feed_on) ? on.p.est.feed_limit_n : 0.0f;
            cpg_step(&on.p.cpg, &ref, -fr, fr, CTL_TICK_S);
            ref_peak = fmaxf(ref_peak, cpg_output(&on.p.cpg, &ref) / on.s.free_pulse_peak);
        }
        assert_float_equal(peak_on, ref_peak, 1e-4);
        assert_true(peak_on > 0.9f && peak_on < 1.6f);
    }
    assert_float_equal(peak_off, 0.0, 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_params),
        cmocka_unit_test(test_gains),
        cmocka_unit_test(test_bad_first_frame),
        cmocka_unit_test(test_bad_frames_hold),
        cmocka_unit_test(test_seq_errors),
        cmocka_unit_test(test_unknown_mode),
        cmocka_unit_test(test_pog_source),
        cmocka_unit_test(test_double_support_pulse),
        cmocka_unit_test(test_safe_start),
        cmocka_unit_test(test_touchdown_rules),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
