/* Fuzz target: the simulator node's message decoding (sil_decode_command, _telemetry,
 * _ready, _stats of sil/transport/sil_msg.c, as sil/bench/sim_node.c uses them). Input: records [channel
 * byte][length, 2 bytes][payload]. Properties: a decoder accepts a message only if it
 * re-encodes to exactly the received bytes and its fields are in range (seq and counts
 * >= 0, a positive tick); a rejected message is reported with a known verdict. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sil_msg.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void fail_(const char *what)
{
    fprintf(stderr, "fuzz_sim_msgs: %s\n", what);
    abort();
}

#define ROUND_TRIP(type, m, msg, len)                                                     \
    do {                                                                                  \
        static uint8_t re[8192];                                                          \
        int n_ = type##_encoded_size(&(m));                                               \
        if (n_ != (int)(len) || type##_encode(re, 0, n_, &(m)) != n_ ||                   \
            memcmp(re, (msg), (len)) != 0)                                                \
            fail_("accepted " #type " does not re-encode to its bytes");                  \
    } while (0)

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    while (size >= 3) {
        const uint8_t ch = data[0];
        size_t len = (size_t)data[1] | ((size_t)data[2] << 8);
        const uint8_t *msg = data + 3;
        int v;
        size -= 3;
        if (len > size) len = size;
        data = msg + len;
        size -= len;
        switch (ch & 3u) {
        case 0: {
            sil_command_t m;
            v = sil_decode_command(msg, len, &m);
            if (v == SIL_MSG_OK) {
                ROUND_TRIP(sil_command_t, m, msg, len);
                if (m.seq < 0) fail_("accepted a negative command seq");
            }
            break;
        }
        case 1: {
            sil_telemetry_t m;
            v = sil_decode_telemetry(msg, len, &m);
            if (v == SIL_MSG_OK) {
                ROUND_TRIP(sil_telemetry_t, m, msg, len);
                if (m.seq < 0) fail_("accepted a negative telemetry seq");
            }
            break;
        }
        case 2: {
            sil_ready_t m;
            v = sil_decode_ready(msg, len, &m);
            if (v == SIL_MSG_OK) {
                ROUND_TRIP(sil_ready_t, m, msg, len);
                if (m.ctl_tick_us <= 0) fail_("accepted a non-positive tick");
            }
            break;
        }
        default: {
            sil_ctl_stats_t m;
            v = sil_decode_stats(msg, len, &m);
            if (v == SIL_MSG_OK) {
                ROUND_TRIP(sil_ctl_stats_t, m, msg, len);
                if (m.frames < 0 || m.rejected < 0 || m.error_frames > m.frames) fail_("accepted bad counts");
            }
            break;
        }
        }
        if (v != SIL_MSG_OK && v != SIL_MSG_UNDECODABLE && v != SIL_MSG_TRAILING && v != SIL_MSG_BAD_FIELD)
            fail_("unknown verdict");
        if (v != SIL_MSG_OK && strlen(sil_msg_verdict_name(v)) == 0) fail_("verdict without a name");
    }
    return 0;
}
