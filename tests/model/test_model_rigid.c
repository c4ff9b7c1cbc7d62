/* The rigid-joint reference (docs/model.md "The rigid-joint reference", docs/balance.md §2):
 * the bench's robot stands up under the firmware controller (no CPG, double support,
 * exactly as in ds_push_x_nocpg: the motor-data servo, 5.00 s), then every joint is pinned
 * at its angle of that instant (models/scene_rigid.xml) and the paper's push, F along +x at
 * the site torso_com from t = 5.00 s for 0.25 s as sil/bench/push.c applies it, is given to the
 * rigid robot with no controller. The largest F it survives (torso tilt never beyond the
 * bench's 0.6 rad fall threshold within 4 s) is found by bisection to 0.01 N and must match
 * the documented value within +-0.3 N; at 15 N the extremes of the torso pitch are printed.
 *
 *   test_model_rigid [SCENE_RIGID]     (default models/scene_rigid.xml) */
#include <math.h>
#include <string.h>

#include "ctl.h"
#include "model_test.h"

#define RIGID_TOPPLE_DOC_N 15.73 /* docs/balance.md §2, docs/model.md */
#define RIGID_TOL_N 0.3
#define PUSH_TICK0 500           /* 5.00 s */
#define PUSH_TICKS 25            /* 0.25 s */
#define TRIAL_TICKS 400          /* 4 s after the push starts */
#define FALL_TILT_RAD 0.6

typedef struct {
    int fell;
    double pitch_max, pitch_min, heel_lift_m;
} trial_t;

static void trial(nao_sim_t *s, const mjData *d0, const int *pin, double force_n, trial_t *out)
{
    const mjModel *m = s->m;
    int site = mj_name2id(m, mjOBJ_SITE, "torso_com");
    mj_copyData(s->d, m, d0);
    for (int j = 0; j < NAO_JOINT_COUNT; j++) {
        if (pin[j] < 0) continue;
        m->eq_data[pin[j] * mjNEQDATA] = d0->qpos[m->jnt_qposadr[s->joint_id[j]]];
        m->eq_active[pin[j]] = 1;
    }
    memset(out, 0, sizeof(*out));
    double heel0 = s->d->site_xpos[3 * s->fsr_site[NAO_FSR_L_RL] + 2];
    for (int k = 0; k < TRIAL_TICKS && !out->fell; k++) {
        mju_zero(s->d->xfrc_applied, 6 * m->nbody);
        if (k < PUSH_TICKS) {
            double f[3] = {force_n, 0.0, 0.0}, arm[3], tq[3];
            int b = s->torso_body;
            mju_sub3(arm, s->d->site_xpos + 3 * site, s->d->xipos + 3 * b);
            mju_cross(tq, arm, f);
            mju_addTo3(s->d->xfrc_applied + 6 * b, f);
            mju_addTo3(s->d->xfrc_applied + 6 * b + 3, tq);
        }
        nao_sim_step_tick(s);
        double rpy[3];
        nao_sim_torso_rpy(s, rpy);
        out->pitch_max = fmax(out->pitch_max, rpy[1]);
        out->pitch_min = fmin(out->pitch_min, rpy[1]);
        out->heel_lift_m = fmax(out->heel_lift_m, s->d->site_xpos[3 * s->fsr_site[NAO_FSR_L_RL] + 2] - heel0);
        out->fell = fabs(rpy[0]) > FALL_TILT_RAD || fabs(rpy[1]) > FALL_TILT_RAD;
    }
    for (int j = 0; j < NAO_JOINT_COUNT; j++)
        if (pin[j] >= 0) m->eq_active[pin[j]] = 0;
}

int main(int argc, char **argv)
{
    const char *scene = argc > 1 ? argv[1] : "models/scene_rigid.xml";
    static const char *const names[NAO_JOINT_COUNT] = NAO_JOINT_NAMES_INIT;
    nao_sim_t s;
    char err[1200];
    if (nao_sim_open(&s, scene, err, (int)sizeof(err)) != 0) {
        printf("FAIL: %s\n", err);
        return 1;
    }
    (void)open_or_die;
    int pin[NAO_JOINT_COUNT];
    for (int j = 0; j < NAO_JOINT_COUNT; j++) {
        char n[64];
        snprintf(n, sizeof n, "pin_%s", names[j]);
        pin[j] = j == NAO_R_HIP_YAW_PITCH ? -1 : mj_name2id(s.m, mjOBJ_EQUALITY, n);
        CHECK(j == NAO_R_HIP_YAW_PITCH || (pin[j] >= 0 && !s.m->eq_active[pin[j]]),
              "%s: no inactive equality %s", scene, n);
    }
    /* stand up under the controller, as the bench does (sil/bench/sim_loop.c sim_run_loop) */
    static ctl_params_t p;
    static ctl_state_t st;
    ctl_params_default(&p);
    p.cpg_enabled = false;
    CHECK(ctl_init(&p, &st) == CTL_OK, "ctl_init");
    nao_sim_reset(&s);
    for (int k = 0; k < PUSH_TICK0; k++) {
        ctl_sensors_t in;
        ctl_command_t cmd;
        ctl_telemetry_t tel;
        memset(&in, 0, sizeof in);
        nao_sim_sense(&s, &in);
        in.seq = (uint32_t)k;
        in.mode_request = CTL_MODE_DOUBLE;
        ctl_status_t rc = ctl_step(&p, &st, &in, &cmd, &tel);
        CHECK(rc == CTL_OK || k > 0, "ctl_step status %d at tick %d", (int)rc, k);
        nao_sim_command(&s, cmd.joint_target_rad);
        nao_sim_step_tick(&s);
    }
    mjData *d0 = mj_makeData(s.m);
    mj_copyData(d0, s.m, s.d);

    trial_t t15, t;
    trial(&s, d0, pin, 15.0, &t15);
    double lo = 10.0, hi = 25.0;
    trial(&s, d0, pin, lo, &t);
    CHECK(!t.fell, "rigid robot falls at %.1f N", lo);
    trial(&s, d0, pin, hi, &t);
    CHECK(t.fell, "rigid robot survives %.1f N", hi);
    while (hi - lo > 0.01) {
        double mid = 0.5 * (lo + hi);
        trial(&s, d0, pin, mid, &t);
        if (t.fell) hi = mid;
        else lo = mid;
    }
    double topple = 0.5 * (lo + hi);
    printf("rigid joints (pinned at the bench's t = 5.00 s stance): survives up to %.2f N at torso_com "
           "for 0.25 s (documented %.2f +- %.1f); at 15 N pitch %+.3f / %+.3f rad, heel lift %.1f mm, %s\n",
           topple, RIGID_TOPPLE_DOC_N, RIGID_TOL_N, t15.pitch_max, t15.pitch_min, 1e3 * t15.heel_lift_m,
           t15.fell ? "falls" : "stands");
    CHECK(fabs(topple - RIGID_TOPPLE_DOC_N) <= RIGID_TOL_N, "toppling force %.2f N, documented %.2f",
          topple, RIGID_TOPPLE_DOC_N);
    mj_deleteData(d0);
    nao_sim_close(&s);
    return finish("test_model_rigid");
}
