/* The body the LCM message fuzzers share (fuzz_ctl_msgs.c, fuzz_sim_msgs.c): the input is
 * records [channel byte][length, 2 bytes little-endian][payload] (a length past the end
 * takes what is left); each record goes to the target's handler, which decodes it as the
 * message of its channel and checks what the node would do with it. Common properties: a
 * decoder accepts a message only if it re-encodes to exactly the received bytes
 * (MSG_ROUND_TRIP), and a rejection is one of the known verdicts, each with a name. */
#ifndef TESTS_FUZZ_MSG_RECORDS_H
#define TESTS_FUZZ_MSG_RECORDS_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

/* The target's name for its failure lines ("fuzz_ctl_msgs: ..."), defined by the target. */
extern const char msg_records_target[];

/* Print "TARGET: what" and abort (libFuzzer keeps the input). */
void msg_records_fail(const char *what);

/* One record: decode msg (len bytes) of channel ch; returns the decoder's verdict. */
typedef int (*msg_record_fn)(void *ctx, uint8_t ch, const uint8_t *msg, size_t len);

/* Every record of the input through fn, each verdict checked. */
void msg_records_run(const uint8_t *data, size_t size, msg_record_fn fn, void *ctx);

/* An accepted message m of LCM type `type` re-encodes to exactly its len bytes msg. */
#define MSG_ROUND_TRIP(type, m, msg, len)                                                 \
    do {                                                                                  \
        static uint8_t re_[8192];                                                         \
        int n_ = type##_encoded_size(&(m));                                               \
        if (n_ != (int)(len) || type##_encode(re_, 0, n_, &(m)) != n_ ||                  \
            memcmp(re_, (msg), (len)) != 0)                                               \
            msg_records_fail("accepted " #type " does not re-encode to its bytes");       \
    } while (0)

#endif /* TESTS_FUZZ_MSG_RECORDS_H */
