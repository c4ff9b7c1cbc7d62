/* Pushes (sil/bench/push.c) on a free block in zero gravity (tests/sil/push_scene.xml), checked
 * against the impulse-momentum closed forms: linear velocity F (T - ramp) / m, angular
 * momentum r x F (T - ramp) for a push off the CoM; the tick schedule of start and end. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "push.h"

#define STEPS_PER_TICK 5 /* 0.002 s physics step, 10 ms tick */

static mjModel *m;
static mjData *d;

static int setup(void **st)
{
    char err[512];
    (void)st;
    m = mj_loadXML("tests/sil/push_scene.xml", NULL, err, (int)sizeof err);
    if (!m) fail_msg("%s", err);
    d = mj_makeData(m);
    return 0;
}

static int teardown(void **st)
{
    (void)st;
    mj_deleteData(d);
    mj_deleteModel(m);
    return 0;
}

/* One push from a fresh state for n_ticks; returns the force impulse the pushes logged. */
static double run(const char *ini, int n_ticks)
{
    static sil_scenario_t sc;
    sil_push_rt_t rt;
    char err[SIL_ERR_LEN];
    double impulse = 0.0;
    if (sil_scenario_load_string(&sc, "push.ini", ini, err, sizeof err) ||
        sil_scenario_finish(&sc, err, sizeof err) ||
        sil_push_resolve(m, &sc, 0, &rt, err, sizeof err))
        fail_msg("%s", err);
    mj_resetData(m, d);
    mj_forward(m, d);
    for (int k = 0; k < n_ticks; k++) {
        double f[3];
        mju_zero(d->xfrc_applied, 6 * m->nbody);
        sil_push_apply(m, d, &sc.push[0], &rt, k, f);
        impulse += f[0] * SIL_PUSH_TICK_S;
        for (int s = 0; s < STEPS_PER_TICK; s++) mj_step(m, d);
    }
    return impulse;
}

#define HEAD "[scenario]\nduration_s = 2\n[support]\nmode = double\n[cpg]\nenabled = on\n[push]\n"

static void test_push_at_com(void **st)
{
    double J;
    (void)st;
    J = run(HEAD "force_n = 10 0 0\nbody = block\nstart_s = 0.10\nduration_s = 0.25\n", 60);
    assert_true(fabs(J - 2.5) < 1e-9);
    /* v = J / m = 1.25 m/s along x, no rotation */
    assert_true(fabs(d->qvel[0] - 1.25) < 1e-9);
    assert_true(fabs(d->qvel[1]) < 1e-12 && fabs(d->qvel[2]) < 1e-12);
    assert_true(fabs(d->qvel[3]) + fabs(d->qvel[4]) + fabs(d->qvel[5]) < 1e-12);
}

static void test_push_off_com(void **st)
{
    (void)st;
    /* 10 N along x at 0.1 m to the left of the CoM for 0.25 s: L_z = -0.1 * 10 * 0.25 */
    run(HEAD "force_n = 10 0 0\nsite = edge\nstart_s = 0.10\nduration_s = 0.25\n", 40);
    assert_true(fabs(d->qvel[0] - 1.25) < 1e-9);
    assert_true(fabs(0.5 * d->qvel[5] - (-0.25)) < 0.25 * 0.005);
    /* the same point given as a world point attached to the block */
    {
        double wz = 0.0;
        run(HEAD "force_n = 10 0 0\npoint = 0 0.1 1\nbody = block\nstart_s = 0.10\nduration_s = 0.25\n", 40);
        wz = d->qvel[5];
        run(HEAD "force_n = 10 0 0\nsite = edge\nstart_s = 0.10\nduration_s = 0.25\n", 40);
        assert_true(fabs(wz - d->qvel[5]) < 1e-9);
    }
}

static void test_ramp_and_schedule(void **st)
{
    static sil_scenario_t sc;
    sil_push_rt_t rt;
    char err[SIL_ERR_LEN];
    double J;
    (void)st;
    /* trapezoid: impulse F (T - ramp) = 10 * (0.5 - 0.1) */
    J = run(HEAD "force_n = 10 0 0\nbody = block\nstart_s = 0.2\nduration_s = 0.5\nramp_s = 0.1\n", 80);
    assert_true(fabs(J - 4.0) < 1e-9);
    assert_true(fabs(d->qvel[0] - 2.0) < 1e-9);
    /* the paper's 3.00 s .. 3.25 s push: ticks 300..324 */
    assert_int_equal(sil_scenario_load_string(&sc, "p.ini", "[scenario]\nduration_s = 5\n[support]\n"
                     "mode = double\n[cpg]\nenabled = on\n[push]\nforce_n = 15 0 0\nsite = edge\n"
                     "start_s = 3.00\nduration_s = 0.25\n", err, sizeof err), 0);
    assert_int_equal(sil_scenario_finish(&sc, err, sizeof err), 0);
    assert_int_equal(sil_push_resolve(m, &sc, 0, &rt, err, sizeof err), 0);
    assert_true(sil_push_scale(&sc.push[0], &rt, 299) == 0.0);
    assert_true(sil_push_scale(&sc.push[0], &rt, 300) == 1.0);
    assert_true(sil_push_scale(&sc.push[0], &rt, 324) == 1.0);
    assert_true(sil_push_scale(&sc.push[0], &rt, 325) == 0.0);
    /* unknown names are reported with the file and line */
    snprintf(sc.push[0].site, sizeof sc.push[0].site, "nowhere");
    assert_int_equal(sil_push_resolve(m, &sc, 0, &rt, err, sizeof err), -1);
    assert_non_null(strstr(err, "p.ini:9: [push] site 'nowhere' is not in the model"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_push_at_com),
        cmocka_unit_test(test_push_off_com),
        cmocka_unit_test(test_ramp_and_schedule),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
