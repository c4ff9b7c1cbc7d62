/* The tick as a build choice (firmware/ctl_io.h): compiled and run at 10 ms (build/) and at
 * LoLA's 12 ms (build/t12/) by tests/lola/lola_tests.mk. Every time constant of the
 * controller is a parameter in seconds; at either tick each becomes round(t / tick) ticks,
 * so the controller behaves the same in time. The CPG parameter header is the one designed
 * for the tick (cpg_params_tick.h). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "cpg_params_tick.h"
#include "ctl.h"

static ctl_params_t P;
static ctl_state_t S;

/* ticks of t seconds at the build's tick, as an independent reference (double) */
static uint32_t ref_ticks(double t_s) { return (uint32_t)floor(t_s / ((double)CTL_TICK_US * 1e-6) + 0.5); }

static void test_header_is_the_ticks(void **st)
{
    (void)st;
    assert_int_equal(CPG_PARAMS_DT_US, CTL_TICK_US);
    assert_true(CPG_PARAMS_DT_S == CTL_TICK_S);
    assert_true(CTL_TICK_US == 10000u || CTL_TICK_US == 12000u);
    /* the published (continuous-time) vector flies at both ticks */
    {
        const cpg_params_t pub = CPG_PARAMS_PUBLISHED, des = CPG_PARAMS_DESIGNED;
        assert_true(pub.tu_s == des.tu_s && pub.tv_s == des.tv_s && pub.s0 == des.s0 && pub.b == des.b &&
                    pub.wfe == des.wfe && pub.rectified == des.rectified);
    }
}

static void test_time_constants_in_seconds(void **st)
{
    (void)st;
    ctl_params_default(&P);
    assert_int_equal(ctl_init(&P, &S), CTL_OK);
    assert_int_equal(S.est.detect_ticks, ref_ticks(P.est.detect_s));
    assert_int_equal(S.mod.feed_ticks, ref_ticks(P.mod.feed_window_s));
    assert_int_equal(S.mod.flat_ticks, ref_ticks(P.mod.flat_window_s));
    assert_int_equal(S.mod.return_ticks, ref_ticks(P.mod.return_s));
    assert_int_equal(S.mod.max_pulse_ticks, ref_ticks(P.mod.max_pulse_s));
    assert_int_equal(S.seq.stand_ticks, ref_ticks(P.seq.stand_s));
    assert_int_equal(S.seq.shift_ticks, ref_ticks(P.seq.shift_s));
    assert_int_equal(S.seq.lift_ticks, ref_ticks(P.seq.lift_s));
    assert_int_equal(S.seq.settle_ticks, ref_ticks(P.seq.settle_s));
    /* the values the docs quote: stand-up 2 s, detection 0.1 s */
    assert_int_equal(S.seq.stand_ticks, CTL_TICK_US == 12000u ? 167u : 200u);
    assert_int_equal(S.est.detect_ticks, CTL_TICK_US == 12000u ? 8u : 10u);
    /* the free-pulse peak: the header's, over 5 s at this step */
    assert_true(S.free_pulse_peak == CPG_PARAMS_FREE_PULSE_PEAK);
}

/* A standing robot at the neutral stance: the stand-up ends 2 s after the first frame, in
 * ticks of this build (the posture phase leaves its start value then). */
static void test_stand_up_lasts_two_seconds(void **st)
{
    ctl_sensors_t in;
    ctl_command_t out;
    uint8_t phase0 = 0;
    uint32_t changed = 0;
    (void)st;
    ctl_params_default(&P);
    assert_int_equal(ctl_init(&P, &S), CTL_OK);
    memset(&in, 0, sizeof in);
    memcpy(in.joint_rad, P.stance_rad, sizeof in.joint_rad);
    for (int i = 0; i < NAO_FSR_COUNT; i++) in.fsr_n[i] = 5.30539f * 9.81f / 8.0f;
    in.acc_m_s2[2] = 9.81f;
    for (uint32_t k = 0; k < 400u && changed == 0u; k++) {
        ctl_telemetry_t t;
        in.seq = k;
        (void)ctl_step(&P, &S, &in, &out, &t);
        if (k == 0) phase0 = t.posture_phase;
        else if (t.posture_phase != phase0) changed = k;
    }
    assert_true(changed > 0u);
    /* the phase changes on the tick the stand-up's last step is done: 2 s, within a tick */
    assert_true(fabs((double)changed * (double)CTL_TICK_US * 1e-6 - 2.0) <= (double)CTL_TICK_US * 1e-6 + 1e-9);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_header_is_the_ticks),
        cmocka_unit_test(test_time_constants_in_seconds),
        cmocka_unit_test(test_stand_up_lasts_two_seconds),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
