/* Unit tests of the admission stage (firmware/admit.c): R10, R11, R13, R15 and the R14
 * capturability guard, each against hand-computed cases. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "admit.h"
#include "ctl.h"

#define G_M_S2 9.81f
#define H_COM_M 0.2628f

/* Both feet loaded (6.5 N per sensor, 26 N a foot), upright. */
static void frame_both_loaded(ctl_sensors_t *in)
{
    int i;
    memset(in, 0, sizeof *in);
    for (i = 0; i < NAO_FSR_COUNT; i++) {
        in->fsr_n[i] = 6.5f;
    }
}

/* Right foot (FSRs 4-7) lifted: the left-support frame. */
static void frame_right_lifted(ctl_sensors_t *in)
{
    int i;
    frame_both_loaded(in);
    for (i = 4; i < 8; i++) {
        in->fsr_n[i] = 0.0f;
    }
}

/* A modulator state with a pulse running on both axes, feeds latched positive. */
static void mod_pulsing(mod_state_t *m)
{
    int a;
    memset(m, 0, sizeof *m);
    for (a = 0; a < CTL_AXES; a++) {
        m->phase[a] = (uint8_t)MOD_PULSE;
        m->feed_latched_n[a] = 3.0f;
        m->y[a] = 0.4f;
    }
}

static void test_defaults_valid(void **state)
{
    admit_params_t p;
    admit_state_t s;
    (void)state;
    admit_params_default(&p);
    assert_true(admit_params_valid(&p));
    assert_float_equal(p.swing_max_n, 5.0, 0.0);
    assert_float_equal(p.guard_margin_m, 0.03, 1e-7);
    assert_true(p.feed_until_gone && p.guard_capture);
    admit_init(&p, 0.01f, &s);
    assert_float_equal(s.guard_gain[0], 1.0, 0.0);
    assert_float_equal(s.y_applied[1], 0.0, 0.0);
    p.swing_max_n = NAN;
    assert_false(admit_params_valid(&p));
    admit_params_default(&p);
    p.guard_margin_m = 0.21f;
    assert_false(admit_params_valid(&p));
    p.guard_margin_m = 0.0f; /* 0 = guard off: valid */
    assert_true(admit_params_valid(&p));
}

/* R13: a touchdown aborts the running pulse at once (RETURN) and no pulse starts while the
 * lifted foot is down; lifted again, one may start at once (R11's 1 s hold-off is gone). */
static void test_touchdown_abort_and_hold_off(void **state)
{
    admit_params_t p;
    admit_state_t s;
    ctl_sensors_t in;
    est_out_t eo;
    mod_state_t m;
    int k;
    (void)state;
    admit_params_default(&p);
    p.feed_until_gone = false;
    admit_init(&p, 0.01f, &s);
    memset(&eo, 0, sizeof eo);
    mod_pulsing(&m);
    frame_right_lifted(&in);
    /* lifted, never landed: the pulse runs on, a new one may start */
    assert_true(admit_step(&p, &s, &in, (uint8_t)CTL_MODE_LEFT_SUPPORT, true, &eo, 0.008f, &m));
    assert_int_equal(m.phase[0], MOD_PULSE);
    /* 8 N on the right foot: touchdown */
    in.fsr_n[4] = 8.0f;
    assert_false(admit_step(&p, &s, &in, (uint8_t)CTL_MODE_LEFT_SUPPORT, true, &eo, 0.008f, &m));
    assert_int_equal(m.phase[0], MOD_RETURN);
    assert_int_equal(m.phase[1], MOD_RETURN);
    for (k = 1; k < 100; k++) { /* still down: none starts */
        assert_false(admit_step(&p, &s, &in, (uint8_t)CTL_MODE_LEFT_SUPPORT, true, &eo, 0.008f,
                                &m));
    }
    /* lifted again: admitted at once */
    in.fsr_n[4] = 0.0f;
    assert_true(admit_step(&p, &s, &in, (uint8_t)CTL_MODE_LEFT_SUPPORT, true, &eo, 0.008f, &m));
    /* the sequencer's veto still applies; a tilt does not (R10 removed) */
    assert_false(admit_step(&p, &s, &in, (uint8_t)CTL_MODE_LEFT_SUPPORT, false, &eo, 0.008f,
                            &m));
    in.torso_angle_rad[0] = 0.6f;
    assert_true(admit_step(&p, &s, &in, (uint8_t)CTL_MODE_LEFT_SUPPORT, true, &eo, 0.008f, &m));
    in.torso_angle_rad[0] = 0.0f;
    /* double support: both feet loaded is the stance, not a touchdown */
    in.torso_angle_rad[0] = 0.0f;
    frame_both_loaded(&in);
    mod_pulsing(&m);
    assert_true(admit_step(&p, &s, &in, (uint8_t)CTL_MODE_DOUBLE, true, &eo, 0.008f, &m));
    assert_int_equal(m.phase[0], MOD_PULSE);
}

/* R15: the latched feed of a running pulse ends once ZMP - PoG, signed as the latched
 * force, is back within the rest dead zone; it goes on while the push is seen. */
static void test_feed_until_gone(void **state)
{
    admit_params_t p;
    admit_state_t s;
    ctl_sensors_t in;
    est_out_t eo;
    mod_state_t m;
    (void)state;
    admit_params_default(&p);
    admit_init(&p, 0.01f, &s);
    frame_both_loaded(&in);
    memset(&eo, 0, sizeof eo);
    mod_pulsing(&m);
    m.feed_latched_n[1] = -3.0f;
    eo.zmp_m[0] = 0.0100f; /* x: 10 mm ahead of the PoG, with the latched force: on */
    eo.zmp_m[1] = 0.0100f; /* y: 10 mm against the latched (negative) force: gone */
    (void)admit_step(&p, &s, &in, (uint8_t)CTL_MODE_DOUBLE, true, &eo, 0.008f, &m);
    assert_false(m.feed_stopped[0]);
    assert_true(m.feed_stopped[1]);
    /* x back to 7 mm < 8 mm: gone */
    eo.zmp_m[0] = 0.0070f;
    (void)admit_step(&p, &s, &in, (uint8_t)CTL_MODE_DOUBLE, true, &eo, 0.008f, &m);
    assert_true(m.feed_stopped[0]);
    /* the rule off: the feed is kept */
    p.feed_until_gone = false;
    mod_pulsing(&m);
    (void)admit_step(&p, &s, &in, (uint8_t)CTL_MODE_DOUBLE, true, &eo, 0.008f, &m);
    assert_false(m.feed_stopped[0]);
    assert_false(m.feed_stopped[1]);
}

/* admit_guard_gain with the default estimator's g and h_com. */
static float gg(const ctl_params_t *p, const est_out_t *eo, ctl_mode_t support, int axis,
                float y_raw, float gain, float y_prev)
{
    return admit_guard_gain(&p->admit, eo, (uint8_t)support, axis, y_raw, gain, y_prev,
                            p->est.g_m_s2, p->est.h_com_m);
}

/* R14: the capturability guard. Soles from -57.5 to +102.5 mm in x, both feet; omega =
 * sqrt(9.81 / 0.2628) = 6.11 1/s. A growing positive output is cut when the capture point
 * PoG + v / omega is within 30 mm of the front edge, not otherwise; a shrinking output
 * (the return) is never cut; single support is never guarded; margin 0 disables it. */
static void test_guard_gain(void **state)
{
    ctl_params_t p;
    est_out_t eo;
    const double omega = sqrt(9.81 / 0.2628);
    int s;
    (void)state;
    ctl_params_default(&p);
    assert_float_equal(p.admit.guard_margin_m, 0.03, 1e-7);
    memset(&eo, 0, sizeof eo);
    for (s = 0; s < 2; s++) {
        eo.sole_lo_m[s][0] = -0.0575f;
        eo.sole_hi_m[s][0] = 0.1025f;
        eo.sole_lo_m[s][1] = (s == 0) ? 0.0125f : -0.1025f;
        eo.sole_hi_m[s][1] = (s == 0) ? 0.1025f : -0.0125f;
    }
    /* CoM 22 mm ahead, at rest: 80 mm of margin, the pulse grows freely */
    eo.pog_m[0] = 0.022f;
    assert_float_equal(gg(&p, &eo, CTL_MODE_DOUBLE, 0, 1.5f, 1.0f, 1.0f), 1.0, 0.0);
    /* same CoM moving forward at 0.3 m/s: xi = 0.022 + 0.049 = 0.071, 31.4 mm: still free */
    eo.pog_rate_m_s[0] = 0.3f;
    assert_true(0.1025 - (0.022 + 0.3 / omega) > 0.03);
    assert_float_equal(gg(&p, &eo, CTL_MODE_DOUBLE, 0, 1.5f, 1.0f, 1.0f), 1.0, 0.0);
    /* at 0.32 m/s: xi 29.1 mm from the edge: the gain drops to hold y at 1.0 */
    eo.pog_rate_m_s[0] = 0.32f;
    assert_true(0.1025 - (0.022 + 0.32 / omega) < 0.03);
    assert_float_equal(gg(&p, &eo, CTL_MODE_DOUBLE, 0, 1.5f, 1.0f, 1.0f),
                       1.0 / 1.5, 1e-7);
    /* with the PoG alone (option) the same state is 80 mm away: free */
    p.admit.guard_capture = false;
    assert_float_equal(gg(&p, &eo, CTL_MODE_DOUBLE, 0, 1.5f, 1.0f, 1.0f), 1.0, 0.0);
    p.admit.guard_capture = true;
    /* a shrinking output (the pulse returning) is not cut */
    assert_float_equal(gg(&p, &eo, CTL_MODE_DOUBLE, 0, 0.8f, 1.0f, 1.0f), 1.0, 0.0);
    /* a start toward the edge from 0: no pulse at all on this axis */
    assert_float_equal(gg(&p, &eo, CTL_MODE_DOUBLE, 0, 0.2f, 1.0f, 0.0f), 0.0, 0.0);
    /* toward the heel, 102 mm of margin: free */
    assert_float_equal(gg(&p, &eo, CTL_MODE_DOUBLE, 0, -0.5f, 1.0f, -0.2f), 1.0, 0.0);
    /* y axis: CoM at 80 mm toward the left outer edge (102.5 mm) -> cut */
    eo.pog_m[1] = 0.080f;
    assert_float_equal(gg(&p, &eo, CTL_MODE_DOUBLE, 1, 1.0f, 1.0f, 0.5f), 0.5, 1e-7);
    /* single support: eq. 12's hip lean is not guarded (docs/balance.md §3.7) */
    assert_float_equal(gg(&p, &eo, CTL_MODE_LEFT_SUPPORT, 1, 1.0f, 1.0f, 0.5f), 1.0, 0.0);
    /* margin 0: off */
    p.admit.guard_margin_m = 0.0f;
    assert_float_equal(gg(&p, &eo, CTL_MODE_DOUBLE, 1, 1.0f, 1.0f, 0.5f), 1.0, 0.0);
    /* validated */
    {
        ctl_state_t st;
        p.admit.guard_margin_m = -0.01f;
        assert_int_equal(ctl_init(&p, &st), CTL_ERR_PARAMS);
    }
}

/* On this frame alone a new pulse may start unless the lifted foot is loaded (R11). */
static bool admit_pulse_ok(const admit_params_t *p, const ctl_sensors_t *in, uint8_t support)
{
    return !admit_swing_loaded(p, in, support);
}

/* R11: in single support no new pulse while the lifted foot carries load; double support
 * ignores the swing-foot rule. */
static void test_pulse_admissible(void **state)
{
    ctl_params_t p;
    ctl_sensors_t in;
    int i;
    (void)state;
    ctl_params_default(&p);
    memset(&in, 0, sizeof in);
    for (i = 0; i < NAO_FSR_COUNT; i++) {
        in.fsr_n[i] = 6.5f;
    }
    assert_false(admit_swing_loaded(&p.admit, &in, (uint8_t)CTL_MODE_DOUBLE));
    /* a tilt no longer refuses a pulse (R10 removed: docs/balance.md §5) */
    in.torso_angle_rad[1] = 0.51f;
    assert_false(admit_swing_loaded(&p.admit, &in, (uint8_t)CTL_MODE_DOUBLE));
    in.torso_angle_rad[1] = 0.0f;
    /* both feet loaded 26 N each: a touchdown in either single-support mode */
    assert_false(admit_pulse_ok(&p.admit, &in, (uint8_t)CTL_MODE_LEFT_SUPPORT));
    assert_false(admit_pulse_ok(&p.admit, &in, (uint8_t)CTL_MODE_RIGHT_SUPPORT));
    /* right foot (FSRs 4-7) lifted: left support admits, right support does not */
    for (i = 4; i < 8; i++) {
        in.fsr_n[i] = 1.2f; /* 4.8 N < 5 N: a brushing toe is not a touchdown */
    }
    assert_true(admit_pulse_ok(&p.admit, &in, (uint8_t)CTL_MODE_LEFT_SUPPORT));
    assert_false(admit_pulse_ok(&p.admit, &in, (uint8_t)CTL_MODE_RIGHT_SUPPORT));
    for (i = 0; i < 4; i++) {
        in.fsr_n[i] = 0.0f;
    }
    for (i = 4; i < 8; i++) {
        in.fsr_n[i] = 13.0f;
    }
    assert_true(admit_pulse_ok(&p.admit, &in, (uint8_t)CTL_MODE_RIGHT_SUPPORT));
    assert_false(admit_pulse_ok(&p.admit, &in, (uint8_t)CTL_MODE_LEFT_SUPPORT));
    /* the limits are parameters, validated */
    {
        ctl_state_t s;
        assert_int_not_equal(ctl_params_set(&p, "ctl.admit_tilt_max_rad", 0.5f), 0); /* gone */
        assert_int_equal(ctl_params_set(&p, "ctl.admit_swing_max_n", -1.0f), 0);
        assert_int_equal(ctl_init(&p, &s), CTL_ERR_PARAMS);
    }
}

/* R14 over a pulse: the gain falls once near the edge and the applied output is held,
 * it is reset to 1 when the axis is back at rest; single support passes y through. */
static void test_guard_stage(void **state)
{
    admit_params_t p;
    admit_state_t s;
    est_out_t eo;
    mod_state_t m;
    float y[CTL_AXES];
    int k;
    (void)state;
    admit_params_default(&p);
    admit_init(&p, 0.01f, &s);
    memset(&eo, 0, sizeof eo);
    memset(&m, 0, sizeof m);
    for (k = 0; k < 2; k++) {
        eo.sole_lo_m[k][0] = -0.0575f;
        eo.sole_hi_m[k][0] = 0.1025f;
        eo.sole_lo_m[k][1] = -0.1025f;
        eo.sole_hi_m[k][1] = 0.1025f;
    }
    m.phase[0] = (uint8_t)MOD_PULSE;
    m.phase[1] = (uint8_t)MOD_PULSE;
    y[0] = 0.5f;
    y[1] = 0.5f;
    admit_guard(&p, &s, &eo, (uint8_t)CTL_MODE_DOUBLE, &m, G_M_S2, H_COM_M, y);
    assert_float_equal(y[0], 0.5, 0.0); /* 102.5 mm of margin: free */
    /* x: the CoM now 80 mm ahead (22.5 mm from the edge): the output is held at 0.5 */
    eo.pog_m[0] = 0.080f;
    y[0] = 0.8f;
    y[1] = 0.8f;
    admit_guard(&p, &s, &eo, (uint8_t)CTL_MODE_DOUBLE, &m, G_M_S2, H_COM_M, y);
    assert_float_equal(y[0], 0.5, 1e-7);
    assert_float_equal(s.guard_gain[0], 0.625, 1e-7);
    assert_float_equal(y[1], 0.8, 0.0);
    /* the return is scaled with the same gain */
    y[0] = 0.4f;
    admit_guard(&p, &s, &eo, (uint8_t)CTL_MODE_DOUBLE, &m, G_M_S2, H_COM_M, y);
    assert_float_equal(y[0], 0.25, 1e-7);
    /* at rest the gain is reset */
    m.phase[0] = (uint8_t)MOD_REST;
    y[0] = 0.0f;
    admit_guard(&p, &s, &eo, (uint8_t)CTL_MODE_DOUBLE, &m, G_M_S2, H_COM_M, y);
    assert_float_equal(s.guard_gain[0], 1.0, 0.0);
    /* single support: not guarded */
    m.phase[0] = (uint8_t)MOD_PULSE;
    y[0] = 2.0f;
    admit_guard(&p, &s, &eo, (uint8_t)CTL_MODE_LEFT_SUPPORT, &m, G_M_S2, H_COM_M, y);
    assert_float_equal(y[0], 2.0, 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_defaults_valid),
        cmocka_unit_test(test_touchdown_abort_and_hold_off),
        cmocka_unit_test(test_feed_until_gone),
        cmocka_unit_test(test_guard_gain),
        cmocka_unit_test(test_guard_stage),
        cmocka_unit_test(test_pulse_admissible),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
