/* The robot program's ramps, watchdog and parameter file (firmware/platform/lola/
 * lola_safety.c, lola_config.c), driven directly: no socket, no LoLA. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "lola_config.h"
#include "lola_safety.h"

#define TICK_S 0.012f

static float pos[LOLA_JOINTS];

static lola_safety_t make(float ramp_up_s, float ramp_down_s)
{
    lola_config_t c;
    lola_safety_t s;
    const char *bad = NULL;
    lola_config_default(&c);
    c.ramp_up_s = ramp_up_s;
    c.ramp_down_s = ramp_down_s;
    assert_int_equal(lola_safety_init(&c, TICK_S, &s, &bad), 0);
    assert_null(bad);
    return s;
}

/* Ramp up over 1 s = 83 ticks at 12 ms: stiffness k/83 of the target on answer k, legs 1.0,
 * head and arms 0.6, hands 0; the positions are the controller's from the first answer. */
static void test_ramp_up(void **st)
{
    lola_safety_t s = make(1.0f, 1.0f);
    lola_actuator_t a;
    (void)st;
    for (int j = 0; j < LOLA_JOINTS; j++) pos[j] = 0.01f * (float)j;
    assert_int_equal(s.ramp_up_ticks, 83u);
    for (uint32_t k = 1; k <= 90u; k++) {
        float want = k >= 83u ? 1.0f : (float)k / 83.0f;
        assert_true(lola_safety_step(&s, pos, CTL_OK, &a));
        assert_float_equal(a.stiffness[9], want, 1e-6);          /* LHipPitch: a leg */
        assert_float_equal(a.stiffness[0], 0.6f * want, 1e-6);   /* HeadYaw */
        assert_float_equal(a.stiffness[20], 0.6f * want, 1e-6);  /* RElbowYaw */
        assert_float_equal(a.stiffness[LOLA_L_HAND], 0.0f, 0.0);
        assert_memory_equal(a.position_rad, pos, sizeof pos);
        assert_int_equal(s.phase, k >= 83u ? LOLA_PHASE_RUN : LOLA_PHASE_RAMP_UP);
    }
}

/* A stop halfway up the ramp: down from where it was, over ramp_down_s, positions held. */
static void test_stop_ramps_down_from_where_it_was(void **st)
{
    lola_safety_t s = make(1.0f, 0.5f);
    lola_actuator_t a;
    float held[LOLA_JOINTS], other[LOLA_JOINTS];
    (void)st;
    for (int j = 0; j < LOLA_JOINTS; j++) {
        pos[j] = 0.02f * (float)j;
        other[j] = -1.0f;
    }
    for (int k = 0; k < 40; k++) assert_true(lola_safety_step(&s, pos, CTL_OK, &a));
    memcpy(held, a.position_rad, sizeof held);
    assert_float_equal(s.scale, 40.0f / 83.0f, 1e-6);
    lola_safety_stop(&s);
    assert_int_equal(s.phase, LOLA_PHASE_RAMP_DOWN);
    assert_int_equal(s.ramp_down_ticks, 42u); /* round(0.5 / 0.012) */
    for (uint32_t k = 1; k <= 42u; k++) {
        assert_true(lola_safety_step(&s, other, CTL_OK, &a)); /* new positions are ignored */
        assert_memory_equal(a.position_rad, held, sizeof held);
        assert_float_equal(a.stiffness[9], (40.0f / 83.0f) * (1.0f - (float)k / 42.0f), 1e-6);
    }
    assert_int_equal(s.phase, LOLA_PHASE_DONE);
    assert_float_equal(a.stiffness[9], 0.0f, 0.0);
}

/* fault_hold_s 0.036 s = 3 ticks at 12 ms: three bad ticks are held, the fourth goes limp;
 * a good tick in between restarts the count. */
static void test_watchdog_bad_ticks(void **st)
{
    lola_safety_t s = make(0.0f, 1.0f);
    lola_actuator_t a;
    (void)st;
    assert_int_equal(s.fault_hold_ticks, 3u);
    for (int j = 0; j < LOLA_JOINTS; j++) pos[j] = 0.1f;
    assert_true(lola_safety_step(&s, pos, CTL_OK, &a));
    assert_float_equal(a.stiffness[9], 1.0f, 0.0);
    for (int k = 0; k < 3; k++) {
        assert_true(lola_safety_bad_packet(&s, &a));
        assert_float_equal(a.stiffness[9], 1.0f, 0.0);
        assert_memory_equal(a.position_rad, pos, sizeof pos); /* the last command, held */
    }
    assert_true(lola_safety_step(&s, pos, CTL_ERR_SEQ_SKIP, &a)); /* the gap: not a fault */
    assert_int_equal(s.bad_run, 0u);
    /* controller errors count like rejected packets */
    for (int k = 0; k < 3; k++) assert_true(lola_safety_step(&s, pos, CTL_ERR_SENSOR_RANGE, &a));
    assert_int_equal(s.phase, LOLA_PHASE_RUN);
    assert_true(lola_safety_bad_packet(&s, &a));
    assert_int_equal(s.phase, LOLA_PHASE_LIMP);
    assert_int_equal(s.limp_reason, LOLA_LIMP_FAULTS);
    for (int j = 0; j < LOLA_JOINTS; j++) assert_float_equal(a.stiffness[j], 0.0f, 0.0);
    /* latched: good ticks do not bring the stiffness back; a stop does not either */
    assert_true(lola_safety_step(&s, pos, CTL_OK, &a));
    assert_float_equal(a.stiffness[9], 0.0f, 0.0);
    lola_safety_stop(&s);
    assert_int_equal(s.phase, LOLA_PHASE_LIMP);
}

static void test_watchdog_timeout(void **st)
{
    lola_safety_t s = make(1.0f, 1.0f);
    lola_actuator_t a;
    (void)st;
    /* before any packet: nothing to hold, but the timeout still answers stiffness 0 */
    assert_false(lola_safety_bad_packet(&s, &a));
    assert_true(lola_safety_timeout(&s, &a));
    assert_int_equal(s.phase, LOLA_PHASE_LIMP);
    assert_int_equal(s.limp_reason, LOLA_LIMP_TIMEOUT);
    for (int j = 0; j < LOLA_JOINTS; j++) assert_float_equal(a.stiffness[j], 0.0f, 0.0);
}

static void test_config_ranges(void **st)
{
    lola_config_t c;
    lola_safety_t s;
    const char *bad = NULL;
    (void)st;
    lola_config_default(&c);
    c.acc_sign = 0.5f;
    assert_int_equal(lola_safety_init(&c, TICK_S, &s, &bad), -1);
    assert_non_null(strstr(bad, "acc_sign"));
    lola_config_default(&c);
    c.stiffness_legs = 1.5f;
    assert_int_equal(lola_safety_init(&c, TICK_S, &s, &bad), -1);
    assert_non_null(strstr(bad, "stiffness_legs"));
    lola_config_default(&c);
    c.packet_timeout_s = 0.001f; /* less than a tick */
    assert_int_equal(lola_safety_init(&c, TICK_S, &s, &bad), -1);
    assert_non_null(strstr(bad, "packet_timeout_s"));
}

static const char *write_file(const char *text)
{
    static char path[64];
    FILE *f;
    snprintf(path, sizeof path, "/tmp/test_lola_params.%d", (int)getpid());
    f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    return path;
}

static void test_param_file(void **st)
{
    ctl_params_t p;
    lola_config_t c;
    char err[256], want[160];
    const char *path;
    (void)st;
    ctl_params_default(&p);
    lola_config_default(&c);
    path = write_file("# a comment\n\ncpg.enabled 0   # the baseline\nlola.ramp_up_s 2.5\nest.mass_kg 5.36\n");
    assert_int_equal(lola_config_load(path, &p, &c, err, sizeof err), 0);
    assert_false(p.cpg_enabled);
    assert_float_equal(c.ramp_up_s, 2.5f, 0.0);
    assert_float_equal(p.est.mass_kg, 5.36f, 0.0);
    /* errors name the file and the line */
    path = write_file("lola.ramp_up_s 1\nlola.ramp_upp_s 1\n");
    assert_int_equal(lola_config_load(path, &p, &c, err, sizeof err), -1);
    snprintf(want, sizeof want, "%s:2: unknown parameter 'lola.ramp_upp_s'", path);
    assert_non_null(strstr(err, want));
    path = write_file("est.mass_kg heavy\n");
    assert_int_equal(lola_config_load(path, &p, &c, err, sizeof err), -1);
    snprintf(want, sizeof want, "%s:1: est.mass_kg: 'heavy' is not a finite number", path);
    assert_string_equal(err, want);
    path = write_file("cpg.enabled\n");
    assert_int_equal(lola_config_load(path, &p, &c, err, sizeof err), -1);
    snprintf(want, sizeof want, "%s:1: expected `name value`", path);
    assert_string_equal(err, want);
    remove(path);
    assert_int_equal(lola_config_load("/nonexistent/params", &p, &c, err, sizeof err), -1);
    assert_non_null(strstr(err, "/nonexistent/params: "));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ramp_up),
        cmocka_unit_test(test_stop_ramps_down_from_where_it_was),
        cmocka_unit_test(test_watchdog_bad_ticks),
        cmocka_unit_test(test_watchdog_timeout),
        cmocka_unit_test(test_config_ranges),
        cmocka_unit_test(test_param_file),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
