/* Fuzz target: the simulator node's message decoding (sil_decode_command, _telemetry,
 * _ready, _stats of sil/transport/sil_msg.c, as sil-sim (sil/bench/sim_link.c) uses them). Input: the records of
 * msg_records.h, channel & 3 choosing the type in that order. Properties (besides
 * msg_records.h's): an accepted message's fields are in range (seq and counts >= 0, a
 * positive tick). */
#include <stdint.h>

#include "msg_records.h"
#include "sil_msg.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

const char msg_records_target[] = "fuzz_sim_msgs";

static int sim_record(void *ctx, uint8_t ch, const uint8_t *msg, size_t len)
{
    int v;
    (void)ctx;
    switch (ch & 3u) {
    case 0: {
        sil_command_t m;
        v = sil_decode_command(msg, len, &m);
        if (v == SIL_MSG_OK) {
            MSG_ROUND_TRIP(sil_command_t, m, msg, len);
            if (m.seq < 0) msg_records_fail("accepted a negative command seq");
        }
        break;
    }
    case 1: {
        sil_telemetry_t m;
        v = sil_decode_telemetry(msg, len, &m);
        if (v == SIL_MSG_OK) {
            MSG_ROUND_TRIP(sil_telemetry_t, m, msg, len);
            if (m.seq < 0) msg_records_fail("accepted a negative telemetry seq");
        }
        break;
    }
    case 2: {
        sil_ready_t m;
        v = sil_decode_ready(msg, len, &m);
        if (v == SIL_MSG_OK) {
            MSG_ROUND_TRIP(sil_ready_t, m, msg, len);
            if (m.ctl_tick_us <= 0) msg_records_fail("accepted a non-positive tick");
        }
        break;
    }
    default: {
        sil_ctl_stats_t m;
        v = sil_decode_stats(msg, len, &m);
        if (v == SIL_MSG_OK) {
            MSG_ROUND_TRIP(sil_ctl_stats_t, m, msg, len);
            if (m.frames < 0 || m.rejected < 0 || m.error_frames > m.frames) msg_records_fail("accepted bad counts");
        }
        break;
    }
    }
    return v;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    msg_records_run(data, size, sim_record, NULL);
    return 0;
}
