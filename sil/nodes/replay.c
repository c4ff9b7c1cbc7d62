/* sil-replay: re-run the controller on a run's LCM log and check that it answers every
 * logged sensor frame with the logged command and telemetry, bit for bit. Proves the log is
 * complete (configuration + every frame) and the controller deterministic; after a firmware
 * change it shows the first tick where the new controller answers differently.
 *
 * usage: sil-replay RUN.log.lcm [--quiet] [--frames-out FILE]
 * --frames-out writes the run as a frame file (docs/integration.md "Frame files"): the
 * controller configuration, then per tick the ctl_sensors_t fields and the logged command,
 * floats in %.9g (exact round trip); examples/replay_frames.c runs the tick on it.
 * exit: 0 every answer reproduced; 1 a difference (the first one is named); 2 bad input. */
#define _POSIX_C_SOURCE 200809L
#include <lcm/lcm.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include "ctl_adapter.h"
#include "sil_msg.h"

typedef struct {
    ctl_params_t params;
    ctl_state_t state;
    bool configured;
    int64_t seq;               /* last sensor frame replayed, -1 before the first */
    uint8_t cmd[512], tm[512]; /* the replayed answers, encoded */
    int cmd_len, tm_len;
    bool cmd_seen, tm_seen;
    long long frames, matched, first_bad_seq;
    char first_bad[512];
    FILE *frames_out;          /* --frames-out, or NULL */
    bool frame_pending;        /* the sensor part of the current frame is written */
} replay_t;

static void put_floats(FILE *f, const float *v, int n)
{
    for (int i = 0; i < n; i++) fprintf(f, " %.9g", (double)v[i]);
}

static void frames_header(FILE *f, const char *log_path, const sil_config_t *c)
{
    fprintf(f, "# nao-cpg frames 1\n# from %s (sil-replay --frames-out)\n", log_path);
    fprintf(f, "# set cpg.enabled %d\n", c->cpg_enabled ? 1 : 0);
    for (int i = 0; i < c->override_count && i < SIL_CONFIG_T_MAX_OVERRIDES; i++) {
        char name[SIL_CONFIG_T_NAME_LEN];
        memcpy(name, c->override_name[i], sizeof name);
        name[sizeof name - 1] = '\0';
        fprintf(f, "# set %s %.9g\n", name, (double)c->override_value[i]);
    }
    fprintf(f, "# seq mode_request joint_rad[24] fsr_n[8] acc_m_s2[3] gyro_rad_s[3] "
               "torso_angle_rad[2] | status joint_target_rad[24]\n");
}

static void frames_sensor(replay_t *r, const sil_sensor_t *s)
{
    if (!r->frames_out) return;
    if (r->frame_pending) fputc('\n', r->frames_out);
    fprintf(r->frames_out, "%lld %d", (long long)s->seq, (int)s->mode_request);
    put_floats(r->frames_out, s->joint_rad, NAO_JOINT_COUNT);
    put_floats(r->frames_out, s->fsr_n, NAO_FSR_COUNT);
    put_floats(r->frames_out, s->acc_m_s2, 3);
    put_floats(r->frames_out, s->gyro_rad_s, 3);
    put_floats(r->frames_out, s->torso_angle_rad, 2);
    r->frame_pending = true;
}

static void frames_command(replay_t *r, const sil_command_t *c)
{
    if (!r->frames_out || !r->frame_pending) return;
    fprintf(r->frames_out, " | %d", (int)c->status);
    put_floats(r->frames_out, c->joint_target_rad, NAO_JOINT_COUNT);
    fputc('\n', r->frames_out);
    r->frame_pending = false;
}

static void mismatch(replay_t *r, const char *what)
{
    if (r->first_bad_seq >= 0) return;
    r->first_bad_seq = r->seq;
    snprintf(r->first_bad, sizeof r->first_bad, "%s", what);
}

static void compare_cmd(replay_t *r, const lcm_eventlog_event_t *ev)
{
    sil_command_t logged, mine;
    char msg[400];
    if (sil_command_t_decode(ev->data, 0, ev->datalen, &logged) < 0) {
        mismatch(r, "undecodable command");
        return;
    }
    if (logged.seq != r->seq || r->cmd_seen) {
        mismatch(r, "a command that does not answer the frame before it (the run had lockstep errors)");
        return;
    }
    r->cmd_seen = true;
    frames_command(r, &logged);
    if (ev->datalen == r->cmd_len && memcmp(ev->data, r->cmd, (size_t)r->cmd_len) == 0) return;
    sil_command_t_decode(r->cmd, 0, r->cmd_len, &mine);
    snprintf(msg, sizeof msg, "command differs: status logged %d, replayed %d", (int)logged.status,
             (int)mine.status);
    for (int i = 0; i < NAO_JOINT_COUNT; i++) {
        if (memcmp(&logged.joint_target_rad[i], &mine.joint_target_rad[i], sizeof(float)) != 0) {
            snprintf(msg, sizeof msg, "command differs: joint %d target logged %.9g rad, replayed "
                     "%.9g rad", i, (double)logged.joint_target_rad[i], (double)mine.joint_target_rad[i]);
            break;
        }
    }
    mismatch(r, msg);
}

static void compare_tm(replay_t *r, const lcm_eventlog_event_t *ev)
{
    sil_telemetry_t logged;
    if (sil_telemetry_t_decode(ev->data, 0, ev->datalen, &logged) < 0 || logged.seq != r->seq ||
        r->tm_seen) {
        mismatch(r, "telemetry that does not answer the frame before it");
        return;
    }
    r->tm_seen = true;
    if (ev->datalen != r->tm_len || memcmp(ev->data, r->tm, (size_t)r->tm_len) != 0)
        mismatch(r, "telemetry differs");
}

static void on_config(replay_t *r, const lcm_eventlog_event_t *ev, const char *path)
{
    sil_config_t c;
    if (sil_config_t_decode(ev->data, 0, ev->datalen, &c) >= 0 && c.op == SIL_CONFIG_T_OP_CONFIGURE)
        r->configured = sil_ctl_configure(&c, &r->params, &r->state) == 0;
    if (r->configured && r->frames_out) frames_header(r->frames_out, path, &c);
}

/* A logged sensor frame: the controller's answer to it, encoded, for the logged ones that
 * follow. -1: a frame before a valid configuration (bad input). */
static int on_sensor(replay_t *r, const lcm_eventlog_event_t *ev)
{
    sil_sensor_t s;
    sil_command_t cmd;
    sil_telemetry_t tm;
    if (!r->configured) return -1;
    if (r->seq >= 0 && !(r->cmd_seen && r->tm_seen)) mismatch(r, "frame without a logged answer");
    if (sil_sensor_t_decode(ev->data, 0, ev->datalen, &s) < 0) {
        mismatch(r, "undecodable sensor frame");
        return 0;
    }
    r->seq = s.seq;
    frames_sensor(r, &s);
    (void)sil_ctl_tick(&r->params, &r->state, &s, &cmd, &tm, NULL);
    r->cmd_len = sil_command_t_encode(r->cmd, 0, (int)sizeof r->cmd, &cmd);
    r->tm_len = sil_telemetry_t_encode(r->tm, 0, (int)sizeof r->tm, &tm);
    r->cmd_seen = r->tm_seen = false;
    r->frames++;
    return 0;
}

/* Every event of the log in order: 0, or -1 a sensor frame before a valid configuration. */
static int replay_log(replay_t *r, lcm_eventlog_t *log, const char *path)
{
    lcm_eventlog_event_t *ev;
    int rc = 0;
    while (rc == 0 && (ev = lcm_eventlog_read_next_event(log)) != NULL) {
        if (strcmp(ev->channel, SIL_CH_CONFIG) == 0 && !r->configured) {
            on_config(r, ev, path);
        } else if (strcmp(ev->channel, SIL_CH_SENSOR) == 0) {
            rc = on_sensor(r, ev);
        } else if (strcmp(ev->channel, SIL_CH_COMMAND) == 0 && r->seq >= 0) {
            compare_cmd(r, ev);
        } else if (strcmp(ev->channel, SIL_CH_TELEMETRY) == 0 && r->seq >= 0) {
            compare_tm(r, ev);
            if (r->cmd_seen && r->first_bad_seq < 0) r->matched++;
        }
        lcm_eventlog_free_event(ev);
    }
    return rc;
}

/* --frames-out: the temporary file renamed into place. 0, or 2 (a write error, printed). */
static int finish_frames(replay_t *r, const char *frames_tmp, const char *frames_path)
{
    bool ok;
    if (r->frame_pending) fputc('\n', r->frames_out);
    ok = !ferror(r->frames_out);
    ok = fclose(r->frames_out) == 0 && ok && r->configured;
    if (!ok || rename(frames_tmp, frames_path) != 0) {
        remove(frames_tmp);
        fprintf(stderr, "sil-replay: %s: not written%s\n", frames_path,
                r->configured ? " (write error)" : " (no configuration in the log)");
        if (r->configured) return 2;
    }
    return 0;
}

/* The verdict on stderr and as the exit status (0, 1 a difference, 2 no configuration). */
static int verdict(const replay_t *r, const char *path, bool quiet)
{
    if (!r->configured) {
        fprintf(stderr, "sil-replay: %s: no valid configuration in the log\n", path);
        return 2;
    }
    if (r->first_bad_seq >= 0) {
        fprintf(stderr, "sil-replay: %s: tick %lld (t = %.2f s): %s\n", path, r->first_bad_seq,
                (double)r->first_bad_seq * ((double)SIL_TICK_US / 1e6), r->first_bad);
        return 1;
    }
    if (!quiet)
        fprintf(stderr, "sil-replay: %s: %lld frames, every command and telemetry reproduced\n", path,
                r->frames);
    return 0;
}

int main(int argc, char **argv)
{
    static replay_t r;
    const char *path = NULL, *frames_path = NULL;
    char frames_tmp[4096];
    bool quiet = false;
    lcm_eventlog_t *log;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--quiet") == 0) quiet = true;
        else if (strcmp(argv[i], "--frames-out") == 0 && i + 1 < argc) frames_path = argv[++i];
        else if (!path && argv[i][0] != '-') path = argv[i];
        else path = NULL, i = argc;
    }
    if (!path) {
        fprintf(stderr, "usage: sil-replay RUN.log.lcm [--quiet] [--frames-out FILE]\n");
        return 2;
    }
    log = lcm_eventlog_create(path, "r");
    if (!log) {
        fprintf(stderr, "sil-replay: %s: cannot open\n", path);
        return 2;
    }
    if (frames_path) {
        if (snprintf(frames_tmp, sizeof frames_tmp, "%s.tmp", frames_path) >= (int)sizeof frames_tmp ||
            !(r.frames_out = fopen(frames_tmp, "w"))) {
            fprintf(stderr, "sil-replay: %s: cannot write\n", frames_path);
            lcm_eventlog_destroy(log);
            return 2;
        }
    }
    r.seq = -1;
    r.first_bad_seq = -1;
    if (replay_log(&r, log, path) != 0) {
        fprintf(stderr, "sil-replay: %s: a sensor frame before a valid configuration\n", path);
        lcm_eventlog_destroy(log);
        if (r.frames_out) fclose(r.frames_out), remove(frames_tmp);
        return 2;
    }
    lcm_eventlog_destroy(log);
    if (r.seq >= 0 && !(r.cmd_seen && r.tm_seen)) mismatch(&r, "last frame without a logged answer");
    if (r.frames_out && finish_frames(&r, frames_tmp, frames_path) != 0) return 2;
    return verdict(&r, path, quiet);
}
