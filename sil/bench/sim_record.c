/* The run record: ticks.csv and qpos.csv rows (sim_record.h) and run.json, the run's verdict
 * and figures (docs/sil.md "Outputs"). */
#define _POSIX_C_SOURCE 200809L
#include "sim_record.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sim_run.h"

#define COL_NAME(n) #n,
static const char *const col_names[NCOLS] = {TICK_COLUMNS(COL_NAME)};

/* ---- ticks.csv, qpos.csv ------------------------------------------------------------------ */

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

int sim_rows_open(sim_rows_t *w, const mjModel *m, const char *dir)
{
    /* 1 MiB stdio buffers: the outputs go to the page cache in a few large writes, not a
       4 KiB write() every other tick in the loop (none is flushed per tick) */
    static char bticks[1 << 20], bqpos[1 << 20];
    char err[SIL_ERR_LEN];
    if (sil_afile_open(&w->ticks, dir, "ticks.csv", err, sizeof err)) {
        fprintf(stderr, "sil-sim: %s\n", err);
        return 2;
    }
    if (sil_afile_open(&w->qpos, dir, "qpos.csv", err, sizeof err)) {
        fprintf(stderr, "sil-sim: %s\n", err);
        sil_afile_abort(&w->ticks);
        return 2;
    }
    setvbuf(w->ticks.f, bticks, _IOFBF, sizeof bticks);
    setvbuf(w->qpos.f, bqpos, _IOFBF, sizeof bqpos);
    for (int c = 0; c < NCOLS; c++) fprintf(w->ticks.f, "%s%s", c ? "," : "", col_names[c]);
    fputc('\n', w->ticks.f);
    qpos_header(m, w->qpos.f);
    w->nq = m->nq;
    return 0;
}

void sim_rows_state(sim_rows_t *w, const nao_sim_t *sim, int64_t k, int32_t status, int mode,
                    const double push_n[3], const double imu_angle_rad[2])
{
    const mjData *d = sim->d;
    double *row = w->row, rpy[3], com[3], cop[2], fz = 0.0;
    const double *pl = d->site_xpos + 3 * sim->sole_site[NAO_SIDE_LEFT];
    const double *pr = d->site_xpos + 3 * sim->sole_site[NAO_SIDE_RIGHT];
    double c = d->xmat[9 * sim->torso_body + 8];
    nao_sim_torso_rpy(sim, rpy);
    nao_sim_com(sim, com);
    if (!nao_sim_contact_cop(sim, cop, &fz)) cop[0] = cop[1] = NAN;
    row[COL_t_s] = (double)k * TICK_S;
    row[COL_seq] = (double)k;
    row[COL_status] = status;
    for (int j = 0; j < 3; j++) row[COL_push_fx_n + j] = push_n[j];
    row[COL_torso_roll_rad] = rpy[0];
    row[COL_torso_pitch_rad] = rpy[1];
    row[COL_torso_yaw_rad] = rpy[2];
    row[COL_torso_tilt_rad] = acos(c > 1.0 ? 1.0 : c < -1.0 ? -1.0 : c);
    for (int j = 0; j < 3; j++) row[COL_com_x_m + j] = com[j];
    row[COL_cop_x_m] = cop[0];
    row[COL_cop_y_m] = cop[1];
    row[COL_contact_fz_n] = fz;
    row[COL_lfoot_fz_n] = nao_sim_foot_force(sim, NAO_SIDE_LEFT);
    row[COL_rfoot_fz_n] = nao_sim_foot_force(sim, NAO_SIDE_RIGHT);
    row[COL_lfoot_x_m] = pl[0];
    row[COL_lfoot_y_m] = pl[1];
    row[COL_lfoot_z_m] = pl[2];
    row[COL_rfoot_x_m] = pr[0];
    row[COL_rfoot_y_m] = pr[1];
    row[COL_rfoot_z_m] = pr[2];
    row[COL_mode_request] = mode;
    row[COL_imu_roll_rad] = imu_angle_rad[0];
    row[COL_imu_pitch_rad] = imu_angle_rad[1];
    memcpy(w->qpos_row, d->qpos, (size_t)w->nq * sizeof *d->qpos);
}

void sim_rows_telemetry(sim_rows_t *w, const sil_telemetry_t *tm)
{
    double *row = w->row;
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
    w->pending = true;
}

void sim_rows_write(sim_rows_t *w)
{
    if (!w->pending) return;
    for (int c = 0; c < NCOLS; c++) csv_num(w->ticks.f, w->row[c], c == 0);
    fputc('\n', w->ticks.f);
    csv_num(w->qpos.f, w->row[COL_t_s], true);
    for (int j = 0; j < w->nq; j++) csv_num(w->qpos.f, w->qpos_row[j], false);
    fputc('\n', w->qpos.f);
    w->pending = false;
}

/* ---- run.json ------------------------------------------------------------------------------ */

static void json_opt(FILE *f, bool have, double v)
{
    if (have) sil_json_num(f, v);
    else fputs("null", f);
}

static void json_str_or_null(FILE *f, const char *s)
{
    if (s) sil_json_str(f, s);
    else fputs("null", f);
}

/* The verdict and what was run: ok ... sim_time_s. */
static void json_run(const run_t *r, FILE *f)
{
    double sim_s = (double)r->ticks_done * TICK_S;
    fprintf(f, "{\n  \"ok\": %s,\n  \"error\": ", r->exit_status == 0 ? "true" : "false");
    json_str_or_null(f, r->error[0] ? r->error : NULL);
    fprintf(f, ",\n  \"exit_status\": %d,\n  \"failed_node\": ", r->exit_status);
    json_str_or_null(f, r->exit_status != 0 ? r->failed_node : NULL);
    fputs(",\n  \"scenario\": ", f);
    sil_scenario_json(&r->sc, f);
    fputs(",\n  \"model\": ", f);
    sil_json_str(f, r->scene);
    fputs(",\n  \"lcm_url\": ", f);
    sil_json_str(f, r->url);
    fputs(",\n  \"lcm_url_up\": ", f); /* where the answers came (--lcm-up), null: lcm_url */
    json_str_or_null(f, r->url_up);
    fputs(",\n  \"transport\": ", f);
    sil_json_str(f, r->inproc ? "inproc" : "udpm");
    fprintf(f, ",\n  \"run_id\": \"%016llx\",\n  \"tick_s\": 0.01,\n  \"ticks\": %lld,\n"
               "  \"ticks_planned\": %lld,\n  \"sim_time_s\": ",
            (unsigned long long)r->run_id, (long long)r->ticks_done, (long long)r->ticks_planned);
    sil_json_num(f, sim_s);
}

/* The lockstep's and the controller's errors: lockstep ... controller. */
static void json_errors(const run_t *r, FILE *f)
{
    static const char *const status_names[] = {
        "CTL_OK", "CTL_ERR_PARAMS", "CTL_ERR_SENSOR_NONFINITE", "CTL_ERR_SENSOR_RANGE",
        "CTL_ERR_SEQ_SKIP", "CTL_ERR_SEQ_REPEAT", "CTL_ERR_MODE", "CTL_ERR_IK_UNREACHABLE", "other"};
    int64_t errors = 0;
    for (int i = 1; i <= CTL_ERR_IK_UNREACHABLE + 1; i++) errors += r->status_count[i];
    fprintf(f, ",\n  \"lockstep\": {\"missed\": %lld, \"duplicate\": %lld, "
               "\"out_of_order\": %lld, \"nonfinite_command\": %lld, \"rejected\": %lld, "
               "\"timeout_s\": ",
            (long long)r->n_missed, (long long)r->n_dup, (long long)r->n_future,
            (long long)r->n_nonfinite, (long long)r->n_rejected);
    sil_json_num(f, r->sc.timeout_s);
    fprintf(f, "},\n  \"physics_warnings\": %lld", (long long)r->physics_warnings);
    sim_faults_json(&r->fault, f);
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
}

/* What the robot did: fell ... swing_foot_touchdown_time_s. */
static void json_outcome(const run_t *r, FILE *f)
{
    fprintf(f, "},\n  \"fell\": %s,\n  \"fell_time_s\": ", r->fell ? "true" : "false");
    json_opt(f, r->fell, r->fell_t_s);
    fputs(",\n  \"fall_reason\": ", f);
    json_str_or_null(f, r->fall_reason);
    fputs(",\n  \"swing_foot\": ", f);
    json_str_or_null(f, r->swing >= 0 ? (r->swing == NAO_SIDE_LEFT ? "left" : "right") : NULL);
    fputs(",\n  \"swing_foot_liftoff_time_s\": ", f);
    json_opt(f, r->lifted, r->liftoff_t_s);
    fprintf(f, ",\n  \"swing_foot_touchdown\": %s,\n  \"swing_foot_touchdown_time_s\": ",
            r->touchdown ? "true" : "false");
    json_opt(f, r->touchdown, r->touchdown_t_s);
}

/* Wall times (the only non-deterministic values with the CPU times): real_time_factor ...
   transport_hops_us. */
static void json_wall_times(const run_t *r, FILE *f)
{
    double sim_s = (double)r->ticks_done * TICK_S, loop_s = (double)r->ns_loop * 1e-9;
    double ctl_s = r->got_stats ? (double)r->stats.ctl_step_ns * 1e-9 : NAN;
    double node_s = r->got_stats ? (double)r->stats.node_ns * 1e-9 : NAN;
    /* ctl_step runs inside every round trip; the rest of the round trip is the transport
       (encode, send, wake-ups, receive, decode in both nodes) */
    double lcm_s = (double)r->ns_lcm * 1e-9 - (r->got_stats ? ctl_s : 0.0);
    double phys_s = (double)r->ns_physics * 1e-9;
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
}

/* MuJoCo's stage timers per tick, the CPU times, the note and the file list. */
static void json_cpu_times(const run_t *r, FILE *f)
{
    static const struct { int t; const char *name; } st[] = {
        {mjTIMER_STEP, "step"}, {mjTIMER_POS_KINEMATICS, "kinematics"},
        {mjTIMER_POS_INERTIA, "inertia"}, {mjTIMER_POS_COLLISION, "collision"},
        {mjTIMER_POS_MAKE, "make_constraints"}, {mjTIMER_POS_PROJECT, "project_constraints"},
        {mjTIMER_VELOCITY, "velocity"}, {mjTIMER_ACTUATION, "actuation"},
        {mjTIMER_ACCELERATION, "acceleration"}, {mjTIMER_CONSTRAINT, "constraint_solve"}};
    double sim_s = (double)r->ticks_done * TICK_S;
    double nt = r->ticks_done > 0 ? (double)r->ticks_done : 1.0;
    fputs(",\n  \"physics_us_per_tick\": {", f);
    for (size_t i = 0; i < sizeof st / sizeof st[0]; i++) {
        fprintf(f, "%s\"%s\": ", i ? ", " : "", st[i].name);
        sil_json_num(f, r->mj_us[st[i].t] / nt);
    }
    fprintf(f, ", \"steps_per_tick\": ");
    sil_json_num(f, (double)r->mj_steps / nt);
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

void sim_write_run_json(const run_t *r, FILE *f)
{
    json_run(r, f);
    json_errors(r, f);
    json_outcome(r, f);
    json_wall_times(r, f);
    json_cpu_times(r, f);
}
