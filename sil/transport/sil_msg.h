/* The bench's LCM protocol: channel names, the default URL, and the conversions between
 * the firmware's ctl_io.h structs and the generated sil_*_t messages (build/sil/gen). */
#ifndef SIL_SIL_MSG_H
#define SIL_SIL_MSG_H

#include <stddef.h>

#include "ctl_io.h"
#include "sil_command_t.h"
#include "sil_config_t.h"
#include "sil_ctl_stats_t.h"
#include "sil_ready_t.h"
#include "sil_sensor_t.h"
#include "sil_telemetry_t.h"

#define SIL_CH_SENSOR    "SIL_SENSOR"
#define SIL_CH_COMMAND   "SIL_COMMAND"
#define SIL_CH_TELEMETRY "SIL_TELEMETRY"
#define SIL_CH_CONFIG    "SIL_CONFIG"
#define SIL_CH_READY     "SIL_READY"
#define SIL_CH_STATS     "SIL_CTL_STATS"

/* Multicast on loopback only; run inside a private network namespace (docs/sil.md). */
#define SIL_DEFAULT_LCM_URL "udpm://239.255.76.67:7667?ttl=0"

#define SIL_TICK_US ((int)CTL_TICK_US) /* lockstep tick, us: the firmware's (ctl_io.h); a
                                          controller built otherwise is refused at the handshake */

/* Decoding a received message: every node decodes through these and never acts on a
 * message they reject (it counts it). Rejected: undecodable (truncated, or another type's
 * fingerprint), trailing bytes (oversized), or a field outside its meaning (below). */
typedef enum {
    SIL_MSG_OK = 0,
    SIL_MSG_UNDECODABLE,  /* truncated, garbage, or a message of another type */
    SIL_MSG_TRAILING,     /* decodes, but bytes are left over (oversized)      */
    SIL_MSG_BAD_FIELD     /* decodes, but a field is out of its range          */
} sil_msg_verdict_t;

const char *sil_msg_verdict_name(int verdict);

/* Each: 0 (SIL_MSG_OK) with *m filled, or the verdict. Field rules: seq, run ids and counts
 * >= 0; config_t op 1 or 2, cpg_enabled 0 or 1, override_count 0..32 and each used name
 * non-empty and NUL-terminated; ready_t ctl_tick_us > 0; sensor_t seq < 2^32 (the
 * firmware's counter) and sim_time_us >= 0. Floats are not judged here: a NaN sensor value
 * is the controller's to report, a NaN command target the simulator's to count. */
int sil_decode_sensor(const void *buf, size_t len, sil_sensor_t *m);
int sil_decode_command(const void *buf, size_t len, sil_command_t *m);
int sil_decode_telemetry(const void *buf, size_t len, sil_telemetry_t *m);
int sil_decode_config(const void *buf, size_t len, sil_config_t *m);
int sil_decode_ready(const void *buf, size_t len, sil_ready_t *m);
int sil_decode_stats(const void *buf, size_t len, sil_ctl_stats_t *m);

/* Fault injection for the tests: publish on ch a truncated copy of valid (len bytes), an
 * oversized one (16 bytes appended), other (a message of another type, olen bytes) and 64
 * bytes of garbage. Returns the number of messages published (4). */
int sil_publish_garbage(lcm_t *lcm, const char *ch, const void *valid, int len, const void *other,
                        int olen);

void sil_sensor_from_ctl(const ctl_sensors_t *in, int64_t sim_time_us, sil_sensor_t *out);
void sil_sensor_to_ctl(const sil_sensor_t *in, ctl_sensors_t *out);
void sil_command_from_ctl(const ctl_command_t *in, sil_command_t *out);
void sil_telemetry_from_ctl(const ctl_telemetry_t *in, int64_t seq, int32_t status,
                            sil_telemetry_t *out);

/* A controller node's answer to sensor frame seq, as published on SIL_CH_COMMAND and
 * SIL_CH_TELEMETRY: the command (with the full 64-bit seq; the firmware's is its low 32 bits)
 * and the telemetry. */
void sil_answer_from_ctl(const ctl_command_t *c, const ctl_telemetry_t *t, int64_t seq,
                         int32_t status, sil_command_t *cmd, sil_telemetry_t *tm);

#endif /* SIL_SIL_MSG_H */
