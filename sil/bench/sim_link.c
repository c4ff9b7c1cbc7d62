/* sil-sim's link to the controller node (sim_run.h): the LCM handlers that take its answers,
 * the handshake that configures it, the shutdown that collects its figures, and the run's
 * LCM log (run.log.lcm: every message of the run but the wall-clock figures). */
#define _POSIX_C_SOURCE 200809L
#include <string.h>

#include "sil_util.h"
#include "sim_run.h"

#define STARTUP_TIMEOUT_S  10.0  /* controller must answer the configuration within this */
#define CONFIG_REPEAT_MS   50    /* config_t is repeated this often until ready_t arrives  */
#define SHUTDOWN_WAIT_S    1.0

/* ---- log ------------------------------------------------------------------------------- */

void sim_log_event(run_t *r, const char *ch, const void *data, int len)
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

/* ---- handlers -------------------------------------------------------------------------- */

static void note_anomaly(run_t *r, const char *kind, const char *what, int64_t seq)
{
    if (r->first_anomaly[0]) return;
    snprintf(r->first_anomaly, sizeof r->first_anomaly,
             "%s %s answering seq %lld received while waiting for seq %lld", kind, what,
             (long long)seq, (long long)r->expect);
}

typedef enum { ANSWER_COMMAND, ANSWER_TELEMETRY } answer_t;

/* An answer (command or telemetry) to frame seq, logged. True if it answers the frame being
   waited for and none of its kind has been taken yet: then it is marked taken and its hop
   stamps (when measured) take when its raw handler was entered and when the kernel had it.
   A repeated, late or future one is counted. */
static bool take_answer(run_t *r, const lcm_recv_buf_t *rb, const char *ch, int64_t seq, answer_t kind)
{
    const char *what = kind == ANSWER_COMMAND ? "command" : "telemetry";
    bool *got = kind == ANSWER_COMMAND ? &r->got_cmd : &r->got_tm;
    sim_log_event(r, ch, rb->data, (int)rb->data_size);
    if (seq == r->expect && !*got) {
        sil_sim_hop_t *h = r->hops ? &r->hops[r->expect] : NULL;
        int64_t kernel_ns = h ? sil_kernel_stamp_ns(rb->recv_utime, r->rt_offset_ns) : 0;
        *got = true;
        if (h && kind == ANSWER_COMMAND) h->cmd_ns = r->rx_ns, h->cmd_kernel_ns = kernel_ns;
        if (h && kind == ANSWER_TELEMETRY) h->tm_ns = r->rx_ns, h->tm_kernel_ns = kernel_ns;
        return true;
    }
    if (seq <= r->expect) { /* every frame before expect was answered already */
        r->n_dup++;
        note_anomaly(r, "duplicate (repeated or late)", what, seq);
    } else {
        r->n_future++;
        note_anomaly(r, "out-of-order", what, seq);
    }
    return false;
}

static void on_command(const lcm_recv_buf_t *rb, const char *ch, const sil_command_t *m, void *u)
{
    if (take_answer(u, rb, ch, m->seq, ANSWER_COMMAND)) ((run_t *)u)->cmd = *m;
}

static void on_telemetry(const lcm_recv_buf_t *rb, const char *ch, const sil_telemetry_t *m, void *u)
{
    if (take_answer(u, rb, ch, m->seq, ANSWER_TELEMETRY)) ((run_t *)u)->tm = *m;
}

static void on_ready(const lcm_recv_buf_t *rb, const char *ch, const sil_ready_t *m, void *u)
{
    run_t *r = u;
    if (m->run_id != r->run_id || r->got_ready) return;
    sim_log_event(r, ch, rb->data, (int)rb->data_size);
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

void sim_link_subscribe(run_t *r)
{
    lcm_subscribe(r->lcm_rx, SIL_CH_COMMAND, raw_command, r);
    lcm_subscribe(r->lcm_rx, SIL_CH_TELEMETRY, raw_telemetry, r);
    lcm_subscribe(r->lcm_rx, SIL_CH_READY, raw_ready, r);
    lcm_subscribe(r->lcm_rx, SIL_CH_STATS, raw_stats, r);
}

/* ---- configuration, handshake, shutdown ------------------------------------------------- */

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
    if (log) sim_log_event(r, SIL_CH_CONFIG, buf, len);
}

/* Handle LCM messages until *flag is set or the deadline passes (returns false then).
 * Blocks in lcm_handle_timeout (select on LCM's notify pipe) until a message is queued: no
 * polling. Measured against polling for up to 2 ms (docs/sil.md "Round trip"): blocking is
 * faster on this 2-core host, idle or loaded, because a polling node holds a core that the
 * other node's LCM receive thread needs. */
bool sim_wait_flag(run_t *r, const bool *flag, int64_t deadline_ns)
{
    while (!*flag) {
        int64_t now = sil_now_ns(), left_ms;
        if (now >= deadline_ns || sim_stop_signal()) return false;
        left_ms = (deadline_ns - now + 999999) / 1000000;
        if (left_ms > 100) left_ms = 100; /* a stop signal is seen within 0.1 s at worst */
        if (lcm_handle_timeout(r->lcm_rx, (int)left_ms) < 0) return false;
    }
    return true;
}

/* The configuration, repeated until the controller's ready_t answers it or the startup
   timeout passes. */
static bool wait_ready(run_t *r)
{
    char msg[SIL_ERR_LEN];
    int64_t deadline = sil_now_ns() + (int64_t)(STARTUP_TIMEOUT_S * 1e9);
    r->log_ts_us = 0;
    publish_config(r, SIL_CONFIG_T_OP_CONFIGURE, true);
    while (!r->got_ready) {
        int64_t step = sil_now_ns() + (int64_t)CONFIG_REPEAT_MS * 1000000;
        if (step > deadline) step = deadline;
        if (!sim_wait_flag(r, &r->got_ready, step)) {
            if (sim_stopped(r, 0)) return false;
            if (sil_now_ns() >= deadline) {
                snprintf(msg, sizeof msg, "startup: the controller did not answer the configuration "
                         "within %g s (is sil-ctl running on %s?)", STARTUP_TIMEOUT_S, r->url);
                sim_fail_ctl(r, 1, msg);
                return false;
            }
            publish_config(r, SIL_CONFIG_T_OP_CONFIGURE, false);
        }
    }
    return true;
}

/* The controller's ready_t: it knows every override, accepted its parameters, ticks as we do. */
static bool check_ready(run_t *r)
{
    char msg[SIL_ERR_LEN];
    if (r->ready.status >= 100 && r->ready.status - 100 < r->sc.n_override) {
        int i = r->ready.status - 100;
        if (r->sc.override_line[i] > 0)
            snprintf(msg, sizeof msg, "%s:%d: the controller does not know parameter '%s'",
                     r->sc.file, r->sc.override_line[i], r->sc.override_name[i]);
        else
            snprintf(msg, sizeof msg, "--set controller.%s: the controller does not know parameter "
                     "'%s'", r->sc.override_name[i], r->sc.override_name[i]);
        sim_fail_ctl(r, 1, msg);
        return false;
    }
    if (r->ready.status != 0) {
        /* sil_scenario_finish ran ctl_init on these parameters already and accepted them:
           the controller node runs other firmware than this bench was built with */
        snprintf(msg, sizeof msg, "the controller rejected its configuration (ctl_init status %d), "
                 "which this bench's firmware accepts: is sil-ctl built from the same firmware?",
                 (int)r->ready.status);
        sim_fail_ctl(r, 1, msg);
        return false;
    }
    if (r->ready.ctl_tick_us != SIL_TICK_US) {
        snprintf(msg, sizeof msg, "the controller's tick is %d us, the bench's %d us",
                 (int)r->ready.ctl_tick_us, SIL_TICK_US);
        sim_fail_ctl(r, 1, msg);
        return false;
    }
    return true;
}

bool sim_handshake(run_t *r)
{
    return wait_ready(r) && check_ready(r);
}

void sim_shutdown_ctl(run_t *r)
{
    int64_t deadline = sil_now_ns() + (int64_t)(SHUTDOWN_WAIT_S * 1e9);
    if (sim_stop_signal() || r->n_missed) { /* interrupted, or the controller stopped answering:
                                               tell it once, do not wait */
        publish_config(r, SIL_CONFIG_T_OP_SHUTDOWN, false);
        return;
    }
    while (!r->got_stats && sil_now_ns() < deadline) {
        int64_t step = sil_now_ns() + (int64_t)CONFIG_REPEAT_MS * 1000000;
        publish_config(r, SIL_CONFIG_T_OP_SHUTDOWN, false);
        (void)sim_wait_flag(r, &r->got_stats, step < deadline ? step : deadline);
    }
}
