/* Scenario parser (sil/scenario/scenario.c): every error names file:line (or the --set argument) and
 * returns 2; valid files give the values written in them. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <glob.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "scenario.h"

static sil_scenario_t sc;
static char err[SIL_ERR_LEN];

#define BASE "[scenario]\nduration_s = 4\n[support]\nmode = double\n[cpg]\nenabled = on\n"

static int parse(const char *text)
{
    int rc;
    err[0] = '\0';
    rc = sil_scenario_load_string(&sc, "t.ini", text, err, sizeof err);
    if (rc == 0) rc = sil_scenario_finish(&sc, err, sizeof err);
    return rc;
}

/* The error must start with "t.ini:LINE: " and contain what. */
static void expect_err(const char *text, int line, const char *what)
{
    char prefix[32];
    int rc = parse(text);
    snprintf(prefix, sizeof prefix, "t.ini:%d: ", line);
    if (rc != 2 || strncmp(err, prefix, strlen(prefix)) != 0 || !strstr(err, what))
        fail_msg("expected '%s...%s', got rc %d: '%s'", prefix, what, rc, err);
}

static void test_valid_values(void **st)
{
    (void)st;
    assert_int_equal(parse("; comment\n# comment\n[scenario]\nname = x\nduration_s = 12.5\n"
                           "[support]\nmode = left\nrequest_s = 3\n[cpg]\nenabled = off\n"
                           "[push]\nforce_n = 0 7 0 ; N\nsite = l_shoulder\nstart_s = 6\n"
                           "duration_s = 0.5\nramp_s = 0.1\n"
                           "[push.second]\nforce_n = 1, 2, 3\npoint = 0 0.15 0.4\nbody = torso\n"
                           "start_s = 8\nduration_s = 0.2\n"
                           "[noise]\nenabled = on\nseed = 42\nfsr_n = 0.3\n"
                           "[controller]\ncpg.kx_m = 0.01\n[bench]\ntimeout_s = 0.5\n"),
                     0);
    assert_string_equal(sc.name, "x");
    assert_true(fabs(sc.duration_s - 12.5) < 1e-12);
    assert_int_equal(sc.support, SIL_SUPPORT_LEFT);
    assert_false(sc.cpg_enabled);
    assert_int_equal(sc.n_push, 2);
    assert_int_equal(sc.push[0].at, SIL_AT_SITE);
    assert_string_equal(sc.push[0].site, "l_shoulder");
    assert_true(sc.push[0].force_n[1] == 7.0 && sc.push[0].ramp_s == 0.1);
    assert_int_equal(sc.push[1].at, SIL_AT_POINT);
    assert_true(sc.push[1].point_m[2] == 0.4 && sc.push[1].force_n[2] == 3.0);
    assert_true(sc.noise_enabled);
    assert_true(sc.noise_seed == 42u && sc.noise_fsr_n == 0.3);
    assert_int_equal(sc.n_override, 1);
    assert_string_equal(sc.override_name[0], "cpg.kx_m");
    assert_true(sc.override_value[0] == 0.01f);
    assert_true(sc.timeout_s == 0.5);
}

static void test_defaults_name_from_file(void **st)
{
    (void)st;
    assert_int_equal(sil_scenario_load_string(&sc, "dir/my_run.ini", BASE, err, sizeof err), 0);
    assert_int_equal(sil_scenario_finish(&sc, err, sizeof err), 0);
    assert_string_equal(sc.name, "my_run");
    assert_int_equal(sc.n_push, 0);
    assert_false(sc.noise_enabled);
    assert_true(sc.nan_s < 0.0);
}

static void test_unknown_section_and_key(void **st)
{
    (void)st;
    expect_err(BASE "[pusj]\nforce_n = 1 0 0\n", 7, "unknown section [pusj]");
    expect_err(BASE "\n[support2]\n", 8, "unknown section [support2]");
    expect_err("[scenario]\nduration_s = 4\nlength_s = 3\n", 3, "unknown key 'length_s' in [scenario]");
    expect_err(BASE "[push]\nforce = 1 0 0\n", 8, "unknown key 'force' in [push]");
    expect_err("duration_s = 3\n", 1, "outside any section");
    expect_err(BASE "[controller]\nno_such_gain = 1\n", 8, "unknown controller parameter 'no_such_gain'");
}

static void test_bad_values(void **st)
{
    (void)st;
    expect_err("[scenario]\nduration_s = abc\n", 2, "duration_s must be a number in (0, 600]");
    expect_err("[scenario]\nduration_s = 0\n", 2, "duration_s must be a number");
    expect_err("[scenario]\nduration_s = 1e999\n", 2, "duration_s must be a number");
    expect_err("[scenario]\nduration_s = 3 s\n", 2, "got '3 s'");
    expect_err("[scenario]\nduration_s = 4\n[support]\nmode = both\n", 4, "double, left or right");
    expect_err("[scenario]\nduration_s = 4\n[cpg]\nenabled = maybe\n", 4, "on or off");
    expect_err(BASE "[push]\nforce_n = 1 0\n", 8, "three numbers");
    expect_err(BASE "[push]\nforce_n = 1 0 0 0\n", 8, "three numbers");
    expect_err(BASE "[push]\nforce_n = 1 nan 0\n", 8, "three numbers");
    expect_err(BASE "[push]\nforce_n = 1000 0 0\n", 8, "three numbers");
    expect_err(BASE "[noise]\nseed = -3\n", 8, "unsigned integer");
    expect_err(BASE "[noise]\njoint_rad = -0.1\n", 8, "joint_rad must be a number in [0, 0.5]");
    expect_err(BASE "[inject]\nnan_field = knee\n", 8, "joint, fsr, acc, gyro or torso_angle");
    expect_err(BASE "[controller]\ncpg.kx_m = fast\n", 8, "must be a finite number");
}

static void test_duplicates_and_syntax(void **st)
{
    (void)st;
    expect_err("[scenario]\nduration_s = 4\n\nduration_s = 5\n", 4, "duplicate key 'duration_s' in "
               "[scenario] (first at line 2)");
    expect_err(BASE "[scenario]\n", 7, "section [scenario] appears twice");
    expect_err(BASE "[controller]\ncpg.kx_m = 1\ncpg.kx_m = 2\n", 9, "duplicate key 'cpg.kx_m'");
    expect_err(BASE "this line has no equals sign\n", 7, "syntax error");
    expect_err(BASE "[push\n", 7, "syntax error");
    {
        char text[600];
        memset(text, 0, sizeof text);
        snprintf(text, sizeof text, BASE "[scenario.x]\n");
        expect_err(text, 7, "unknown section");
        snprintf(text, sizeof text, "[scenario]\ndescription = ");
        memset(text + strlen(text), 'a', 300);
        expect_err(text, 2, "line too long");
    }
}

static void test_missing_required(void **st)
{
    (void)st;
    /* a missing key names its section's header line */
    expect_err("[scenario]\nname = a\n[support]\nmode = double\n[cpg]\nenabled = on\n", 1,
               "[scenario] is missing required key 'duration_s'");
    expect_err("[scenario]\nduration_s = 4\n[support]\n[cpg]\nenabled = on\n", 3,
               "[support] is missing required key 'mode'");
    /* a missing section names the end of the file */
    expect_err("[scenario]\nduration_s = 4\n[support]\nmode = double\n\n", 5,
               "missing required section [cpg]");
    expect_err(BASE "[push]\nforce_n = 1 0 0\nsite = torso_com\nduration_s = 1\n", 7,
               "[push] is missing required key 'start_s'");
    expect_err(BASE "[push]\nforce_n = 1 0 0\nstart_s = 1\nduration_s = 1\n", 7,
               "missing the point of application");
    expect_err(BASE "[push.b]\nforce_n = 1 0 0\nsite = a\nbody = torso\nstart_s = 1\nduration_s = 1\n",
               7, "either site, or body, or point");
}

static void test_consistency(void **st)
{
    (void)st;
    expect_err(BASE "[push]\nforce_n = 1 0 0\nsite = a\nstart_s = 1\nduration_s = 1\nramp_s = 0.6\n",
               7, "ramp_s (0.6 s) must be at most half");
    expect_err(BASE "[push]\nforce_n = 1 0 0\nsite = a\nstart_s = 4\nduration_s = 1\n", 7,
               "is not before the end of the run");
    expect_err("[scenario]\nduration_s = 4\n[support]\nmode = left\nrequest_s = 5\n[cpg]\nenabled = on\n",
               3, "request_s (5 s) is not before the end");
    /* a value ctl_params_set takes but ctl_init rejects: named, at its own line */
    expect_err(BASE "[controller]\ncpg.kx_m = 0.01\nest.h_m = -1\n", 9,
               "[controller] est.h_m = -1 is rejected by ctl_init");
    expect_err(BASE "[push.a]\n[push.b]\n[push.c]\n[push.d]\n[push.e]\n", 11, "too many push sections");
}

static void test_set_overrides(void **st)
{
    (void)st;
    assert_int_equal(sil_scenario_load_string(&sc, "t.ini", BASE, err, sizeof err), 0);
    assert_int_equal(sil_scenario_set(&sc, "scenario.duration_s=10", err, sizeof err), 0);
    assert_int_equal(sil_scenario_set(&sc, "cpg.enabled=off", err, sizeof err), 0);
    assert_int_equal(sil_scenario_set(&sc, "push.force_n=20 0 0", err, sizeof err), 0);
    assert_int_equal(sil_scenario_set(&sc, "push.site=torso_com", err, sizeof err), 0);
    assert_int_equal(sil_scenario_set(&sc, "push.start_s=5", err, sizeof err), 0);
    assert_int_equal(sil_scenario_set(&sc, "push.duration_s=0.25", err, sizeof err), 0);
    assert_int_equal(sil_scenario_set(&sc, "controller.cpg.kx_m=0.005", err, sizeof err), 0);
    assert_int_equal(sil_scenario_finish(&sc, err, sizeof err), 0);
    assert_true(sc.duration_s == 10.0 && !sc.cpg_enabled && sc.push[0].force_n[0] == 20.0);
    assert_string_equal(sc.override_name[0], "cpg.kx_m");

    assert_int_equal(sil_scenario_load_string(&sc, "t.ini", BASE, err, sizeof err), 0);
    assert_int_equal(sil_scenario_set(&sc, "scenario.duration_s=x", err, sizeof err), 2);
    assert_non_null(strstr(err, "--set scenario.duration_s=x: [scenario] duration_s must be a number"));
    assert_int_equal(sil_scenario_set(&sc, "scenario.nope=1", err, sizeof err), 2);
    assert_non_null(strstr(err, "--set scenario.nope=1: unknown key 'nope'"));
    assert_int_equal(sil_scenario_set(&sc, "duration_s=1", err, sizeof err), 2);
    assert_non_null(strstr(err, "expected section.key=value"));
    assert_int_equal(sil_scenario_set(&sc, "controller.bogus=1", err, sizeof err), 2);
    assert_non_null(strstr(err, "unknown controller parameter 'bogus'"));
    /* a key given twice by --set is an error, as a key repeated in a file is (issue 25) */
    {
        const char *twice[] = {"push.force_n=1 0 0", "scenario.duration_s=5", " push.force_n = 2 0 0"};
        assert_int_equal(sil_scenario_load_string(&sc, "t.ini", BASE, err, sizeof err), 0);
        assert_int_equal(sil_scenario_sets(&sc, twice, 3, err, sizeof err), 2);
        assert_non_null(strstr(err, "--set  push.force_n = 2 0 0: push.force_n is already set by --set push.force_n=1 0 0"));
        assert_int_equal(sil_scenario_load_string(&sc, "t.ini", BASE, err, sizeof err), 0);
        assert_int_equal(sil_scenario_sets(&sc, twice, 2, err, sizeof err), 0);
        assert_true(sc.duration_s == 5.0);
    }
    assert_int_equal(sil_scenario_load_string(&sc, "t.ini", BASE, err, sizeof err), 0);
    /* a push created by --set alone is checked like one from the file */
    assert_int_equal(sil_scenario_set(&sc, "push.x.force_n=1 0 0", err, sizeof err), 0);
    assert_int_equal(sil_scenario_finish(&sc, err, sizeof err), 2);
    assert_non_null(strstr(err, "t.ini: --set: [push.x] is missing required key 'start_s'"));
}

/* issue 10: inputs that used to be accepted */
static void test_rejected_inputs(void **st)
{
    static char big[70000];
    FILE *f;
    (void)st;
    /* one setting, one place: the CPG switch is [cpg] enabled */
    expect_err(BASE "[controller]\ncpg.enabled = 0\n", 8,
               "[controller] cpg.enabled is set by [cpg] enabled");
    assert_int_equal(sil_scenario_load_string(&sc, "t.ini", BASE, err, sizeof err), 0);
    assert_int_equal(sil_scenario_set(&sc, "controller.cpg.enabled=0", err, sizeof err), 2);
    assert_non_null(strstr(err, "--set controller.cpg.enabled=0: [controller] cpg.enabled is set by "
                                "[cpg] enabled"));
    /* negative time constants: the firmware's cpg_params_valid, named */
    expect_err(BASE "[controller]\ncpg.tu_s = -0.3\n", 8, "cpg.tu_s = -0.3 is rejected by ctl_init");
    assert_int_equal(sil_scenario_load_string(&sc, "t.ini", BASE, err, sizeof err), 0);
    assert_int_equal(sil_scenario_set(&sc, "controller.cpg.kx_m=100", err, sizeof err), 0);
    assert_int_equal(sil_scenario_finish(&sc, err, sizeof err), 2);
    assert_non_null(strstr(err, "--set controller.cpg.kx_m: [controller] cpg.kx_m = 100 is rejected"));
    /* pushes that cover no tick: the run would report a push that never acted */
    expect_err(BASE "[push]\nforce_n = 1 0 0\nsite = a\nstart_s = 3.996\nduration_s = 0.2\n", 7,
               "covers no tick of the run");
    expect_err(BASE "[push]\nforce_n = 1 0 0\nsite = a\nstart_s = 1.001\nduration_s = 0.004\n", 7,
               "duration_s (0.004 s) is shorter than one tick");
    assert_int_equal(parse(BASE "[push]\nforce_n = 1 0 0\nsite = a\nstart_s = 3.99\nduration_s = 0.01\n"), 0);
    /* seeds are decimal */
    assert_int_equal(parse(BASE "[noise]\nenabled = on\nseed = 010\n"), 0);
    assert_true(sc.noise_seed == 10);
    expect_err(BASE "[noise]\nenabled = on\nseed = 0x10\n", 9, "seed must be a decimal unsigned integer");
    expect_err(BASE "[noise]\nenabled = on\nseed = -1\n", 9, "seed must be a decimal unsigned integer");
    expect_err(BASE "[noise]\nenabled = on\nseed = 18446744073709551616\n", 9, "decimal unsigned");
    /* a noise setting without the noise */
    expect_err(BASE "[noise]\nseed = 7\n", 7, "[noise] seed is given but the noise is off");
    expect_err(BASE "[noise]\nenabled = off\njoint_rad = 0.01\n", 7, "[noise] joint_rad is given");
    /* one number grammar, decimal (issue 25): hex, inf and nan are no values */
    expect_err(BASE "[push]\nforce_n = 0x10 0 0\nsite = a\nstart_s = 1\nduration_s = 0.2\n", 8,
               "[push] force_n must be");
    expect_err(BASE "[push]\nforce_n = 16 0 0\nsite = a\nstart_s = 0x1\nduration_s = 0.2\n", 10,
               "[push] start_s must be a number");
    expect_err(BASE "[bench]\ntimeout_s = 0X2\n", 8, "[bench] timeout_s must be a number");
    expect_err(BASE "[bench]\ntimeout_s = inf\n", 8, "[bench] timeout_s must be a number");
    expect_err(BASE "[controller]\ncpg.kx_m = 0x0p0\n", 8, "cpg.kx_m");
    assert_int_equal(parse(BASE "[push]\nforce_n = 1.5e1, -.5 +2.\nsite = a\nstart_s = 1\nduration_s = 0.2\n"), 0);
    assert_true(sc.push[0].force_n[0] == 15.0 && sc.push[0].force_n[1] == -0.5 && sc.push[0].force_n[2] == 2.0);
    /* regular files of bounded size only */
    assert_int_equal(sil_scenario_load(&sc, "/dev/zero", err, sizeof err), 2);
    assert_non_null(strstr(err, "/dev/zero: not a regular file"));
    assert_int_equal(sil_scenario_load(&sc, "/tmp", err, sizeof err), 2);
    assert_non_null(strstr(err, "/tmp: not a regular file"));
    memset(big, ';', sizeof big - 1);
    f = fopen("build/tests/sil/big.ini", "w");
    assert_non_null(f);
    fputs(big, f);
    fclose(f);
    assert_int_equal(sil_scenario_load(&sc, "build/tests/sil/big.ini", err, sizeof err), 2);
    assert_non_null(strstr(err, "more than a scenario may have"));
    remove("build/tests/sil/big.ini");
    /* a FIFO is refused at once, not opened and waited on for a writer (issue 25; the alarm
       ends the test instead of hanging it if it waits) */
    remove("build/tests/sil/fifo.ini");
    assert_int_equal(mkfifo("build/tests/sil/fifo.ini", 0600), 0);
    alarm(5);
    assert_int_equal(sil_scenario_load(&sc, "build/tests/sil/fifo.ini", err, sizeof err), 2);
    alarm(0);
    assert_non_null(strstr(err, "fifo.ini: not a regular file"));
    remove("build/tests/sil/fifo.ini");
}

/* [model]: the plant (docs/model.md "Plants"); defaults are the bench's default plant. */
static void test_model_section(void **st)
{
    const nao_plant_t def = NAO_PLANT_DEFAULT_INIT;
    (void)st;
    assert_int_equal(parse(BASE), 0);
    assert_int_equal(sc.plant.servo, def.servo);
    assert_int_equal(sc.plant.sole, def.sole);
    assert_true(sc.plant.stiffness_scale == 1.0 && sc.plant.timestep_s == 0.0);
    assert_int_equal(parse(BASE "[model]\nprofile = motor\nstiffness_scale = 2.5\ndamping_scale = 0.5\n"
                                "torque_scale = 0.31\nsole = webots\ntimestep_s = 0.001\n"), 0);
    assert_int_equal(sc.plant.servo, NAO_SERVO_MOTOR);
    assert_int_equal(sc.plant.sole, NAO_SOLE_WEBOTS);
    assert_true(sc.plant.stiffness_scale == 2.5 && sc.plant.damping_scale == 0.5);
    assert_true(sc.plant.torque_scale == 0.31 && sc.plant.timestep_s == 0.001);
    expect_err(BASE "[model]\nprofile = rigid\n", 8, "profile must be motor, webots or reference, got 'rigid'");
    /* the sole follows the profile unless given; the reference's own keys are its own */
    assert_int_equal(parse(BASE "[model]\nprofile = webots\n"), 0);
    assert_int_equal(sc.plant.sole, NAO_SOLE_NAO);
    assert_int_equal(parse(BASE "[model]\nprofile = reference\npid_i_scale = 0\npid_d_scale = 0\n"
                                "contact_stiffness_scale = 2\ncontact_damping_scale = 0.5\n"), 0);
    assert_int_equal(sc.plant.sole, NAO_SOLE_WEBOTS);
    assert_true(sc.plant.pid_i_scale == 0.0 && sc.plant.pid_d_scale == 0.0);
    assert_true(sc.plant.contact_stiffness_scale == 2.0 && sc.plant.contact_damping_scale == 0.5);
    expect_err(BASE "[model]\nprofile = motor\npid_d_scale = 0\n", 7, "belong to profile = reference");
    expect_err(BASE "[model]\ncontact_damping_scale = 0\n", 8, "contact_damping_scale");
    expect_err(BASE "[model]\nsole = flat\n", 8, "sole must be nao or webots");
    expect_err(BASE "[model]\nstiffness_scale = 0\n", 8, "stiffness_scale");
    expect_err(BASE "[model]\ntimestep_s = 0.02\n", 8, "timestep_s");
    assert_int_equal(sil_scenario_load_string(&sc, "t.ini", BASE, err, sizeof err), 0);
    assert_int_equal(sil_scenario_set(&sc, "model.profile=webots", err, sizeof err), 0);
    assert_int_equal(sc.plant.servo, NAO_SERVO_WEBOTS);
    assert_int_equal(sil_scenario_set(&sc, "model.profile=soft", err, sizeof err), 2);
    assert_non_null(strstr(err, "--set model.profile=soft"));
}

/* [faults]: values, defaults = no fault (and no change of the run id), the FSR keys together */
static void test_faults_section(void **st)
{
    uint64_t h0, h1;
    (void)st;
    assert_int_equal(parse(BASE), 0);
    assert_false(sil_faults_active(&sc.faults));
    h0 = sil_scenario_hash(&sc);
    assert_int_equal(parse(BASE "[faults]\nsensor_latency_ticks = 0\ncommand_loss_rate = 0\n"
                           "command_loss_seed = 9\nmass_scale = 1\nimu_gyro_bias_rad_s = 0 0 0\n"), 0);
    assert_false(sil_faults_active(&sc.faults));
    assert_true(sil_scenario_hash(&sc) == h0); /* the defaults are no fault: the same run */
    assert_int_equal(parse(BASE "[faults]\nsensor_latency_ticks = 10\ncommand_loss_rate = 0.25\n"
                           "fsr_fault = stuck\nfsr_foot = right\nfsr_cell = rl\nfsr_stuck_n = 4.5\n"
                           "imu_acc_bias_m_s2 = 0.1 -0.2 0.3\ntorso_angle_bias_rad = 0.01, -0.02\n"
                           "mass_scale = 1.5\nmass_body = torso\nfloor_friction = 0.4\n"), 0);
    assert_true(sil_faults_active(&sc.faults));
    assert_int_equal(sc.faults.sensor_latency_ticks, 10);
    assert_true(sc.faults.command_loss_rate == 0.25 && sc.faults.command_loss_seed == 1);
    assert_int_equal(sc.faults.fsr, SIL_FSR_STUCK);
    assert_int_equal(sc.faults.fsr_foot, 1);
    assert_int_equal(sc.faults.fsr_cell, 2);
    assert_true(sc.faults.fsr_stuck_n == 4.5 && sc.faults.acc_bias_m_s2[1] == -0.2);
    assert_true(sc.faults.torso_angle_bias_rad[1] == -0.02 && sc.faults.mass_scale == 1.5);
    assert_string_equal(sc.faults.mass_body, "torso");
    assert_int_equal(sc.faults.mass_body_line, 17);
    assert_true(sc.faults.floor_friction == 0.4);
    h1 = sil_scenario_hash(&sc);
    assert_true(h1 != h0);
    assert_int_equal(sil_scenario_set(&sc, "faults.sensor_latency_ticks=2", err, sizeof err), 0);
    assert_int_equal(sc.faults.sensor_latency_ticks, 2);
    assert_true(sil_scenario_hash(&sc) != h1);
    expect_err(BASE "[faults]\nsensor_latency_ticks = -1\n", 8, "integer in [0, 10]");
    expect_err(BASE "[faults]\nfsr_foot = middle\n", 8, "left or right");
    expect_err(BASE "[faults]\nfsr_fault = broken\n", 8, "none, dead or stuck");
    expect_err(BASE "[faults]\nfsr_fault = dead\nfsr_foot = left\n", 7, "needs fsr_foot");
    expect_err(BASE "[faults]\nfloor_friction = 0\n", 8, "(0, 10]");
    expect_err(BASE "[faults]\ncommand_loss_seed = 0x10\n", 8, "decimal unsigned integer");
    expect_err(BASE "[faults]\nimu_acc_bias_m_s2 = 60 0 0\n", 8, "[-50, 50]");
}

static void test_missing_file(void **st)
{
    (void)st;
    assert_int_equal(sil_scenario_load(&sc, "no/such/file.ini", err, sizeof err), 2);
    assert_non_null(strstr(err, "no/such/file.ini: cannot open"));
}

/* Every shipped scenario parses and names itself after its file. */
static void test_shipped_scenarios(void **st)
{
    glob_t g;
    size_t n = 0;
    (void)st;
    assert_int_equal(glob("sil/scenarios/*.ini", 0, NULL, &g), 0);
    glob("sil/scenarios/extra/*.ini", GLOB_APPEND, NULL, &g);
    for (size_t i = 0; i < g.gl_pathc; i++) {
        const char *p = g.gl_pathv[i], *base = strrchr(p, '/') + 1;
        if (sil_scenario_load(&sc, p, err, sizeof err) || sil_scenario_finish(&sc, err, sizeof err))
            fail_msg("%s", err);
        assert_int_equal(strncmp(sc.name, base, strlen(sc.name)), 0);
        assert_int_equal(sc.n_push, 1);
        n++;
    }
    globfree(&g);
    assert_true(n >= 4 + 14);
}

/* The paper's runs say what docs/sources.md §9.5 says. */
static void test_paper_scenarios(void **st)
{
    (void)st;
    assert_int_equal(sil_scenario_load(&sc, "sil/scenarios/ds_push_x_nocpg.ini", err, sizeof err), 0);
    assert_int_equal(sil_scenario_finish(&sc, err, sizeof err), 0);
    assert_int_equal(sc.support, SIL_SUPPORT_DOUBLE);
    assert_false(sc.cpg_enabled);
    assert_true(sc.push[0].force_n[0] == 15.0 && sc.push[0].force_n[1] == 0.0);
    assert_string_equal(sc.push[0].site, "torso_com");
    assert_true(fabs(sc.push[0].duration_s - 0.25) < 1e-12);
    assert_true(fabs(sc.push[0].start_s - 3.0) < 1e-12); /* 1 s after the 2 s stand-up (the reference) */
    assert_int_equal(sc.plant.servo, NAO_SERVO_REFERENCE);
    assert_int_equal(sil_scenario_load(&sc, "sil/scenarios/ss_left_push_y_cpg.ini", err, sizeof err), 0);
    assert_int_equal(sil_scenario_finish(&sc, err, sizeof err), 0);
    assert_int_equal(sc.support, SIL_SUPPORT_LEFT);
    assert_true(sc.cpg_enabled);
    assert_true(sc.push[0].force_n[1] == 7.0 && fabs(sc.push[0].duration_s - 0.5) < 1e-12);
    /* the reference's push: at the fixed world point (0, 0.15, 0.4) m, from 5.00 s */
    assert_int_equal(sc.push[0].at, SIL_AT_POINT);
    assert_true(sc.push[0].point_fixed);
    assert_true(sc.push[0].point_m[0] == 0.0 && sc.push[0].point_m[1] == 0.15 && sc.push[0].point_m[2] == 0.4);
    assert_true(fabs(sc.push[0].start_s - 5.0) < 1e-12);
    /* on one foot before the push: request + 1 s shift + 1 s lift */
    assert_true(sc.push[0].start_s >= sc.support_request_s + 2.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_valid_values),
        cmocka_unit_test(test_defaults_name_from_file),
        cmocka_unit_test(test_unknown_section_and_key),
        cmocka_unit_test(test_bad_values),
        cmocka_unit_test(test_duplicates_and_syntax),
        cmocka_unit_test(test_missing_required),
        cmocka_unit_test(test_consistency),
        cmocka_unit_test(test_set_overrides),
        cmocka_unit_test(test_rejected_inputs),
        cmocka_unit_test(test_model_section),
        cmocka_unit_test(test_faults_section),
        cmocka_unit_test(test_missing_file),
        cmocka_unit_test(test_shipped_scenarios),
        cmocka_unit_test(test_paper_scenarios),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
