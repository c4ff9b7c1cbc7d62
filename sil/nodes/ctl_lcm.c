/* The LCM side of a node that answers the bench as a controller (sil/nodes/ctl_lcm.h):
 * configured once by a config_t from the simulator, then one answer per sensor frame, the
 * command and the telemetry published at once. Protocol: docs/sil.md. */
#define _POSIX_C_SOURCE 200809L
#include "ctl_lcm.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ctl_io.h"
#include "sil_util.h"

/* Encode into a stack buffer and publish: lcm-gen's TYPE_publish() mallocs a buffer per
   message. A message larger than the buffer (none is) goes through TYPE_publish(). */
#define PUBLISH(lcm, ch, type, msg)                                                         \
    do {                                                                                    \
        uint8_t buf_[1024];                                                                 \
        int len_ = type##_encoded_size(msg);                                                \
        if (len_ > 0 && len_ <= (int)sizeof buf_ && type##_encode(buf_, 0, len_, msg) == len_) \
            lcm_publish(lcm, ch, buf_, (unsigned)len_);                                     \
        else                                                                                \
            type##_publish(lcm, ch, msg);                                                   \
    } while (0)

static int64_t cpu_now_ns(const ctl_lcm_t *c)
{
    return sil_cpu_ns() + (c->ops->child_cpu_ns ? c->ops->child_cpu_ns(c->self) : 0);
}

static void on_sensor(ctl_lcm_t *c, const lcm_recv_buf_t *rb, const sil_sensor_t *msg, int64_t t0)
{
    sil_command_t cmd;
    sil_telemetry_t tm;
    sil_ctl_hop_t hop;
    int32_t st = 0;
    int64_t step_ns = 0;
    c->last_msg_ns = t0;
    if (!c->configured || c->failed) {
        c->ignored_frames++;
        return;
    }
    if (c->frames == 0) c->cpu0_ns = cpu_now_ns(c);
    if (c->ops->step(c->self, msg, &cmd, &tm, &st, &step_ns) != 0) return;
    /* the command first: the simulator steps on it; the telemetry only fills its log row */
    hop.cmd_pub_ns = sil_now_ns();
    PUBLISH(c->lcm_tx, SIL_CH_COMMAND, sil_command_t, &cmd);
    hop.cmd_sent_ns = sil_now_ns();
    PUBLISH(c->lcm_tx, SIL_CH_TELEMETRY, sil_telemetry_t, &tm);
    hop.tm_sent_ns = sil_now_ns();
    hop.seq = msg->seq;
    hop.kernel_ns = sil_kernel_stamp_ns(rb->recv_utime, c->rt_offset_ns);
    hop.recv_ns = t0;
    hop.step_ns = step_ns;
    if (c->ops->answered) c->ops->answered(c->self, &hop);
    c->frames++;
    if (st != CTL_OK) c->error_frames++;
    c->ctl_ns += step_ns;
    c->node_ns += sil_now_ns() - t0;
}

static void on_shutdown(ctl_lcm_t *c, const sil_config_t *msg)
{
    sil_ctl_stats_t s;
    if (msg->run_id != c->run_id) return;
    s.run_id = c->run_id;
    s.frames = c->frames;
    s.error_frames = c->error_frames;
    s.ctl_step_ns = c->ctl_ns;
    s.node_ns = c->node_ns;
    s.rejected = c->rejected;
    s.cpu_ns = c->frames > 0 && !c->inproc ? cpu_now_ns(c) - c->cpu0_ns : 0;
    if (c->ops->shutdown) c->ops->shutdown(c->self, &s);
    sil_ctl_stats_t_publish(c->lcm_tx, SIL_CH_STATS, &s);
    c->done = true;
}

static void on_config(ctl_lcm_t *c, const sil_config_t *msg)
{
    sil_ready_t ready;
    c->last_msg_ns = sil_now_ns();
    if (msg->op == SIL_CONFIG_T_OP_SHUTDOWN) {
        on_shutdown(c, msg);
        return;
    }
    if (msg->op != SIL_CONFIG_T_OP_CONFIGURE) return;
    if (c->frames > 0) {
        /* repeats that were in flight when the run started; a different run is an error */
        if (msg->run_id != c->run_id && !c->quiet)
            fprintf(stderr, "%s: ignoring configuration of run %lld during run %lld\n", c->ops->name,
                    (long long)msg->run_id, (long long)c->run_id);
        return;
    }
    ready.run_id = msg->run_id;
    ready.ctl_tick_us = c->ops->tick_us(c->self);
    ready.status = 0;
    if (!(c->configured && msg->run_id == c->run_id)) {
        int32_t st = c->ops->configure(c->self, msg);
        if (st == CTL_LCM_FAILED) {
            c->failed = true;
            c->done = true;
            return;
        }
        ready.status = st;
        ready.ctl_tick_us = c->ops->tick_us(c->self);
        c->configured = st == 0;
        c->run_id = msg->run_id;
    }
    sil_ready_t_publish(c->lcm_tx, SIL_CH_READY, &ready);
}

/* Every message goes through sil_msg.c's checked decoders; a rejected one is counted
   (reported in ctl_stats_t) and never acted on. */
static void rejected(ctl_lcm_t *c, const char *ch, int verdict)
{
    if (c->rejected++ == 0 && !c->quiet)
        fprintf(stderr, "%s: rejected a message on %s: %s (counting, ignoring)\n", c->ops->name, ch,
                sil_msg_verdict_name(verdict));
}

static void raw_sensor(const lcm_recv_buf_t *rb, const char *ch, void *u)
{
    int64_t t0 = sil_now_ns(); /* the hop from the simulator ends here */
    sil_sensor_t m;
    int v = sil_decode_sensor(rb->data, (size_t)rb->data_size, &m);
    if (v != SIL_MSG_OK) rejected(u, ch, v);
    else on_sensor(u, rb, &m, t0);
}

static void raw_config(const lcm_recv_buf_t *rb, const char *ch, void *u)
{
    sil_config_t m;
    int v = sil_decode_config(rb->data, (size_t)rb->data_size, &m);
    if (v != SIL_MSG_OK) rejected(u, ch, v);
    else on_config(u, &m);
}

void ctl_lcm_attach(ctl_lcm_t *c, lcm_t *lcm, const ctl_lcm_ops_t *ops, void *self, bool quiet,
                    bool inproc)
{
    c->ops = ops;
    c->self = self;
    c->lcm = lcm;
    c->lcm_tx = lcm;
    c->quiet = quiet;
    c->inproc = inproc;
    c->last_msg_ns = sil_now_ns();
    c->rt_offset_ns = sil_realtime_offset_ns();
    lcm_subscribe(lcm, SIL_CH_SENSOR, raw_sensor, c);
    lcm_subscribe(lcm, SIL_CH_CONFIG, raw_config, c);
}

int ctl_lcm_run(ctl_lcm_t *c, double startup_s, double idle_s, int64_t spin_ns)
{
    while (!c->done) {
        /* Block until a message is queued (no polling: docs/sil.md "Round trip"); wake up at
         * least every 0.1 s for the timeouts below. */
        int rc = lcm_handle_timeout(c->lcm, (sil_now_ns() - c->last_msg_ns < spin_ns) ? 0 : 100);
        double quiet_s = (double)(sil_now_ns() - c->last_msg_ns) * 1e-9;
        if (rc < 0) {
            fprintf(stderr, "%s: LCM error while waiting for messages\n", c->ops->name);
            return -1;
        }
        if (!c->configured && c->frames == 0 && quiet_s > startup_s) {
            fprintf(stderr, "%s: no valid configuration from the simulator within %g s\n",
                    c->ops->name, startup_s);
            return 1;
        }
        if (c->configured && quiet_s > idle_s) {
            fprintf(stderr, "%s: no message from the simulator for %g s after %lld frames; "
                            "giving up\n", c->ops->name, idle_s, (long long)c->frames);
            return 1;
        }
    }
    return 0;
}

void ctl_lcm_opts_default(ctl_lcm_opts_t *o)
{
    o->url = SIL_DEFAULT_LCM_URL;
    o->startup_s = 10.0;
    o->idle_s = 10.0;
}

int ctl_lcm_opt(ctl_lcm_opts_t *o, const char *a, const char *v)
{
    char *end;
    double *s = strcmp(a, "--startup-timeout-s") == 0 ? &o->startup_s
                : strcmp(a, "--idle-timeout-s") == 0  ? &o->idle_s
                                                       : NULL;
    if (strcmp(a, "--lcm") == 0) {
        o->url = v;
        return 1;
    }
    if (!s) return 0;
    *s = strtod(v, &end);
    return *end || !(*s > 0.0) ? -1 : 1;
}

int ctl_lcm_check_url(const char *name, const char *url)
{
    char err[512];
    if (sil_netns_check(url, err, sizeof err) == 0) return 0;
    fprintf(stderr, "%s: %s\n", name, err);
    return 1;
}

lcm_t *ctl_lcm_create(const char *name, const char *url)
{
    lcm_t *lcm = lcm_create(url);
    if (!lcm)
        fprintf(stderr, "%s: cannot open LCM at %s (inside the bench's network namespace? "
                        "see docs/sil.md)\n", name, url);
    return lcm;
}
