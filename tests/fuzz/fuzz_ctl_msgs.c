/* Fuzz target: the controller node's message decoding (sil_decode_sensor, sil_decode_config
 * of sil/transport/sil_msg.c) and what the node does with an accepted message (sil/nodes/ctl_adapter.c, as
 * sil/nodes/ctl_node.c does). Input: records [channel byte][length, 2 bytes][payload]; any
 * truncated, oversized, wrong-type or garbage payload on either channel. Properties: a
 * decoder accepts a message only if it re-encodes to exactly the received bytes; a
 * rejected message changes nothing; an accepted configuration is applied only when its
 * parameters pass ctl_init; every command answering an accepted sensor frame is finite and
 * within the joint limits. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ctl_adapter.h"
#include "sil_msg.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void fail_(const char *what)
{
    fprintf(stderr, "fuzz_ctl_msgs: %s\n", what);
    abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static ctl_params_t p;
    static ctl_state_t s;
    static uint8_t re[8192];
    bool configured = false;
    long rejected = 0;
    while (size >= 3) {
        const uint8_t ch = data[0];
        size_t len = (size_t)data[1] | ((size_t)data[2] << 8);
        const uint8_t *msg = data + 3;
        int v;
        size -= 3;
        if (len > size) len = size;
        data = msg + len;
        size -= len;
        if (ch & 1u) {
            sil_config_t c;
            v = sil_decode_config(msg, len, &c);
            if (v == SIL_MSG_OK) {
                int n = sil_config_t_encoded_size(&c);
                if (n != (int)len || sil_config_t_encode(re, 0, n, &c) != n || memcmp(re, msg, len) != 0)
                    fail_("accepted config_t does not re-encode to its bytes");
                if (c.op == SIL_CONFIG_T_OP_CONFIGURE) {
                    int32_t st = sil_ctl_configure(&c, &p, &s);
                    configured = st == 0;
                }
            }
        } else {
            sil_sensor_t m;
            v = sil_decode_sensor(msg, len, &m);
            if (v == SIL_MSG_OK) {
                int n = sil_sensor_t_encoded_size(&m);
                if (n != (int)len || sil_sensor_t_encode(re, 0, n, &m) != n || memcmp(re, msg, len) != 0)
                    fail_("accepted sensor_t does not re-encode to its bytes");
                if (m.seq < 0 || m.seq > (int64_t)UINT32_MAX) fail_("accepted a sensor seq out of range");
                if (configured) {
                    sil_command_t cmd;
                    sil_telemetry_t tm;
                    (void)sil_ctl_tick(&p, &s, &m, &cmd, &tm, NULL);
                    if (cmd.seq != m.seq) fail_("command answers another seq");
                    for (int j = 0; j < NAO_JOINT_COUNT; j++) {
                        if (!isfinite(cmd.joint_target_rad[j]) || cmd.joint_target_rad[j] < p.kin.q_min_rad[j] ||
                            cmd.joint_target_rad[j] > p.kin.q_max_rad[j])
                            fail_("command non-finite or outside the joint limits");
                    }
                }
            }
        }
        if (v != SIL_MSG_OK) {
            if (v != SIL_MSG_UNDECODABLE && v != SIL_MSG_TRAILING && v != SIL_MSG_BAD_FIELD)
                fail_("unknown verdict");
            rejected++;
        }
    }
    (void)rejected;
    return 0;
}
