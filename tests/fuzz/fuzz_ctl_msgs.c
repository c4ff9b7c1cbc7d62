/* Fuzz target: the controller node's message decoding (sil_decode_sensor, sil_decode_config
 * of sil/transport/sil_msg.c) and what the node does with an accepted message (sil/nodes/ctl_adapter.c, as
 * sil/nodes/ctl_node.c does). Input: the records of msg_records.h, odd channel a config_t, even
 * a sensor_t; any truncated, oversized, wrong-type or garbage payload on either channel.
 * Properties (besides msg_records.h's): a rejected message changes nothing; an accepted
 * configuration is applied only when its parameters pass ctl_init; every command
 * answering an accepted sensor frame is finite and within the joint limits. */
#include <math.h>
#include <stdbool.h>
#include <stdint.h>

#include "ctl_adapter.h"
#include "msg_records.h"
#include "sil_msg.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

const char msg_records_target[] = "fuzz_ctl_msgs";

typedef struct {
    ctl_params_t p;
    ctl_state_t s;
    bool configured;
} ctl_node_t;

static int config_record(ctl_node_t *n, const uint8_t *msg, size_t len)
{
    sil_config_t c;
    const int v = sil_decode_config(msg, len, &c);
    if (v == SIL_MSG_OK) {
        MSG_ROUND_TRIP(sil_config_t, c, msg, len);
        if (c.op == SIL_CONFIG_T_OP_CONFIGURE) n->configured = sil_ctl_configure(&c, &n->p, &n->s) == 0;
    }
    return v;
}

static int sensor_record(ctl_node_t *n, const uint8_t *msg, size_t len)
{
    sil_sensor_t m;
    sil_command_t cmd;
    sil_telemetry_t tm;
    const int v = sil_decode_sensor(msg, len, &m);
    if (v != SIL_MSG_OK) return v;
    MSG_ROUND_TRIP(sil_sensor_t, m, msg, len);
    if (m.seq < 0 || m.seq > (int64_t)UINT32_MAX) msg_records_fail("accepted a sensor seq out of range");
    if (!n->configured) return v;
    (void)sil_ctl_tick(&n->p, &n->s, &m, &cmd, &tm, NULL);
    if (cmd.seq != m.seq) msg_records_fail("command answers another seq");
    for (int j = 0; j < NAO_JOINT_COUNT; j++) {
        if (!isfinite(cmd.joint_target_rad[j]) || cmd.joint_target_rad[j] < n->p.kin.q_min_rad[j] ||
            cmd.joint_target_rad[j] > n->p.kin.q_max_rad[j])
            msg_records_fail("command non-finite or outside the joint limits");
    }
    return v;
}

static int ctl_record(void *ctx, uint8_t ch, const uint8_t *msg, size_t len)
{
    return (ch & 1u) ? config_record(ctx, msg, len) : sensor_record(ctx, msg, len);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static ctl_node_t node; /* parameters and state outlive an input, as in the node */
    node.configured = false;
    msg_records_run(data, size, ctl_record, &node);
    return 0;
}
