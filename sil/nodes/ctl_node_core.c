/* The controller node's handlers (sil/nodes/ctl_node_core.h): configured once by a config_t from
 * the simulator, then one ctl_step() per sensor frame, the command and the telemetry published
 * at once. Protocol: docs/sil.md. */
#define _POSIX_C_SOURCE 200809L
#include "ctl_node_core.h"

#include <stdio.h>
#include <string.h>

#include "sil_msg.h"
#include "sil_util.h"

typedef sil_ctl_node_t node_t;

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

static void on_sensor(const lcm_recv_buf_t *rb, const sil_sensor_t *msg, node_t *n, int64_t t0)
{
    sil_command_t cmd;
    sil_telemetry_t tm;
    sil_ctl_hop_t hop;
    ctl_status_t st;
    int64_t step_ns = 0;
    n->last_msg_ns = t0;
    if (!n->configured) {
        n->ignored_frames++;
        return;
    }
    if (n->frames == 0) n->cpu0_ns = sil_cpu_ns();
    st = sil_ctl_tick(&n->params, &n->state, msg, &cmd, &tm, &step_ns);
    /* the command first: the simulator steps on it; the telemetry only fills its log row */
    hop.cmd_pub_ns = sil_now_ns();
    PUBLISH(n->lcm_tx, SIL_CH_COMMAND, sil_command_t, &cmd);
    hop.cmd_sent_ns = sil_now_ns();
    PUBLISH(n->lcm_tx, SIL_CH_TELEMETRY, sil_telemetry_t, &tm);
    hop.tm_sent_ns = sil_now_ns();
    hop.seq = msg->seq;
    hop.kernel_ns = sil_kernel_stamp_ns(rb->recv_utime, n->rt_offset_ns);
    hop.recv_ns = t0;
    hop.step_ns = step_ns;
    (void)sil_ctl_hops_push(&n->hops, &n->n_hops, &n->cap_hops, &hop);
    n->frames++;
    if (st != CTL_OK) n->error_frames++;
    n->ctl_ns += step_ns;
    n->node_ns += sil_now_ns() - t0;
}

static void on_config(const lcm_recv_buf_t *rb, const char *ch, const sil_config_t *msg, void *user)
{
    node_t *n = user;
    sil_ready_t ready;
    (void)rb;
    (void)ch;
    n->last_msg_ns = sil_now_ns();
    if (msg->op == SIL_CONFIG_T_OP_SHUTDOWN) {
        sil_ctl_stats_t s;
        if (msg->run_id != n->run_id) return;
        s.run_id = n->run_id;
        s.frames = n->frames;
        s.error_frames = n->error_frames;
        s.ctl_step_ns = n->ctl_ns;
        s.node_ns = n->node_ns;
        s.rejected = n->rejected;
        s.cpu_ns = n->frames > 0 && !n->inproc ? sil_cpu_ns() - n->cpu0_ns : 0;
        if (n->hops_path && !n->done && sil_ctl_hops_write(n->hops_path, n->hops, n->n_hops) != 0 &&
            !n->quiet)
            fprintf(stderr, "sil-ctl: %s: cannot write the hop timings\n", n->hops_path);
        sil_ctl_stats_t_publish(n->lcm_tx, SIL_CH_STATS, &s);
        n->done = true;
        return;
    }
    if (msg->op != SIL_CONFIG_T_OP_CONFIGURE) return;
    if (n->frames > 0) {
        /* repeats that were in flight when the run started; a different run is an error */
        if (msg->run_id != n->run_id && !n->quiet)
            fprintf(stderr, "sil-ctl: ignoring configuration of run %lld during run %lld\n",
                    (long long)msg->run_id, (long long)n->run_id);
        return;
    }
    ready.run_id = msg->run_id;
    ready.ctl_tick_us = (int32_t)CTL_TICK_US;
    ready.status = 0;
    if (!(n->configured && msg->run_id == n->run_id)) {
        ready.status = sil_ctl_configure(msg, &n->params, &n->state);
        n->configured = ready.status == 0;
        n->run_id = msg->run_id;
    }
    sil_ready_t_publish(n->lcm_tx, SIL_CH_READY, &ready);
}

/* Every message goes through sil_msg.c's checked decoders; a rejected one is counted
   (reported in ctl_stats_t) and never acted on. */
static void rejected(node_t *n, const char *ch, int verdict)
{
    if (n->rejected++ == 0 && !n->quiet)
        fprintf(stderr, "sil-ctl: rejected a message on %s: %s (counting, ignoring)\n", ch,
                sil_msg_verdict_name(verdict));
}

static void raw_sensor(const lcm_recv_buf_t *rb, const char *ch, void *u)
{
    int64_t t0 = sil_now_ns(); /* the hop from the simulator ends here */
    sil_sensor_t m;
    int v = sil_decode_sensor(rb->data, (size_t)rb->data_size, &m);
    if (v != SIL_MSG_OK) rejected(u, ch, v);
    else on_sensor(rb, &m, u, t0);
}

static void raw_config(const lcm_recv_buf_t *rb, const char *ch, void *u)
{
    sil_config_t m;
    int v = sil_decode_config(rb->data, (size_t)rb->data_size, &m);
    if (v != SIL_MSG_OK) rejected(u, ch, v);
    else on_config(rb, ch, &m, u);
}

void sil_ctl_node_attach(sil_ctl_node_t *n, lcm_t *lcm, bool quiet, bool inproc)
{
    n->lcm = lcm;
    n->lcm_tx = lcm;
    n->quiet = quiet;
    n->inproc = inproc;
    n->last_msg_ns = sil_now_ns();
    n->rt_offset_ns = sil_realtime_offset_ns();
    lcm_subscribe(lcm, SIL_CH_SENSOR, raw_sensor, n);
    lcm_subscribe(lcm, SIL_CH_CONFIG, raw_config, n);
}
