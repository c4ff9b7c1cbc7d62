/* sil-sim: the simulator node of the SIL bench. MuJoCo through models/nao_sim.h, driven in
 * lockstep with the controller node over LCM: publish sensor frame k, wait for the command
 * (and telemetry) answering k, apply it, advance 10 ms, repeat. Applies the scenario's
 * pushes, detects falls and swing-foot touchdown, adds seeded sensor noise on request, logs
 * every tick and writes the run's output folder. Protocol and formats: docs/sil.md.
 *
 * usage: sil-sim SCENARIO.ini [--set section.key=value ...] [--out DIR] [--scene XML]
 *                [--lcm URL [--lcm-up URL] | --inproc] [--check] [--quiet] [--out-label DIR]
 *                [--hops FILE]
 * --lcm-up URL: receive the controller's answers there rather than on --lcm (sil-run gives each
 * direction its own udpm port: no node's receive thread then wakes up for its own datagrams).
 * (--out-label: the folder named in the closing message; sil-run gives the final one)
 * --hops FILE: the controller's per-frame timestamps (sil-ctl --hops FILE), read after the
 * run for run.json "transport_hops_us" (sil/transport/sil_hops.h); removed once read.
 * --inproc: the controller node's handlers (sil/nodes/ctl_node_core.c) run in this process on the
 * same LCM instance (memq://): the same encoded messages, the same log, no network.
 * exit: 0 run complete; 1 bench failure (lockstep, controller, I/O); 2 bad input. */
#define _POSIX_C_SOURCE 200809L
#include <lcm/lcm.h>
#include <math.h>
#include <signal.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ctl.h"
#include "ctl_node_core.h"
#include "nao_sim.h"
#include "push.h"
#include "scenario.h"
#include "sil_msg.h"
#include "sil_hops.h"
#include "sil_rng.h"
#include "sil_util.h"

#define MAX_SETS           64
#define STARTUP_TIMEOUT_S  10.0  /* controller must answer the configuration within this */
#define CONFIG_REPEAT_MS   50    /* config_t is repeated this often until ready_t arrives  */
#define SHUTDOWN_WAIT_S    1.0
#define LIFTOFF_TICKS      ((int)(0.1 / NAO_SIM_TICK_S + 0.5)) /* swing foot below liftoff_n this long
                                   (0.1 s: 10 ticks at 10 ms, 8 at 12 ms) = lifted */
#define TICK_S             NAO_SIM_TICK_S /* the tick nao_sim_step_tick advances */

/* Per-tick CSV columns, in file order (docs/sil.md describes each). */
#define TICK_COLUMNS(X) \
    X(t_s) X(seq) X(status) X(push_fx_n) X(push_fy_n) X(push_fz_n) \
    X(torso_roll_rad) X(torso_pitch_rad) X(com_x_m) X(com_y_m) X(com_z_m) X(cop_x_m) X(cop_y_m) \
    X(lfoot_fz_n) X(rfoot_fz_n) X(lfoot_z_m) X(rfoot_z_m) \
    X(zmp_x_m) X(zmp_y_m) X(pog_x_m) X(pog_y_m) X(dz_x_m) X(dz_y_m) X(fc_raw_x_n) X(fc_raw_y_n) X(fc_x_n) X(fc_y_n) \
    X(feed_x) X(feed_y) X(cpg_x) X(cpg_y) X(pelvis_dx_m) X(pelvis_dy_m) \
    X(hip_dpitch_rad) X(hip_droll_rad) X(pulse_phase_x) X(pulse_phase_y) X(posture_phase) \
    X(support) \
    X(mode_request) X(torso_yaw_rad) X(torso_tilt_rad) X(contact_fz_n) \
    X(lfoot_x_m) X(lfoot_y_m) X(rfoot_x_m) X(rfoot_y_m) \
    X(imu_roll_rad) X(imu_pitch_rad) X(ctl_com_x_m) X(ctl_com_y_m) X(ctl_com_z_m)
#define COL_ENUM(n) COL_##n,
#define COL_NAME(n) #n,
enum { TICK_COLUMNS(COL_ENUM) NCOLS };
static const char *const col_names[NCOLS] = {TICK_COLUMNS(COL_NAME)};

/* [faults] at run time (docs/sil.md "Faults"). */
typedef struct {
    ctl_sensors_t hist[SIL_MAX_LATENCY_TICKS + 1]; /* sensed frames, ring by tick          */
    sil_rng_t loss_rng;                 /* command loss: its own seed, one draw per tick  */
    int64_t commands_dropped;
    double total_mass_kg;               /* sum of the bodies' masses after mass_scale     */
} fault_rt_t;

typedef struct {
    /* inputs */
    sil_scenario_t sc;
    const char *scene, *out_dir, *url;
    const char *out_label;              /* the folder named in messages (sil-run: the final one) */
    bool quiet;
    /* simulation */
    nao_sim_t sim;
    sil_push_rt_t push[SIL_MAX_PUSHES];
    sil_rng_t rng;
    fault_rt_t fault;
    /* LCM and the log */
    lcm_t *lcm;                         /* the simulator publishes here (config, sensor)    */
    lcm_t *lcm_rx;                      /* the controller's answers arrive here: lcm, or the
                                           uplink (--lcm-up) */
    const char *url_up;
    bool inproc;                        /* the controller node runs in this process (memq) */
    lcm_eventlog_t *log;
    char log_path[512], log_tmp[520];
    int64_t log_events, log_ts_us;
    int64_t run_id;
    /* handshake */
    bool got_ready, got_stats;
    sil_ready_t ready;
    sil_ctl_stats_t stats;
    /* lockstep */
    int64_t expect;
    bool got_cmd, got_tm;
    sil_command_t cmd;
    sil_telemetry_t tm;
    int64_t n_dup, n_future, n_missed, n_nonfinite, n_rejected;
    int64_t physics_warnings;           /* MuJoCo warnings that invalidate a run          */
    char first_anomaly[256];
    /* results */
    int64_t ticks_done, ticks_planned;
    int64_t status_count[CTL_ERR_IK_UNREACHABLE + 2]; /* last slot: unknown status values */
    int64_t first_err_tick;
    int32_t first_err_status;
    bool fell;
    double fell_t_s;
    const char *fall_reason;
    int swing;                          /* nao_side_t of the swing foot, -1 in double support */
    bool lifted, touchdown;
    double liftoff_t_s, touchdown_t_s;
    int low_streak;
    double mj_us[mjNTIMER];             /* MuJoCo's stage timers over the loop (us)       */
    int64_t mj_steps;
    int64_t ns_physics, ns_lcm, ns_loop, ns_startup, ns_total_start, cpu_loop_ns;
    /* the round trip's hops (sil/transport/sil_hops.h) */
    sil_sim_hop_t *hops;                /* one per planned tick; NULL: not measured */
    int64_t rx_ns;                      /* the raw handler being run was entered then */
    int64_t rt_offset_ns;
    const char *hops_path;              /* the controller's records (sil-ctl --hops) */
    const sil_ctl_node_t *ctl;          /* --inproc: the controller node, for its records */
    /* the last tick's rows, formatted while the next round trip is in flight (write_rows) */
    double row[NCOLS];
    double *row_qpos;                   /* nq values */
    bool row_pending;
    sil_ctl_hop_t *ctl_hops;            /* the controller's records, read after the run */
    int64_t n_ctl_hops;
    char error[SIL_ERR_LEN];
    int exit_status;
    const char *failed_node;            /* "sil-ctl" when the controller is at fault      */
} run_t;

/* SIGINT / SIGTERM / SIGHUP: the run stops at the next wait and writes its verdict (the
   partial outputs and run.json ok: false), instead of dying with .tmp files behind. */
static volatile sig_atomic_t g_stop_signal;
static void on_stop_signal(int sig) { g_stop_signal = sig; }

/* MuJoCo's stage timers (mjData.timer) count only when mjcb_time is set: microseconds. */
static mjtNum mj_clock_us(void) { return (mjtNum)sil_now_ns() * 1e-3; }

/* ---- log ------------------------------------------------------------------------------- */

static void log_event(run_t *r, const char *ch, const void *data, int len)
{
    lcm_eventlog_event_t ev;
    if (!r->log) return;
    ev.eventnum = r->log_events++;
    ev.timestamp = r->log_ts_us;
    ev.channellen = (int32_t)strlen(ch);
    ev.datalen = len;
    ev.channel = (char *)ch;
    ev.data = (void *)data;
    if (lcm_eventlog_write_event(r->log, &ev) != 0 && !r->error[0]) {
        snprintf(r->error, sizeof r->error, "%s: cannot write the LCM log (disk full?)", r->log_tmp);
        r->exit_status = 1;
    }
}

static void note_anomaly(run_t *r, const char *what, int64_t seq)
{
    if (r->first_anomaly[0]) return;
    snprintf(r->first_anomaly, sizeof r->first_anomaly,
             "%s answering seq %lld received while waiting for seq %lld", what, (long long)seq,
             (long long)r->expect);
}

/* ---- handlers -------------------------------------------------------------------------- */

static void on_command(const lcm_recv_buf_t *rb, const char *ch, const sil_command_t *m, void *u)
{
    run_t *r = u;
    log_event(r, ch, rb->data, (int)rb->data_size);
    if (m->seq == r->expect && !r->got_cmd) {
        r->cmd = *m;
        r->got_cmd = true;
        if (r->hops) {
            r->hops[r->expect].cmd_ns = r->rx_ns;
            r->hops[r->expect].cmd_kernel_ns = sil_kernel_stamp_ns(rb->recv_utime, r->rt_offset_ns);
        }
    } else if (m->seq <= r->expect) { /* every frame before expect was answered already */
        r->n_dup++;
        note_anomaly(r, "duplicate (repeated or late) command", m->seq);
    } else {
        r->n_future++;
        note_anomaly(r, "out-of-order command", m->seq);
    }
}

static void on_telemetry(const lcm_recv_buf_t *rb, const char *ch, const sil_telemetry_t *m, void *u)
{
    run_t *r = u;
    log_event(r, ch, rb->data, (int)rb->data_size);
    if (m->seq == r->expect && !r->got_tm) {
        r->tm = *m;
        r->got_tm = true;
        if (r->hops) {
            r->hops[r->expect].tm_ns = r->rx_ns;
            r->hops[r->expect].tm_kernel_ns = sil_kernel_stamp_ns(rb->recv_utime, r->rt_offset_ns);
        }
    } else if (m->seq <= r->expect) { /* every frame before expect was answered already */
        r->n_dup++;
        note_anomaly(r, "duplicate (repeated or late) telemetry", m->seq);
    } else {
        r->n_future++;
        note_anomaly(r, "out-of-order telemetry", m->seq);
    }
}

static void on_ready(const lcm_recv_buf_t *rb, const char *ch, const sil_ready_t *m, void *u)
{
    run_t *r = u;
    if (m->run_id != r->run_id || r->got_ready) return;
    log_event(r, ch, rb->data, (int)rb->data_size);
    r->ready = *m;
    r->got_ready = true;
}

static void on_stats(const lcm_recv_buf_t *rb, const char *ch, const sil_ctl_stats_t *m, void *u)
{
    run_t *r = u;
    (void)rb;
    (void)ch; /* wall-clock figures: not logged (the log stays deterministic) */
    if (m->run_id != r->run_id) return;
    r->stats = *m;
    r->got_stats = true;
}

/* Every message is decoded by sil_msg.c's checked decoders; a rejected one is counted (a
   lockstep error: the peer is broken), never logged and never acted on. */
static void rejected(run_t *r, const char *ch, int verdict)
{
    r->n_rejected++;
    if (!r->first_anomaly[0])
        snprintf(r->first_anomaly, sizeof r->first_anomaly, "rejected message on %s: %s", ch,
                 sil_msg_verdict_name(verdict));
}

#define RAW_HANDLER(raw, type, decode, typed)                                           \
    static void raw(const lcm_recv_buf_t *rb, const char *ch, void *u)                  \
    {                                                                                   \
        type m;                                                                         \
        int v;                                                                          \
        ((run_t *)u)->rx_ns = sil_now_ns();                                             \
        v = decode(rb->data, (size_t)rb->data_size, &m);                                \
        if (v != SIL_MSG_OK) rejected(u, ch, v);                                        \
        else typed(rb, ch, &m, u);                                                      \
    }
RAW_HANDLER(raw_command, sil_command_t, sil_decode_command, on_command)
RAW_HANDLER(raw_telemetry, sil_telemetry_t, sil_decode_telemetry, on_telemetry)
RAW_HANDLER(raw_ready, sil_ready_t, sil_decode_ready, on_ready)
RAW_HANDLER(raw_stats, sil_ctl_stats_t, sil_decode_stats, on_stats)

/* ---- helpers --------------------------------------------------------------------------- */

static void fail(run_t *r, int status, const char *msg)
{
    if (r->error[0]) return;
    snprintf(r->error, sizeof r->error, "%s", msg);
    r->exit_status = status;
    r->failed_node = "sil-sim";
}

/* A failure the controller node caused (handshake, lockstep). */
static void fail_ctl(run_t *r, int status, const char *msg)
{
    if (r->error[0]) return;
    fail(r, status, msg);
    r->failed_node = "sil-ctl";
}

/* True (and the run failed) once a stop signal has arrived. */
static bool stopped(run_t *r, int64_t k)
{
    char msg[128];
    if (!g_stop_signal) return false;
    snprintf(msg, sizeof msg, "interrupted by signal %d (%s) at tick %lld", (int)g_stop_signal,
             g_stop_signal == SIGINT ? "SIGINT" : g_stop_signal == SIGTERM ? "SIGTERM" : "SIGHUP",
             (long long)k);
    fail(r, 1, msg);
    r->failed_node = NULL; /* whoever sent the signal knows why */
    return true;
}


static void publish_config(run_t *r, int8_t op, bool log)
{
    sil_config_t c;
    uint8_t buf[4096];
    int len;
    memset(&c, 0, sizeof c);
    c.op = op;
    c.run_id = r->run_id;
    c.cpg_enabled = r->sc.cpg_enabled ? 1 : 0;
    c.override_count = r->sc.n_override;
    for (int i = 0; i < r->sc.n_override; i++) {
        memcpy(c.override_name[i], r->sc.override_name[i], SIL_NAME_LEN);
        c.override_value[i] = r->sc.override_value[i];
    }
    len = sil_config_t_encoded_size(&c);
    if (len <= 0 || len > (int)sizeof buf || sil_config_t_encode(buf, 0, len, &c) < 0) return;
    lcm_publish(r->lcm, SIL_CH_CONFIG, buf, (unsigned)len);
    if (log) log_event(r, SIL_CH_CONFIG, buf, len);
}

/* Handle LCM messages until *flag is set or the deadline passes (returns false then).
 * Blocks in lcm_handle_timeout (select on LCM's notify pipe) until a message is queued: no
 * polling. Measured against polling for up to 2 ms (docs/sil.md "Round trip"): blocking is
 * faster on this 2-core host, idle or loaded, because a polling node holds a core that the
 * other node's LCM receive thread needs. */
static bool wait_flag(run_t *r, const bool *flag, int64_t deadline_ns)
{
    while (!*flag) {
        int64_t now = sil_now_ns(), left_ms;
        if (now >= deadline_ns || g_stop_signal) return false;
        left_ms = (deadline_ns - now + 999999) / 1000000;
        if (left_ms > 100) left_ms = 100; /* a stop signal is seen within 0.1 s at worst */
        if (lcm_handle_timeout(r->lcm_rx, (int)left_ms) < 0) return false;
    }
    return true;
}

static bool handshake(run_t *r)
{
    char msg[SIL_ERR_LEN];
    int64_t deadline = sil_now_ns() + (int64_t)(STARTUP_TIMEOUT_S * 1e9);
    r->log_ts_us = 0;
    publish_config(r, SIL_CONFIG_T_OP_CONFIGURE, true);
    while (!r->got_ready) {
        int64_t step = sil_now_ns() + (int64_t)CONFIG_REPEAT_MS * 1000000;
        if (step > deadline) step = deadline;
        if (!wait_flag(r, &r->got_ready, step)) {
            if (stopped(r, 0)) return false;
            if (sil_now_ns() >= deadline) {
                snprintf(msg, sizeof msg, "startup: the controller did not answer the configuration "
                         "within %g s (is sil-ctl running on %s?)", STARTUP_TIMEOUT_S, r->url);
                fail_ctl(r, 1, msg);
                return false;
            }
            publish_config(r, SIL_CONFIG_T_OP_CONFIGURE, false);
        }
    }
    if (r->ready.status >= 100 && r->ready.status - 100 < r->sc.n_override) {
        int i = r->ready.status - 100;
        if (r->sc.override_line[i] > 0)
            snprintf(msg, sizeof msg, "%s:%d: the controller does not know parameter '%s'",
                     r->sc.file, r->sc.override_line[i], r->sc.override_name[i]);
        else
            snprintf(msg, sizeof msg, "--set controller.%s: the controller does not know parameter "
                     "'%s'", r->sc.override_name[i], r->sc.override_name[i]);
        fail_ctl(r, 1, msg);
        return false;
    }
    if (r->ready.status != 0) {
        /* sil_scenario_finish ran ctl_init on these parameters already and accepted them:
           the controller node runs other firmware than this bench was built with */
        snprintf(msg, sizeof msg, "the controller rejected its configuration (ctl_init status %d), "
                 "which this bench's firmware accepts: is sil-ctl built from the same firmware?",
                 (int)r->ready.status);
        fail_ctl(r, 1, msg);
        return false;
    }
    if (r->ready.ctl_tick_us != SIL_TICK_US) {
        snprintf(msg, sizeof msg, "the controller's tick is %d us, the bench's %d us",
                 (int)r->ready.ctl_tick_us, SIL_TICK_US);
        fail_ctl(r, 1, msg);
        return false;
    }
    return true;
}

static void shutdown_ctl(run_t *r)
{
    int64_t deadline = sil_now_ns() + (int64_t)(SHUTDOWN_WAIT_S * 1e9);
    if (g_stop_signal || r->n_missed) { /* interrupted, or the controller stopped answering:
                                            tell it once, do not wait */
        publish_config(r, SIL_CONFIG_T_OP_SHUTDOWN, false);
        return;
    }
    while (!r->got_stats && sil_now_ns() < deadline) {
        int64_t step = sil_now_ns() + (int64_t)CONFIG_REPEAT_MS * 1000000;
        publish_config(r, SIL_CONFIG_T_OP_SHUTDOWN, false);
        (void)wait_flag(r, &r->got_stats, step < deadline ? step : deadline);
    }
}

static bool resolve_pushes(run_t *r)
{
    char msg[SIL_ERR_LEN], full[SIL_ERR_LEN + 256];
    for (int i = 0; i < r->sc.n_push; i++) {
        if (sil_push_resolve(r->sim.m, &r->sc, i, &r->push[i], msg, sizeof msg) != 0) {
            snprintf(full, sizeof full, "%s %s", msg, r->scene);
            fail(r, 2, full);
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

static void add_noise(run_t *r, ctl_sensors_t *s)
{
    const sil_scenario_t *sc = &r->sc;
    for (int i = 0; i < NAO_JOINT_COUNT; i++)
        s->joint_rad[i] += (float)(sc->noise_joint_rad * sil_rng_gauss(&r->rng));
    for (int i = 0; i < NAO_FSR_COUNT; i++) {
        double v = (double)s->fsr_n[i] + sc->noise_fsr_n * sil_rng_gauss(&r->rng);
        s->fsr_n[i] = (float)(v > 0.0 ? v : 0.0); /* a force sensor reads >= 0 */
    }
    for (int i = 0; i < 3; i++) s->acc_m_s2[i] += (float)(sc->noise_acc_m_s2 * sil_rng_gauss(&r->rng));
    for (int i = 0; i < 3; i++) s->gyro_rad_s[i] += (float)(sc->noise_gyro_rad_s * sil_rng_gauss(&r->rng));
    for (int i = 0; i < 2; i++)
        s->torso_angle_rad[i] += (float)(sc->noise_angle_rad * sil_rng_gauss(&r->rng));
}

static void inject_nan(const run_t *r, ctl_sensors_t *s)
{
    switch (r->sc.nan_field) {
    case SIL_NAN_JOINT: s->joint_rad[NAO_L_KNEE_PITCH] = NAN; break;
    case SIL_NAN_FSR: s->fsr_n[NAO_FSR_L_FL] = NAN; break;
    case SIL_NAN_ACC: s->acc_m_s2[0] = NAN; break;
    case SIL_NAN_GYRO: s->gyro_rad_s[0] = NAN; break;
    case SIL_NAN_ANGLE: s->torso_angle_rad[1] = NAN; break;
    case SIL_NAN_NONE: break;
    }
}

/* ---- faults ([faults]) ------------------------------------------------------------------ */

/* Mass scale and floor friction: edits of the loaded model (after the plant), then the
 * model's constants recomputed and the state reset. Returns false (r failed, status 2) if
 * mass_body is not a body of the model. */
static bool faults_setup_model(run_t *r)
{
    const sil_faults_t *f = &r->sc.faults;
    mjModel *m = r->sim.m;
    char msg[SIL_ERR_LEN];
    bool edited = false;
    if (f->mass_scale != 1.0) {
        int only = -1;
        if (f->mass_body[0]) {
            only = mj_name2id(m, mjOBJ_BODY, f->mass_body);
            if (only <= 0) { /* 0 is the world */
                if (f->mass_body_line > 0)
                    snprintf(msg, sizeof msg, "%s:%d: [faults] mass_body '%s' is not a body of %s",
                             r->sc.file, f->mass_body_line, f->mass_body, r->scene);
                else
                    snprintf(msg, sizeof msg, "--set faults.mass_body=%s: not a body of %s",
                             f->mass_body, r->scene);
                fail(r, 2, msg);
                return false;
            }
        }
        for (int b = 1; b < m->nbody; b++) {
            if (only >= 0 && b != only) continue;
            m->body_mass[b] *= f->mass_scale;
            for (int i = 0; i < 3; i++) m->body_inertia[3 * b + i] *= f->mass_scale;
        }
        edited = true;
    }
    if (f->floor_friction >= 0.0) {
        /* MuJoCo mixes two geoms' friction by the maximum unless one has the higher
           priority: the floor gets it, so its coefficient is the contact's (its condim,
           solref and solimp equal the robot's, docs/model.md "Contact") */
        int top = 0;
        for (int g = 0; g < m->ngeom; g++)
            if (m->geom_priority[g] > top) top = m->geom_priority[g];
        m->geom_friction[3 * r->sim.floor_geom] = f->floor_friction;
        m->geom_priority[r->sim.floor_geom] = top + 1;
        nao_sim_reset(&r->sim); /* the contacts of the start state take the new friction */
    }
    if (edited) {
        mj_setConst(m, r->sim.d); /* subtree masses, invweights, ... of the new masses */
        nao_sim_reset(&r->sim);
    }
    r->fault.total_mass_kg = 0.0;
    for (int b = 1; b < m->nbody; b++) r->fault.total_mass_kg += m->body_mass[b];
    return true;
}

/* The sensed frame's faults: a dead or stuck FSR cell, the IMU biases (after the noise). */
static void faults_sense(const run_t *r, ctl_sensors_t *s)
{
    const sil_faults_t *f = &r->sc.faults;
    if (f->fsr != SIL_FSR_OK)
        s->fsr_n[f->fsr_foot * NAO_FSR_PER_FOOT + f->fsr_cell] =
            f->fsr == SIL_FSR_DEAD ? 0.0f : (float)f->fsr_stuck_n;
    /* a zero bias leaves the value's bits alone (-0 + 0 would be +0) */
    for (int i = 0; i < 3; i++) {
        if (f->acc_bias_m_s2[i] != 0.0)
            s->acc_m_s2[i] = (float)((double)s->acc_m_s2[i] + f->acc_bias_m_s2[i]);
        if (f->gyro_bias_rad_s[i] != 0.0)
            s->gyro_rad_s[i] = (float)((double)s->gyro_rad_s[i] + f->gyro_bias_rad_s[i]);
    }
    for (int i = 0; i < 2; i++)
        if (f->torso_angle_bias_rad[i] != 0.0)
            s->torso_angle_rad[i] = (float)((double)s->torso_angle_rad[i] + f->torso_angle_bias_rad[i]);
}

/* Sensor latency n: frame k carries what was sensed at tick k - n (at tick 0 for the first
   n ticks); seq and mode_request stay tick k's. */
static void faults_delay(run_t *r, int64_t k, ctl_sensors_t *s)
{
    const int64_t n = r->sc.faults.sensor_latency_ticks, len = SIL_MAX_LATENCY_TICKS + 1;
    const int64_t src = k >= n ? k - n : 0;
    const uint32_t seq = s->seq;
    const uint8_t mode = s->mode_request;
    r->fault.hist[k % len] = *s;
    *s = r->fault.hist[src % len];
    s->seq = seq;
    s->mode_request = mode;
}

/* Command loss: true if tick k's command does not reach the servos. */
static bool faults_drop_command(run_t *r)
{
    if (r->sc.faults.command_loss_rate <= 0.0) return false;
    /* uniform in (0, 1]: rate 1 drops every command, rate 0 none */
    if (sil_rng_uniform(&r->fault.loss_rng) > r->sc.faults.command_loss_rate) return false;
    r->fault.commands_dropped++;
    return true;
}

/* [inject] garbage_s: malformed messages on both channels the controller listens to, just
   before the tick's frame (not logged: the log holds what the bench meant to send). */
static void inject_garbage(run_t *r, const uint8_t *sensor, int sensor_len)
{
    sil_config_t c;
    sil_command_t cmd;
    static uint8_t cbuf[4096], obuf[512];
    int clen, olen;
    memset(&c, 0, sizeof c);
    memset(&cmd, 0, sizeof cmd);
    c.op = SIL_CONFIG_T_OP_CONFIGURE;
    c.run_id = r->run_id;
    clen = sil_config_t_encoded_size(&c);
    olen = sil_command_t_encoded_size(&cmd);
    if (clen > (int)sizeof cbuf || olen > (int)sizeof obuf || sil_config_t_encode(cbuf, 0, clen, &c) < 0 ||
        sil_command_t_encode(obuf, 0, olen, &cmd) < 0)
        return;
    (void)sil_publish_garbage(r->lcm, SIL_CH_SENSOR, sensor, sensor_len, obuf, olen);
    (void)sil_publish_garbage(r->lcm, SIL_CH_CONFIG, cbuf, clen, sensor, sensor_len);
}

static void csv_num(FILE *f, double v, bool first)
{
    if (!first) fputc(',', f);
    if (isnan(v)) fputs("nan", f);
    else if (v == 0.0) fputc('0', f); /* no "-0" */
    else fprintf(f, "%.9g", v);
}

static void qpos_header(const mjModel *m, FILE *f)
{
    static const char *const free_sfx[] = {"x", "y", "z", "qw", "qx", "qy", "qz"};
    static const char *const ball_sfx[] = {"qw", "qx", "qy", "qz"};
    fputs("t_s", f);
    for (int j = 0; j < m->njnt; j++) {
        const char *name = mj_id2name(m, mjOBJ_JOINT, j);
        char fallback[32];
        if (!name || !name[0]) {
            snprintf(fallback, sizeof fallback, "joint%d", j);
            name = fallback;
        }
        if (m->jnt_type[j] == mjJNT_FREE)
            for (int i = 0; i < 7; i++) fprintf(f, ",%s_%s", name, free_sfx[i]);
        else if (m->jnt_type[j] == mjJNT_BALL)
            for (int i = 0; i < 4; i++) fprintf(f, ",%s_%s", name, ball_sfx[i]);
        else
            fprintf(f, ",%s", name);
    }
    fputc('\n', f);
}

/* ---- the run --------------------------------------------------------------------------- */

static bool finite_command(const sil_command_t *c)
{
    for (int i = 0; i < NAO_JOINT_COUNT; i++)
        if (!isfinite(c->joint_target_rad[i])) return false;
    return true;
}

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

static const int bad_warnings[] = {mjWARN_CONTACTFULL, mjWARN_CNSTRFULL, mjWARN_BADQPOS,
                                   mjWARN_BADQVEL, mjWARN_BADQACC, mjWARN_BADCTRL};
#define N_BAD_WARNINGS ((int)(sizeof bad_warnings / sizeof bad_warnings[0]))

static int64_t physics_warnings(const mjData *d)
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

/* Format and write the pending tick's ticks.csv and qpos.csv rows (buffered stdio: no flush
   per tick). Called just after the next sensor frame is published, so that the formatting
   overlaps the controller's turn, and once after the loop. */
static void write_rows(run_t *r, FILE *ticks, FILE *qpos)
{
    if (!r->row_pending) return;
    for (int c = 0; c < NCOLS; c++) csv_num(ticks, r->row[c], c == 0);
    fputc('\n', ticks);
    csv_num(qpos, r->row[COL_t_s], true);
    for (int j = 0; j < r->sim.m->nq; j++) csv_num(qpos, r->row_qpos[j], false);
    fputc('\n', qpos);
    r->row_pending = false;
}

/* Wait for the answers to frame k (*flag: got_cmd or got_tm) until the lockstep deadline;
   false (and the run failed) if they do not come. */
static bool wait_answer(run_t *r, const bool *flag, int64_t k, int64_t deadline)
{
    char msg[SIL_ERR_LEN];
    if (wait_flag(r, flag, deadline)) return true;
    if (stopped(r, k)) return false;
    r->n_missed++;
    snprintf(msg, sizeof msg, "lockstep timeout: no %s answering sensor frame %lld "
             "(t = %.2f s) within %g s; the controller stopped answering",
             !r->got_cmd && !r->got_tm ? "command or telemetry"
             : !r->got_cmd ? "command" : "telemetry",
             (long long)k, (double)k * TICK_S, r->sc.timeout_s);
    fail_ctl(r, 1, msg);
    return false;
}

/* The telemetry answering frame k (normally queued already: the controller publishes it just
   after the command) into the pending row; false if it does not come. */
static bool take_telemetry(run_t *r, int64_t k, int64_t deadline)
{
    double *row = r->row;
    const sil_telemetry_t *tm = &r->tm;
    int64_t t0 = sil_now_ns();
    bool ok = wait_answer(r, &r->got_tm, k, deadline);
    int64_t t1 = sil_now_ns();
    r->ns_lcm += t1 - t0;
    if (r->hops) r->hops[k].tm_wait_ns = t1 - t0;
    if (!ok) return false;
    row[COL_zmp_x_m] = tm->zmp_m[0];
    row[COL_zmp_y_m] = tm->zmp_m[1];
    row[COL_pog_x_m] = tm->pog_m[0];
    row[COL_pog_y_m] = tm->pog_m[1];
    row[COL_dz_x_m] = tm->dead_zone_m[0];
    row[COL_dz_y_m] = tm->dead_zone_m[1];
    row[COL_fc_raw_x_n] = tm->contact_force_raw_n[0];
    row[COL_fc_raw_y_n] = tm->contact_force_raw_n[1];
    row[COL_fc_x_n] = tm->contact_force_n[0];
    row[COL_fc_y_n] = tm->contact_force_n[1];
    row[COL_feed_x] = tm->feed[0];
    row[COL_feed_y] = tm->feed[1];
    row[COL_cpg_x] = tm->cpg_out[0];
    row[COL_cpg_y] = tm->cpg_out[1];
    row[COL_pelvis_dx_m] = tm->pelvis_shift_m[0];
    row[COL_pelvis_dy_m] = tm->pelvis_shift_m[1];
    row[COL_hip_dpitch_rad] = tm->hip_offset_rad[0];
    row[COL_hip_droll_rad] = tm->hip_offset_rad[1];
    row[COL_pulse_phase_x] = tm->pulse_phase[0];
    row[COL_pulse_phase_y] = tm->pulse_phase[1];
    row[COL_posture_phase] = tm->posture_phase;
    row[COL_support] = tm->support;
    row[COL_ctl_com_x_m] = tm->com_m[0];
    row[COL_ctl_com_y_m] = tm->com_m[1];
    row[COL_ctl_com_z_m] = tm->com_m[2];
    r->row_pending = true;
    return true;
}

static void run_loop(run_t *r, FILE *ticks, FILE *qpos)
{
    const mjModel *m = r->sim.m;
    mjData *d = r->sim.d;
    int64_t req_tick = sil_ticks_of(r->sc.support_request_s), nan_tick = -1, garbage_tick = -1;
    int enc_len;
    uint8_t buf[1024];
    char msg[SIL_ERR_LEN];
    float last_targets[NAO_JOINT_COUNT];
    bool have_targets = false;
    if (r->sc.nan_s >= 0.0) nan_tick = sil_ticks_of(r->sc.nan_s);
    if (r->sc.garbage_s >= 0.0) garbage_tick = sil_ticks_of(r->sc.garbage_s);
    for (int64_t k = 0; k < r->ticks_planned; k++) {
        ctl_sensors_t s;
        sil_sensor_t out;
        double *row = r->row, rpy[3], com[3], cop[2], fz = 0.0, fpush[3], imu_angle[2];
        int64_t t0, t1, t2, tw, deadline;
        int mode = CTL_MODE_DOUBLE;
        bool drop;
        if (stopped(r, k)) return;
        r->log_ts_us = k * SIL_TICK_US;
        /* sensors at t_k */
        t0 = sil_now_ns();
        memset(&s, 0, sizeof s);
        nao_sim_sense(&r->sim, &s);
        r->ns_physics += sil_now_ns() - t0;
        if (r->sc.support == SIL_SUPPORT_LEFT && k >= req_tick) mode = CTL_MODE_LEFT_SUPPORT;
        if (r->sc.support == SIL_SUPPORT_RIGHT && k >= req_tick) mode = CTL_MODE_RIGHT_SUPPORT;
        s.seq = (uint32_t)k;
        s.mode_request = (uint8_t)mode;
        if (r->sc.noise_enabled) add_noise(r, &s);
        faults_sense(r, &s);
        if (r->sc.one_hip_yaw_pitch) s.joint_rad[NAO_R_HIP_YAW_PITCH] = s.joint_rad[NAO_L_HIP_YAW_PITCH];
        if (k == nan_tick) inject_nan(r, &s);
        imu_angle[0] = s.torso_angle_rad[0]; /* the row's IMU columns: as sensed at t_k */
        imu_angle[1] = s.torso_angle_rad[1];
        if (r->sc.faults.sensor_latency_ticks > 0) faults_delay(r, k, &s);
        sil_sensor_from_ctl(&s, k * SIL_TICK_US, &out);
        out.seq = k;
        enc_len = sil_sensor_t_encoded_size(&out);
        /* publish and wait for the answer */
        t1 = sil_now_ns();
        r->expect = k;
        r->got_cmd = r->got_tm = false;
        if (enc_len <= 0 || enc_len > (int)sizeof buf || sil_sensor_t_encode(buf, 0, enc_len, &out) < 0) {
            fail(r, 1, "cannot encode the sensor frame");
            return;
        }
        if (k == garbage_tick) inject_garbage(r, buf, enc_len);
        if (r->hops) r->hops[k].pub_ns = sil_now_ns();
        lcm_publish(r->lcm, SIL_CH_SENSOR, buf, (unsigned)enc_len);
        if (r->hops) r->hops[k].sent_ns = sil_now_ns();
        log_event(r, SIL_CH_SENSOR, buf, enc_len);
        /* while the controller works: the previous tick's rows (bench time, not transport) */
        tw = sil_now_ns();
        write_rows(r, ticks, qpos);
        tw = sil_now_ns() - tw;
        /* the command; the telemetry is taken after the physics step (take_telemetry) */
        deadline = t1 + (int64_t)(r->sc.timeout_s * 1e9);
        if (!wait_answer(r, &r->got_cmd, k, deadline)) return;
        t2 = sil_now_ns();
        r->ns_lcm += t2 - t1 - tw;
        if (r->hops) r->hops[k].done_ns = t2;
        /* controller status */
        {
            int32_t st = r->cmd.status;
            int slot = st >= 0 && st <= CTL_ERR_IK_UNREACHABLE ? st : CTL_ERR_IK_UNREACHABLE + 1;
            r->status_count[slot]++;
            if (st != 0 && r->first_err_tick < 0) {
                r->first_err_tick = k;
                r->first_err_status = st;
            }
        }
        /* apply (unless [faults] command loss drops it: the servos keep their targets) */
        drop = faults_drop_command(r);
        if (finite_command(&r->cmd)) {
            if (!drop) {
                memcpy(last_targets, r->cmd.joint_target_rad, sizeof last_targets);
                have_targets = true;
                nao_sim_command(&r->sim, r->cmd.joint_target_rad);
            }
        } else {
            r->n_nonfinite++;
            if (!r->first_anomaly[0])
                snprintf(r->first_anomaly, sizeof r->first_anomaly,
                         "non-finite joint target in the command answering seq %lld", (long long)k);
            if (have_targets && !drop) nao_sim_command(&r->sim, last_targets);
        }
        apply_pushes(r, k, fpush);
        /* the tick's row: true state at t_k, what was sent, what was answered */
        nao_sim_torso_rpy(&r->sim, rpy);
        nao_sim_com(&r->sim, com);
        if (!nao_sim_contact_cop(&r->sim, cop, &fz)) cop[0] = cop[1] = NAN;
        row[COL_t_s] = (double)k * TICK_S;
        row[COL_seq] = (double)k;
        row[COL_status] = r->cmd.status;
        for (int j = 0; j < 3; j++) row[COL_push_fx_n + j] = fpush[j];
        row[COL_torso_roll_rad] = rpy[0];
        row[COL_torso_pitch_rad] = rpy[1];
        row[COL_torso_yaw_rad] = rpy[2];
        {
            double c = d->xmat[9 * r->sim.torso_body + 8];
            row[COL_torso_tilt_rad] = acos(c > 1.0 ? 1.0 : c < -1.0 ? -1.0 : c);
        }
        for (int j = 0; j < 3; j++) row[COL_com_x_m + j] = com[j];
        row[COL_cop_x_m] = cop[0];
        row[COL_cop_y_m] = cop[1];
        row[COL_contact_fz_n] = fz;
        row[COL_lfoot_fz_n] = nao_sim_foot_force(&r->sim, NAO_SIDE_LEFT);
        row[COL_rfoot_fz_n] = nao_sim_foot_force(&r->sim, NAO_SIDE_RIGHT);
        {
            const double *pl = d->site_xpos + 3 * r->sim.sole_site[NAO_SIDE_LEFT];
            const double *pr = d->site_xpos + 3 * r->sim.sole_site[NAO_SIDE_RIGHT];
            row[COL_lfoot_x_m] = pl[0];
            row[COL_lfoot_y_m] = pl[1];
            row[COL_lfoot_z_m] = pl[2];
            row[COL_rfoot_x_m] = pr[0];
            row[COL_rfoot_y_m] = pr[1];
            row[COL_rfoot_z_m] = pr[2];
        }
        row[COL_mode_request] = mode;
        row[COL_imu_roll_rad] = imu_angle[0];
        row[COL_imu_pitch_rad] = imu_angle[1];
        memcpy(r->row_qpos, d->qpos, (size_t)m->nq * sizeof *d->qpos);
        detect(r, k, row);
        r->ticks_done = k + 1;
        if (r->fell && r->sc.stop_on_fall) {
            (void)take_telemetry(r, k, deadline);
            break;
        }
        /* advance 10 ms: on the command alone, the telemetry only fills the row */
        t0 = sil_now_ns();
        nao_sim_step_tick(&r->sim);
        r->ns_physics += sil_now_ns() - t0;
        if (!take_telemetry(r, k, deadline)) {
            r->ticks_done = k; /* its row is incomplete: not written */
            return;
        }
        /* MuJoCo resets the state by itself on a bad qpos/qvel/qacc and drops contacts or
           constraints when its buffers are full: either would silently falsify the run */
        if (physics_warnings(d) > r->physics_warnings) {
            r->physics_warnings = physics_warnings(d);
            snprintf(msg, sizeof msg, "physics: MuJoCo warning during the tick from t = %.2f s "
                     "(%s); the simulation is not trustworthy from here", (double)k * TICK_S,
                     physics_warning_text(d));
            fail(r, 1, msg);
            return;
        }
    }
    if (r->n_dup || r->n_future || r->n_nonfinite || r->n_rejected) {
        snprintf(msg, sizeof msg, "lockstep errors: %lld duplicate, %lld out-of-order answers, "
                 "%lld non-finite commands, %lld rejected messages; first: %s", (long long)r->n_dup,
                 (long long)r->n_future, (long long)r->n_nonfinite, (long long)r->n_rejected,
                 r->first_anomaly);
        fail_ctl(r, 1, msg);
    }
}

static void json_opt(FILE *f, bool have, double v)
{
    if (have) sil_json_num(f, v);
    else fputs("null", f);
}

static void write_run_json(run_t *r, FILE *f)
{
    static const char *const status_names[] = {
        "CTL_OK", "CTL_ERR_PARAMS", "CTL_ERR_SENSOR_NONFINITE", "CTL_ERR_SENSOR_RANGE",
        "CTL_ERR_SEQ_SKIP", "CTL_ERR_SEQ_REPEAT", "CTL_ERR_MODE", "CTL_ERR_IK_UNREACHABLE", "other"};
    double sim_s = (double)r->ticks_done * TICK_S, loop_s = (double)r->ns_loop * 1e-9;
    double ctl_s = r->got_stats ? (double)r->stats.ctl_step_ns * 1e-9 : NAN;
    double node_s = r->got_stats ? (double)r->stats.node_ns * 1e-9 : NAN;
    /* ctl_step runs inside every round trip; the rest of the round trip is the transport
       (encode, send, wake-ups, receive, decode in both nodes) */
    double lcm_s = (double)r->ns_lcm * 1e-9 - (r->got_stats ? ctl_s : 0.0);
    double phys_s = (double)r->ns_physics * 1e-9;
    int64_t errors = 0;
    for (int i = 1; i <= CTL_ERR_IK_UNREACHABLE + 1; i++) errors += r->status_count[i];
    fprintf(f, "{\n  \"ok\": %s,\n  \"error\": ", r->exit_status == 0 ? "true" : "false");
    if (r->error[0]) sil_json_str(f, r->error);
    else fputs("null", f);
    fprintf(f, ",\n  \"exit_status\": %d,\n  \"failed_node\": ", r->exit_status);
    if (r->exit_status != 0 && r->failed_node) sil_json_str(f, r->failed_node);
    else fputs("null", f);
    fputs(",\n  \"scenario\": ", f);
    sil_scenario_json(&r->sc, f);
    fputs(",\n  \"model\": ", f);
    sil_json_str(f, r->scene);
    fputs(",\n  \"lcm_url\": ", f);
    sil_json_str(f, r->url);
    fputs(",\n  \"lcm_url_up\": ", f); /* where the answers came (--lcm-up), null: lcm_url */
    if (r->url_up) sil_json_str(f, r->url_up);
    else fputs("null", f);
    fputs(",\n  \"transport\": ", f);
    sil_json_str(f, r->inproc ? "inproc" : "udpm");
    fprintf(f, ",\n  \"run_id\": \"%016llx\",\n  \"tick_s\": 0.01,\n  \"ticks\": %lld,\n"
               "  \"ticks_planned\": %lld,\n  \"sim_time_s\": ",
            (unsigned long long)r->run_id, (long long)r->ticks_done, (long long)r->ticks_planned);
    sil_json_num(f, sim_s);
    fprintf(f, ",\n  \"lockstep\": {\"missed\": %lld, \"duplicate\": %lld, "
               "\"out_of_order\": %lld, \"nonfinite_command\": %lld, \"rejected\": %lld, "
               "\"timeout_s\": ",
            (long long)r->n_missed, (long long)r->n_dup, (long long)r->n_future,
            (long long)r->n_nonfinite, (long long)r->n_rejected);
    sil_json_num(f, r->sc.timeout_s);
    fprintf(f, "},\n  \"physics_warnings\": %lld", (long long)r->physics_warnings);
    if (sil_faults_active(&r->sc.faults)) { /* what the faults did (only with a fault) */
        fprintf(f, ",\n  \"faults\": {\"commands_dropped\": %lld, \"total_mass_kg\": ",
                (long long)r->fault.commands_dropped);
        sil_json_num(f, r->fault.total_mass_kg);
        fputs("}", f);
    }
    fprintf(f, ",\n  \"ticks_missed\": %lld,\n  \"lockstep_errors\": %lld,\n"
               "  \"controller\": {\"error_ticks\": %lld, \"first_error_tick\": ",
            (long long)r->n_missed,
            (long long)(r->n_missed + r->n_dup + r->n_future + r->n_nonfinite + r->n_rejected),
            (long long)errors);
    if (r->first_err_tick >= 0)
        fprintf(f, "%lld, \"first_error_status\": \"%s\"", (long long)r->first_err_tick,
                status_names[r->first_err_status >= 0 && r->first_err_status <= CTL_ERR_IK_UNREACHABLE
                                 ? r->first_err_status : CTL_ERR_IK_UNREACHABLE + 1]);
    else
        fputs("null, \"first_error_status\": null", f);
    fputs(", \"status_counts\": {", f);
    for (int i = 0; i <= CTL_ERR_IK_UNREACHABLE + 1; i++)
        fprintf(f, "%s\"%s\": %lld", i ? ", " : "", status_names[i], (long long)r->status_count[i]);
    fputs("}, \"frames_handled\": ", f);
    if (r->got_stats) fprintf(f, "%lld", (long long)r->stats.frames);
    else fputs("null", f);
    fputs(", \"rejected_messages\": ", f);
    if (r->got_stats) fprintf(f, "%lld", (long long)r->stats.rejected);
    else fputs("null", f);
    fprintf(f, "},\n  \"fell\": %s,\n  \"fell_time_s\": ", r->fell ? "true" : "false");
    json_opt(f, r->fell, r->fell_t_s);
    fputs(",\n  \"fall_reason\": ", f);
    if (r->fall_reason) sil_json_str(f, r->fall_reason);
    else fputs("null", f);
    fputs(",\n  \"swing_foot\": ", f);
    if (r->swing >= 0) sil_json_str(f, r->swing == NAO_SIDE_LEFT ? "left" : "right");
    else fputs("null", f);
    fputs(",\n  \"swing_foot_liftoff_time_s\": ", f);
    json_opt(f, r->lifted, r->liftoff_t_s);
    fprintf(f, ",\n  \"swing_foot_touchdown\": %s,\n  \"swing_foot_touchdown_time_s\": ",
            r->touchdown ? "true" : "false");
    json_opt(f, r->touchdown, r->touchdown_t_s);
    fputs(",\n  \"real_time_factor\": ", f);
    sil_json_num(f, loop_s > 0.0 ? sim_s / loop_s : NAN);
    fputs(",\n  \"wall_time_s\": {\"loop\": ", f);
    sil_json_num(f, loop_s);
    fputs(", \"physics\": ", f);
    sil_json_num(f, phys_s);
    fputs(", \"lcm\": ", f);
    sil_json_num(f, lcm_s);
    fputs(", \"controller\": ", f);
    sil_json_num(f, ctl_s);
    fputs(", \"controller_node\": ", f);
    sil_json_num(f, node_s);
    fputs(", \"bench\": ", f);
    sil_json_num(f, loop_s - phys_s - (double)r->ns_lcm * 1e-9);
    fputs(", \"startup\": ", f);
    sil_json_num(f, (double)r->ns_startup * 1e-9);
    fputs("},\n  \"transport_hops_us\": ", f);
    if (r->hops)
        sil_hops_json(f, r->hops, r->ticks_done, r->ctl_hops, r->n_ctl_hops, !r->inproc);
    else
        fputs("null", f);
    fputs(",\n  \"physics_us_per_tick\": {", f);
    {
        static const struct { int t; const char *name; } st[] = {
            {mjTIMER_STEP, "step"}, {mjTIMER_POS_KINEMATICS, "kinematics"},
            {mjTIMER_POS_INERTIA, "inertia"}, {mjTIMER_POS_COLLISION, "collision"},
            {mjTIMER_POS_MAKE, "make_constraints"}, {mjTIMER_POS_PROJECT, "project_constraints"},
            {mjTIMER_VELOCITY, "velocity"}, {mjTIMER_ACTUATION, "actuation"},
            {mjTIMER_ACCELERATION, "acceleration"}, {mjTIMER_CONSTRAINT, "constraint_solve"}};
        double nt = r->ticks_done > 0 ? (double)r->ticks_done : 1.0;
        for (size_t i = 0; i < sizeof st / sizeof st[0]; i++) {
            fprintf(f, "%s\"%s\": ", i ? ", " : "", st[i].name);
            sil_json_num(f, r->mj_us[st[i].t] / nt);
        }
        fprintf(f, ", \"steps_per_tick\": ");
        sil_json_num(f, (double)r->mj_steps / nt);
    }
    fputs("},\n  \"cpu_time_s\": {\"simulator\": ", f);
    sil_json_num(f, (double)r->cpu_loop_ns * 1e-9);
    fputs(", \"controller_node\": ", f);
    sil_json_num(f, r->got_stats ? (double)r->stats.cpu_ns * 1e-9 : NAN);
    fputs("},\n  \"cpu_real_time_factor\": ", f);
    sil_json_num(f, r->got_stats && r->cpu_loop_ns + r->stats.cpu_ns > 0
                        ? sim_s / ((double)(r->cpu_loop_ns + r->stats.cpu_ns) * 1e-9) : NAN);
    fputs(",\n  \"wall_time_note\": \"wall-clock and CPU figures (wall_time_s, cpu_time_s and the two "
          "real-time factors) are the only non-deterministic values of a run; lcm = round trips minus the time inside ctl_step "
          "(transport, wake-ups, encode/decode in both nodes)\",\n  \"outputs\": [\"ticks.csv\", \"qpos.csv\", \"run.log.lcm\", "
          "\"run.json\"]\n}\n", f);
}

static int usage(void)
{
    fprintf(stderr, "usage: sil-sim SCENARIO.ini [--set section.key=value ...] [--out DIR] "
                    "[--scene XML] [--lcm URL [--lcm-up URL] | --inproc] [--check] [--quiet] [--out-label DIR] "
                    "[--hops FILE]\n");
    return 2;
}

static int twice(const char *opt)
{
    fprintf(stderr, "sil-sim: %s given twice: give it once\n", opt);
    return 2;
}

int main(int argc, char **argv)
{
    static run_t r; /* large: static storage, owned by main */
    const char *path = NULL, *sets[MAX_SETS];
    int n_sets = 0;
    bool check_only = false, scene_set = false, lcm_set = false;
    char err[SIL_ERR_LEN], outbuf[512];
    sil_afile_t fticks, fqpos, fjson;
    r.scene = "models/scene.xml";
    r.url = SIL_DEFAULT_LCM_URL;
    r.out_dir = NULL;
    r.swing = -1;
    r.first_err_tick = -1;
    r.ns_total_start = sil_now_ns();
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--set") == 0 && i + 1 < argc) {
            if (n_sets == MAX_SETS) return usage();
            sets[n_sets++] = argv[++i];
        } else if (strcmp(argv[i], "--out") == 0 && i + 1 < argc) {
            if (r.out_dir) return twice("--out");
            r.out_dir = argv[++i];
        } else if (strcmp(argv[i], "--scene") == 0 && i + 1 < argc) {
            if (scene_set) return twice("--scene");
            scene_set = true;
            r.scene = argv[++i];
        } else if (strcmp(argv[i], "--lcm") == 0 && i + 1 < argc) {
            if (lcm_set) return twice("--lcm");
            lcm_set = true;
            r.url = argv[++i];
        }
        else if (strcmp(argv[i], "--inproc") == 0) r.inproc = true;
        else if (strcmp(argv[i], "--check") == 0) check_only = true;
        else if (strcmp(argv[i], "--quiet") == 0) r.quiet = true;
        else if (strcmp(argv[i], "--out-label") == 0 && i + 1 < argc) r.out_label = argv[++i];
        else if (strcmp(argv[i], "--hops") == 0 && i + 1 < argc) r.hops_path = argv[++i];
        else if (strcmp(argv[i], "--lcm-up") == 0 && i + 1 < argc) r.url_up = argv[++i];
        else if (argv[i][0] == '-' || path) return usage();
        else path = argv[i];
    }
    if (!path) return usage();
    if (r.inproc && r.url_up) {
        fprintf(stderr, "sil-sim: --inproc and --lcm-up: give one\n");
        return 2;
    }
    if (r.inproc && lcm_set) {
        fprintf(stderr, "sil-sim: --inproc and --lcm: give one (--inproc uses memq://)\n");
        return 2;
    }
    if (r.inproc) r.url = "memq://";
    if (sil_scenario_load(&r.sc, path, err, sizeof err) != 0) {
        fprintf(stderr, "sil-sim: %s\n", err);
        return 2;
    }
    if (sil_scenario_sets(&r.sc, sets, n_sets, err, sizeof err) != 0) {
        fprintf(stderr, "sil-sim: %s\n", err);
        return 2;
    }
    if (sil_scenario_finish(&r.sc, err, sizeof err) != 0) {
        fprintf(stderr, "sil-sim: %s\n", err);
        return 2;
    }
    if (!r.out_dir) {
        snprintf(outbuf, sizeof outbuf, "build/sil/%s", r.sc.name);
        r.out_dir = outbuf;
    }
    if (nao_sim_open(&r.sim, r.scene, err, (int)sizeof err) != 0) {
        fprintf(stderr, "sil-sim: %s\n", err);
        return 2;
    }
    if (nao_sim_set_plant(&r.sim, &r.sc.plant, err, (int)sizeof err) != 0) {
        fprintf(stderr, "sil-sim: %s: [model] %s\n", r.sc.file, err);
        nao_sim_close(&r.sim);
        return 2;
    }
    if (!faults_setup_model(&r)) {
        fprintf(stderr, "sil-sim: %s\n", r.error);
        nao_sim_close(&r.sim);
        return 2;
    }
    r.physics_warnings = physics_warnings(r.sim.d); /* fail on any new one */
    if (!resolve_pushes(&r)) {
        fprintf(stderr, "sil-sim: %s\n", r.error);
        nao_sim_close(&r.sim);
        return 2;
    }
    if (check_only) { /* scenario, overrides and the model's sites/bodies are valid */
        sil_scenario_json(&r.sc, stdout);
        fputc('\n', stdout);
        nao_sim_close(&r.sim);
        return 0;
    }
    if (r.sc.support == SIL_SUPPORT_LEFT) r.swing = NAO_SIDE_RIGHT;
    if (r.sc.support == SIL_SUPPORT_RIGHT) r.swing = NAO_SIDE_LEFT;
    sil_rng_init(&r.rng, r.sc.noise_seed);
    sil_rng_init(&r.fault.loss_rng, r.sc.faults.command_loss_seed);
    r.run_id = (int64_t)sil_scenario_hash(&r.sc);
    r.ticks_planned = sil_ticks_of(r.sc.duration_s);
    if (sil_netns_check(r.url, err, sizeof err) != 0 ||
        (r.url_up && sil_netns_check(r.url_up, err, sizeof err) != 0)) {
        fprintf(stderr, "sil-sim: %s\n", err);
        nao_sim_close(&r.sim);
        return 1;
    }
    if (sil_mkdirs(r.out_dir) != 0) {
        fprintf(stderr, "sil-sim: %s: cannot create the output folder\n", r.out_dir);
        return 2;
    }
    if (sil_afile_open(&fticks, r.out_dir, "ticks.csv", err, sizeof err)) {
        fprintf(stderr, "sil-sim: %s\n", err);
        return 2;
    }
    if (sil_afile_open(&fqpos, r.out_dir, "qpos.csv", err, sizeof err)) {
        fprintf(stderr, "sil-sim: %s\n", err);
        sil_afile_abort(&fticks);
        return 2;
    }
    snprintf(r.log_path, sizeof r.log_path, "%s/run.log.lcm", r.out_dir);
    snprintf(r.log_tmp, sizeof r.log_tmp, "%s.tmp", r.log_path);
    r.log = lcm_eventlog_create(r.log_tmp, "w");
    if (!r.log) {
        fprintf(stderr, "sil-sim: %s: cannot create the LCM log\n", r.log_tmp);
        sil_afile_abort(&fticks);
        sil_afile_abort(&fqpos);
        return 2;
    }
    {
        /* 1 MiB stdio buffers: the outputs go to the page cache in a few large writes, not a
           4 KiB write() every other tick in the loop (none is flushed per tick) */
        static char bticks[1 << 20], bqpos[1 << 20], blog[1 << 20];
        setvbuf(fticks.f, bticks, _IOFBF, sizeof bticks);
        setvbuf(fqpos.f, bqpos, _IOFBF, sizeof bqpos);
        setvbuf(r.log->f, blog, _IOFBF, sizeof blog);
    }
    for (int c = 0; c < NCOLS; c++) fprintf(fticks.f, "%s%s", c ? "," : "", col_names[c]);
    fputc('\n', fticks.f);
    qpos_header(r.sim.m, fqpos.f);
    r.lcm = lcm_create(r.url);
    r.lcm_rx = r.url_up && r.lcm ? lcm_create(r.url_up) : r.lcm;
    if (!r.lcm || !r.lcm_rx) {
        fprintf(stderr, "sil-sim: cannot open LCM at %s (inside the bench's network namespace? "
                        "see docs/sil.md)\n", r.lcm ? r.url_up : r.url);
        if (r.lcm) lcm_destroy(r.lcm);
        sil_afile_abort(&fticks);
        sil_afile_abort(&fqpos);
        lcm_eventlog_destroy(r.log);
        remove(r.log_tmp);
        nao_sim_close(&r.sim);
        return 1;
    }
    {
        struct sigaction sa;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_stop_signal; /* no SA_RESTART: a blocking wait returns at once */
        sigemptyset(&sa.sa_mask);
        sigaction(SIGINT, &sa, NULL);
        sigaction(SIGTERM, &sa, NULL);
        sigaction(SIGHUP, &sa, NULL);
    }
    lcm_subscribe(r.lcm_rx, SIL_CH_COMMAND, raw_command, &r);
    lcm_subscribe(r.lcm_rx, SIL_CH_TELEMETRY, raw_telemetry, &r);
    lcm_subscribe(r.lcm_rx, SIL_CH_READY, raw_ready, &r);
    lcm_subscribe(r.lcm_rx, SIL_CH_STATS, raw_stats, &r);
    if (r.inproc) {
        static sil_ctl_node_t ctl; /* large (the controller state): static storage */
        sil_ctl_node_attach(&ctl, r.lcm, true, true);
        r.ctl = &ctl;
    }
    r.rt_offset_ns = sil_realtime_offset_ns();
    r.hops = r.ticks_planned > 0 ? calloc((size_t)r.ticks_planned, sizeof *r.hops) : NULL;
    r.row_qpos = calloc((size_t)(r.sim.m->nq > 0 ? r.sim.m->nq : 1), sizeof *r.row_qpos);
    if (!r.row_qpos) {
        fprintf(stderr, "sil-sim: out of memory\n");
        return 1;
    }
    mjcb_time = mj_clock_us;
    if (handshake(&r)) {
        int64_t t0 = sil_now_ns(), c0 = sil_cpu_ns();
        r.ns_startup = t0 - r.ns_total_start;
        for (int i = 0; i < mjNTIMER; i++) r.sim.d->timer[i].duration = 0, r.sim.d->timer[i].number = 0;
        run_loop(&r, fticks.f, fqpos.f);
        write_rows(&r, fticks.f, fqpos.f);
        r.ns_loop = sil_now_ns() - t0;
        for (int i = 0; i < mjNTIMER; i++) r.mj_us[i] = r.sim.d->timer[i].duration;
        r.mj_steps = r.sim.d->timer[mjTIMER_STEP].number;
        r.cpu_loop_ns = sil_cpu_ns() - c0;
    }
    shutdown_ctl(&r);
    if (r.ctl) { /* --inproc: the controller node's records are in this process */
        r.ctl_hops = r.ctl->hops;
        r.n_ctl_hops = r.ctl->n_hops;
    } else if (r.hops_path) {
        if (r.got_stats) r.n_ctl_hops = sil_ctl_hops_read(r.hops_path, &r.ctl_hops);
        if (r.n_ctl_hops < 0) r.n_ctl_hops = 0;
        remove(r.hops_path);
    }
    if (r.lcm_rx != r.lcm) lcm_destroy(r.lcm_rx);
    lcm_destroy(r.lcm);
    lcm_eventlog_destroy(r.log);
    r.log = NULL;
    if (rename(r.log_tmp, r.log_path) != 0) fail(&r, 1, "cannot rename the LCM log into place");
    if (sil_afile_commit(&fticks, err, sizeof err) || sil_afile_commit(&fqpos, err, sizeof err))
        fail(&r, 1, err);
    if (sil_afile_open(&fjson, r.out_dir, "run.json", err, sizeof err) == 0) {
        write_run_json(&r, fjson.f);
        if (sil_afile_commit(&fjson, err, sizeof err)) fail(&r, 1, err);
    } else {
        fail(&r, 1, err);
    }
    nao_sim_close(&r.sim);
    if (r.exit_status != 0) {
        fprintf(stderr, "sil-sim: %s: FAILED: %s\n", r.sc.name, r.error);
        return r.exit_status;
    }
    if (!r.quiet) {
        double sim_s = (double)r.ticks_done * TICK_S, loop_s = (double)r.ns_loop * 1e-9;
        fprintf(stderr, "sil-sim: %s: %lld ticks (%.2f s) in %.3f s wall, %.1fx real time; fell: %s; "
                        "swing-foot touchdown: %s -> %s\n", r.sc.name, (long long)r.ticks_done, sim_s,
                loop_s, loop_s > 0 ? sim_s / loop_s : 0.0, r.fell ? "yes" : "no",
                r.swing < 0 ? "n/a" : r.touchdown ? "yes" : "no", r.out_label ? r.out_label : r.out_dir);
    }
    return 0;
}
