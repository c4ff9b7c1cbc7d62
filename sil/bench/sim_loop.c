/* sil-sim's lockstep loop (sim_run.h): publish sensor frame k, wait for the command (and
 * telemetry) answering k, apply it, advance one tick, record, repeat. One tick reads as its
 * steps: sense, publish, wait for the command, actuate, record the state, step the physics,
 * take the telemetry, check the physics. Protocol: docs/sil.md. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <string.h>

#include "sil_util.h"
#include "sim_run.h"

#define LIFTOFF_TICKS      ((int)(0.1 / NAO_SIM_TICK_S + 0.5)) /* swing foot below liftoff_n this long
                                   (0.1 s: 10 ticks at 10 ms, 8 at 12 ms) = lifted */

/* What the loop keeps from tick to tick besides the run. */
typedef struct {
    int64_t req_tick;                   /* the support request's tick                     */
    float last_targets[NAO_JOINT_COUNT]; /* the last finite command applied               */
    bool have_targets;
} loop_t;

typedef enum { TICK_NEXT, TICK_LAST, TICK_FAILED } tick_end_t;

/* ---- pushes -------------------------------------------------------------------------------- */

bool sim_resolve_pushes(run_t *r)
{
    char msg[SIL_ERR_LEN], full[SIL_ERR_LEN + 256];
    for (int i = 0; i < r->sc.n_push; i++) {
        if (sil_push_resolve(r->sim.m, &r->sc, i, &r->push[i], msg, sizeof msg) != 0) {
            snprintf(full, sizeof full, "%s %s", msg, r->scene);
            sim_fail(r, 2, full);
            return false;
        }
    }
    return true;
}

/* Set xfrc_applied for tick k (pushes only); the total push force into f_total. */
static void apply_pushes(run_t *r, int64_t k, double f_total[3])
{
    mju_zero(r->sim.d->xfrc_applied, 6 * r->sim.m->nbody);
    f_total[0] = f_total[1] = f_total[2] = 0.0;
    for (int i = 0; i < r->sc.n_push; i++) {
        double f[3];
        sil_push_apply(r->sim.m, r->sim.d, &r->sc.push[i], &r->push[i], k, f);
        mju_addTo3(f_total, f);
    }
}

/* ---- physics warnings ---------------------------------------------------------------------- */

static const int bad_warnings[] = {mjWARN_CONTACTFULL, mjWARN_CNSTRFULL, mjWARN_BADQPOS,
                                   mjWARN_BADQVEL, mjWARN_BADQACC, mjWARN_BADCTRL};
#define N_BAD_WARNINGS ((int)(sizeof bad_warnings / sizeof bad_warnings[0]))

int64_t sim_physics_warnings(const mjData *d)
{
    int64_t n = 0;
    for (int i = 0; i < N_BAD_WARNINGS; i++) n += d->warning[bad_warnings[i]].number;
    return n;
}

static const char *physics_warning_text(const mjData *d)
{
    static const char *const names[] = {"contact buffer full", "constraint buffer full",
                                        "bad qpos: state reset", "bad qvel: state reset",
                                        "bad qacc: state reset", "bad ctrl"};
    for (int i = 0; i < N_BAD_WARNINGS; i++)
        if (d->warning[bad_warnings[i]].number > 0) return names[i];
    return "unknown";
}

/* MuJoCo resets the state by itself on a bad qpos/qvel/qacc and drops contacts or
   constraints when its buffers are full: either would silently falsify the run. False (and
   the run failed) if the tick from t_k raised one. */
static bool check_physics(run_t *r, int64_t k)
{
    char msg[SIL_ERR_LEN];
    const mjData *d = r->sim.d;
    if (sim_physics_warnings(d) <= r->physics_warnings) return true;
    r->physics_warnings = sim_physics_warnings(d);
    snprintf(msg, sizeof msg, "physics: MuJoCo warning during the tick from t = %.2f s "
             "(%s); the simulation is not trustworthy from here", (double)k * TICK_S,
             physics_warning_text(d));
    sim_fail(r, 1, msg);
    return false;
}

/* ---- fall and touchdown ------------------------------------------------------------------- */

static void detect(run_t *r, int64_t k, const double *row)
{
    double t = (double)k * TICK_S;
    if (!r->fell) {
        if (row[COL_torso_tilt_rad] > r->sc.fall_tilt_rad) r->fall_reason = "torso_tilt";
        else if (row[COL_com_z_m] < r->sc.fall_com_z_m) r->fall_reason = "com_height";
        if (r->fall_reason) {
            r->fell = true;
            r->fell_t_s = t;
        }
    }
    if (r->swing >= 0 && k >= sil_ticks_of(r->sc.support_request_s) && !r->touchdown) {
        double f = r->swing == NAO_SIDE_LEFT ? row[COL_lfoot_fz_n] : row[COL_rfoot_fz_n];
        if (!r->lifted) {
            r->low_streak = f < r->sc.liftoff_n ? r->low_streak + 1 : 0;
            if (r->low_streak >= LIFTOFF_TICKS) {
                r->lifted = true;
                r->liftoff_t_s = t - (LIFTOFF_TICKS - 1) * TICK_S;
            }
        } else if (f > r->sc.touchdown_n) {
            r->touchdown = true;
            r->touchdown_t_s = t;
        }
    }
}

/* ---- the answers ---------------------------------------------------------------------------- */

/* Wait for the answers to frame k (*flag: got_cmd or got_tm) until the lockstep deadline;
   false (and the run failed) if they do not come. */
static bool wait_answer(run_t *r, const bool *flag, int64_t k, int64_t deadline)
{
    char msg[SIL_ERR_LEN];
    if (sim_wait_flag(r, flag, deadline)) return true;
    if (sim_stopped(r, k)) return false;
    r->n_missed++;
    snprintf(msg, sizeof msg, "lockstep timeout: no %s answering sensor frame %lld "
             "(t = %.2f s) within %g s; the controller stopped answering",
             !r->got_cmd && !r->got_tm ? "command or telemetry"
             : !r->got_cmd ? "command" : "telemetry",
             (long long)k, (double)k * TICK_S, r->sc.timeout_s);
    sim_fail_ctl(r, 1, msg);
    return false;
}

/* While the controller works: the previous tick's rows (bench time, not transport); then the
   command answering frame k, published at t1_ns. The lockstep deadline into *deadline. */
static bool wait_command(run_t *r, int64_t k, int64_t t1_ns, int64_t *deadline)
{
    int64_t tw = sil_now_ns(), t2;
    sim_rows_write(&r->rows);
    tw = sil_now_ns() - tw;
    /* the command; the telemetry is taken after the physics step (take_telemetry) */
    *deadline = t1_ns + (int64_t)(r->sc.timeout_s * 1e9);
    if (!wait_answer(r, &r->got_cmd, k, *deadline)) return false;
    t2 = sil_now_ns();
    r->ns_lcm += t2 - t1_ns - tw;
    if (r->hops) r->hops[k].done_ns = t2;
    return true;
}

/* The telemetry answering frame k (normally queued already: the controller publishes it just
   after the command) into the pending row; false if it does not come. */
static bool take_telemetry(run_t *r, int64_t k, int64_t deadline)
{
    int64_t t0 = sil_now_ns();
    bool ok = wait_answer(r, &r->got_tm, k, deadline);
    int64_t t1 = sil_now_ns();
    r->ns_lcm += t1 - t0;
    if (r->hops) r->hops[k].tm_wait_ns = t1 - t0;
    if (!ok) return false;
    sim_rows_telemetry(&r->rows, &r->tm);
    return true;
}

/* The controller's status of tick k: counted, the first error kept. */
static void count_status(run_t *r, int64_t k)
{
    int32_t st = r->cmd.status;
    int slot = st >= 0 && st <= CTL_ERR_IK_UNREACHABLE ? st : CTL_ERR_IK_UNREACHABLE + 1;
    r->status_count[slot]++;
    if (st != 0 && r->first_err_tick < 0) {
        r->first_err_tick = k;
        r->first_err_status = st;
    }
}

/* ---- one tick ----------------------------------------------------------------------------- */

/* The frame sensed at t_k, as the controller gets it (the fault model applied); the mode
   requested of it returned, the IMU angles as sensed at t_k (the row's) into imu_angle. */
static int sense(run_t *r, const loop_t *lp, int64_t k, ctl_sensors_t *s, double imu_angle[2])
{
    int mode = CTL_MODE_DOUBLE;
    int64_t t0 = sil_now_ns();
    memset(s, 0, sizeof *s);
    nao_sim_sense(&r->sim, s);
    r->ns_physics += sil_now_ns() - t0;
    if (r->sc.support == SIL_SUPPORT_LEFT && k >= lp->req_tick) mode = CTL_MODE_LEFT_SUPPORT;
    if (r->sc.support == SIL_SUPPORT_RIGHT && k >= lp->req_tick) mode = CTL_MODE_RIGHT_SUPPORT;
    s->seq = (uint32_t)k;
    s->mode_request = (uint8_t)mode;
    sim_faults_sense(&r->fault, k, s);
    if (r->sc.one_hip_yaw_pitch) s->joint_rad[NAO_R_HIP_YAW_PITCH] = s->joint_rad[NAO_L_HIP_YAW_PITCH];
    imu_angle[0] = s->torso_angle_rad[0];
    imu_angle[1] = s->torso_angle_rad[1];
    sim_faults_delay(&r->fault, k, s);
    return mode;
}

/* Frame k encoded, published and logged; its publication time into *t1_ns. */
static bool publish_frame(run_t *r, int64_t k, const ctl_sensors_t *s, int64_t *t1_ns)
{
    sil_sensor_t out;
    uint8_t buf[1024];
    int enc_len;
    sil_sensor_from_ctl(s, k * SIL_TICK_US, &out);
    out.seq = k;
    enc_len = sil_sensor_t_encoded_size(&out);
    *t1_ns = sil_now_ns();
    r->expect = k;
    r->got_cmd = r->got_tm = false;
    if (enc_len <= 0 || enc_len > (int)sizeof buf || sil_sensor_t_encode(buf, 0, enc_len, &out) < 0) {
        sim_fail(r, 1, "cannot encode the sensor frame");
        return false;
    }
    sim_faults_garbage(&r->fault, k, r->lcm, r->run_id, buf, enc_len);
    if (r->hops) r->hops[k].pub_ns = sil_now_ns();
    lcm_publish(r->lcm, SIL_CH_SENSOR, buf, (unsigned)enc_len);
    if (r->hops) r->hops[k].sent_ns = sil_now_ns();
    sim_log_event(r, SIL_CH_SENSOR, buf, enc_len);
    return true;
}

/* The command to the servos, unless [faults] command loss drops it (the servos keep their
   targets); a non-finite one is counted and the last finite targets held. */
static void actuate(run_t *r, loop_t *lp, int64_t k)
{
    bool drop = sim_faults_drop(&r->fault), finite = true;
    for (int i = 0; i < NAO_JOINT_COUNT; i++)
        if (!isfinite(r->cmd.joint_target_rad[i])) finite = false;
    if (finite) {
        if (!drop) {
            memcpy(lp->last_targets, r->cmd.joint_target_rad, sizeof lp->last_targets);
            lp->have_targets = true;
            nao_sim_command(&r->sim, r->cmd.joint_target_rad);
        }
        return;
    }
    r->n_nonfinite++;
    if (!r->first_anomaly[0])
        snprintf(r->first_anomaly, sizeof r->first_anomaly,
                 "non-finite joint target in the command answering seq %lld", (long long)k);
    if (lp->have_targets && !drop) nao_sim_command(&r->sim, lp->last_targets);
}

/* Advance one tick: on the command alone, the telemetry only fills the row. */
static void step_physics(run_t *r)
{
    int64_t t0 = sil_now_ns();
    nao_sim_step_tick(&r->sim);
    r->ns_physics += sil_now_ns() - t0;
}

static tick_end_t tick(run_t *r, loop_t *lp, int64_t k)
{
    ctl_sensors_t s;
    double fpush[3], imu_angle[2];
    int64_t t1, deadline;
    int mode;
    if (sim_stopped(r, k)) return TICK_FAILED;
    r->log_ts_us = k * SIL_TICK_US;
    mode = sense(r, lp, k, &s, imu_angle);
    if (!publish_frame(r, k, &s, &t1)) return TICK_FAILED;
    if (!wait_command(r, k, t1, &deadline)) return TICK_FAILED;
    count_status(r, k);
    actuate(r, lp, k);
    apply_pushes(r, k, fpush);
    /* the tick's row: true state at t_k, what was sent, what was answered */
    sim_rows_state(&r->rows, &r->sim, k, r->cmd.status, mode, fpush, imu_angle);
    detect(r, k, r->rows.row);
    r->ticks_done = k + 1;
    if (r->fell && r->sc.stop_on_fall) {
        (void)take_telemetry(r, k, deadline);
        return TICK_LAST;
    }
    step_physics(r);
    if (!take_telemetry(r, k, deadline)) {
        r->ticks_done = k; /* its row is incomplete: not written */
        return TICK_FAILED;
    }
    return check_physics(r, k) ? TICK_NEXT : TICK_FAILED;
}

void sim_run_loop(run_t *r)
{
    char msg[SIL_ERR_LEN];
    loop_t lp;
    tick_end_t end = TICK_NEXT;
    memset(&lp, 0, sizeof lp);
    lp.req_tick = sil_ticks_of(r->sc.support_request_s);
    for (int64_t k = 0; k < r->ticks_planned && end == TICK_NEXT; k++) end = tick(r, &lp, k);
    if (end == TICK_FAILED) return;
    if (r->n_dup || r->n_future || r->n_nonfinite || r->n_rejected) {
        snprintf(msg, sizeof msg, "lockstep errors: %lld duplicate, %lld out-of-order answers, "
                 "%lld non-finite commands, %lld rejected messages; first: %s", (long long)r->n_dup,
                 (long long)r->n_future, (long long)r->n_nonfinite, (long long)r->n_rejected,
                 r->first_anomaly);
        sim_fail_ctl(r, 1, msg);
    }
}
