/* The record walker of the message fuzzers: see msg_records.h. */
#include "msg_records.h"

#include <stdio.h>
#include <stdlib.h>

#include "sil_msg.h"

void msg_records_fail(const char *what)
{
    fprintf(stderr, "%s: %s\n", msg_records_target, what);
    abort();
}

void msg_records_run(const uint8_t *data, size_t size, msg_record_fn fn, void *ctx)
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
        v = fn(ctx, ch, msg, len);
        if (v != SIL_MSG_OK && v != SIL_MSG_UNDECODABLE && v != SIL_MSG_TRAILING && v != SIL_MSG_BAD_FIELD)
            msg_records_fail("unknown verdict");
        if (v != SIL_MSG_OK && strlen(sil_msg_verdict_name(v)) == 0) msg_records_fail("verdict without a name");
    }
}
